"""Input checks shared by the parameter dataclasses (private)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DimensionError, NonFiniteInputError, ParameterError

__all__ = [
    "as_finite",
    "as_matrix",
    "as_transform",
    "as_vector",
    "c_float64",
    "positive_vector",
    "readonly",
    "table_vector",
]


def c_float64(a: Any) -> NDArray[np.float64]:
    """A C-contiguous float64 view (or copy) of ``a``: what the compiled core takes."""
    return np.ascontiguousarray(a, dtype=float)


def readonly(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``a`` marked read-only (so frozen dataclasses stay frozen)."""
    a.setflags(write=False)
    return a


def _refuse_bool_or_complex(name: str, value: Any) -> None:
    """A boolean or a complex number is not a physical value: refuse it by name.

    ``np.array(..., dtype=float)`` would read ``True`` as 1 and drop an imaginary part.
    """
    if isinstance(value, np.ndarray):
        kind = value.dtype.kind
        bad = kind in "bc" or (kind == "O" and any(isinstance(x, (bool, np.bool_, complex,
                                                                   np.complexfloating))
                                                    for x in value.ravel()[:100000]))  # fmt: skip
    elif isinstance(value, (list, tuple)):
        stack, bad = [value], False
        while stack and not bad:
            item = stack.pop()
            if isinstance(item, (list, tuple)):
                stack.extend(item)
            else:
                bad = isinstance(item, (bool, np.bool_, complex, np.complexfloating))
    else:
        bad = isinstance(value, (bool, np.bool_, complex, np.complexfloating))
    if bad:
        raise ParameterError(name, value, "real numbers (not booleans or complex numbers)")


def as_finite(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Convert ``value`` to a float array and reject NaN/inf, booleans and complex numbers."""
    _refuse_bool_or_complex(name, value)
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, value, "numeric") from exc
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise NonFiniteInputError(name, bad.tolist())
    return a


def as_vector(name: str, value: ArrayLike, size: int | None = None) -> NDArray[np.float64]:
    """Convert ``value`` to a finite 1-D float array, optionally of a given size.

    A scalar is broadcast to ``size`` when ``size`` is given.
    """
    a = as_finite(name, value)
    if a.ndim == 0 and size is not None:
        a = np.full(size, float(a))
    if a.ndim != 1:
        raise DimensionError(name, "(n,)" if size is None else (size,), a.shape)
    if size is not None and a.shape[0] != size:
        raise DimensionError(name, (size,), a.shape)
    return a


def as_matrix(name: str, value: ArrayLike, shape: tuple[int, int] | None = None) -> NDArray[Any]:
    """Convert ``value`` to a finite 2-D float array, optionally of a given shape.

    A scalar or a vector is promoted to a (square) diagonal matrix when ``shape``
    is square and given.
    """
    a = as_finite(name, value)
    if shape is not None and shape[0] == shape[1]:
        if a.ndim == 0:
            a = float(a) * np.eye(shape[0])
        elif a.ndim == 1 and a.shape[0] == shape[0]:
            a = np.diag(a)
    if a.ndim != 2:
        raise DimensionError(name, shape if shape is not None else "(r, c)", a.shape)
    if shape is not None and a.shape != tuple(shape):
        raise DimensionError(name, tuple(shape), a.shape)
    return a


def positive_vector(
    name: str, value: ArrayLike, size: int | None = None, strict: bool = True
) -> NDArray[np.float64]:
    """A finite 1-D array whose entries are all > 0 (or >= 0 if not ``strict``)."""
    a = as_vector(name, value, size)
    ok = a > 0 if strict else a >= 0
    if not np.all(ok):
        raise ParameterError(name, a.tolist(), "> 0 in every entry" if strict else ">= 0")
    return a


def table_vector(table: Mapping[str, Any], key: str, n: int) -> NDArray[np.float64]:
    """``table[key]`` as a float vector of ``n`` entries (a scalar is repeated).

    For the TOML readers: a missing key is a :class:`ParameterError` naming it.
    """
    if key not in table:
        raise ParameterError(key, None, "given in the TOML table")
    v = np.asarray(table[key], dtype=float)
    return np.full(n, float(v)) if v.ndim == 0 else v


def as_transform(T: ArrayLike | None) -> NDArray[np.float64] | None:
    """A validated output transform T of y' = T y (square, finite, invertible), or None."""
    if T is None:
        return None
    A = np.array(T, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise ParameterError("output_transform", A.tolist(), "a finite square matrix (m x m)")
    if np.linalg.cond(A) > 1e12:
        raise ParameterError("output_transform", A.tolist(), "an invertible matrix")
    return A
