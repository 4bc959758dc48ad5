"""Truncated Taylor series, and the inverse dynamics (RNEA) along a path given by its jet.

A path q(t) near t = 0 is held by its Taylor coefficients c_k = q⁽ᵏ⁾(0)/k!, an array of
shape (L, …) whose leading axis is the order k = 0 … L − 1 (any further axes are a batch
and the vector's own). Products of series are Cauchy products truncated at order L − 1,
which are exact for every coefficient kept: the k-th coefficient of a product needs the
factors' coefficients up to order k only. This is Taylor-mode automatic differentiation
(A. Griewank and A. Walther, "Evaluating Derivatives", 2nd ed., SIAM 2008, ch. 13).

:class:`TaylorModel` runs the recursive Newton–Euler algorithm (R. Featherstone, "Rigid
Body Dynamics Algorithms", Springer 2008, Table 5.1, in the local-frame form Pinocchio
uses) on such series: given the jets of q, q̇ and q̈ it returns the jet of
τ(t) = RNEA(q(t), q̇(t), q̈(t)), its first coefficient Pinocchio's ``rnea``. The time
derivatives of the inverse dynamics along a motion, to any order, are what dynamic feedback
linearisation of a flexible-joint arm with rotor–link coupling needs (order 2d + 2, d the
longest chain of coupled links), beyond what finite differences can deliver.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError

__all__ = ["TaylorModel", "cross", "derivative", "series_product", "sin_cos"]

_Array = NDArray[np.float64]


def series_product(
    a: _Array, b: _Array, op: Callable[[_Array, _Array], _Array] = np.multiply
) -> _Array:
    """The Cauchy product c_k = Σ_{i ≤ k} op(a_i, b_{k−i}) of two series, truncated.

    Parameters
    ----------
    a, b : numpy.ndarray
        Series of the same length L along axis 0; the rest broadcasts through ``op``.
    op : callable, optional
        A bilinear product (elementwise by default; a cross product, a matrix–vector
        product).

    Returns
    -------
    numpy.ndarray
        The product's series, length L.
    """
    n = a.shape[0]
    padded = np.concatenate((b, np.zeros((1, *b.shape[1:]))))
    shifted = padded[_shift_index(n)]  # [i, k]: b_{k−i}, zero for i > k
    return np.asarray(op(a[:, None], shifted).sum(axis=0))


@functools.lru_cache(maxsize=64)
def _shift_index(n: int) -> NDArray[np.intp]:
    """[i, k] → k − i where i ≤ k, else n (the zero row appended to b)."""
    i, k = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    out = np.where(k >= i, k - i, n)
    out.setflags(write=False)
    return out


def derivative(a: _Array) -> _Array:
    """The series of the time derivative: (k + 1) c_{k+1}, one coefficient shorter.

    Parameters
    ----------
    a : numpy.ndarray
        A series, length L ≥ 2 along axis 0.
    """
    k = np.arange(1, a.shape[0], dtype=float).reshape((-1,) + (1,) * (a.ndim - 1))
    return np.asarray(k * a[1:])


def sin_cos(u: _Array) -> tuple[_Array, _Array]:
    """The series of sin u(t) and cos u(t) (s' = u' c, c' = −u' s, coefficient by coefficient).

    Parameters
    ----------
    u : numpy.ndarray
        A series, length L along axis 0.
    """
    n = u.shape[0]
    s, c = np.empty_like(u, dtype=float), np.empty_like(u, dtype=float)
    s[0], c[0] = np.sin(u[0]), np.cos(u[0])
    for k in range(1, n):
        j = np.arange(1, k + 1, dtype=float).reshape((-1,) + (1,) * (u.ndim - 1))
        ju = j * u[1 : k + 1]
        s[k] = (ju * c[k - 1 :: -1][:k]).sum(axis=0) / k
        c[k] = -(ju * s[k - 1 :: -1][:k]).sum(axis=0) / k
    return s, c


def _matvec(A: _Array, x: _Array) -> _Array:
    return np.asarray((A @ x[..., None])[..., 0])


_NEXT, _LAST = np.array([1, 2, 0]), np.array([2, 0, 1])


def cross(a: _Array, b: _Array) -> _Array:
    """The cross product a × b over the last axis (twice as fast as ``np.cross`` here)."""
    return np.asarray(a[..., _NEXT] * b[..., _LAST] - a[..., _LAST] * b[..., _NEXT])


def _skew(a: _Array) -> _Array:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]),
         "Z": np.array([0.0, 0.0, 1.0])}  # fmt: skip


def _joint_axis(joint: Any) -> tuple[bool, _Array]:
    """(revolute, unit axis in the joint frame) of a one-degree-of-freedom Pinocchio joint."""
    name = str(joint.shortname())
    for kind, revolute in (("JointModelR", True), ("JointModelP", False)):
        if name in (kind + "X", kind + "Y", kind + "Z"):
            return revolute, _AXES[name[-1]]
    if name in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        axis = np.array(joint.extract().axis, dtype=float)
        return name.startswith("JointModelRevolute"), axis / float(np.linalg.norm(axis))
    raise ParameterError(
        "model", name, "revolute or prismatic joints only (one coordinate each) for the "
        "Taylor-series inverse dynamics; continuous joints are angle coordinates in a LinkModel",
    )  # fmt: skip


class TaylorModel:
    """A Pinocchio model's kinematics and inverse dynamics (RNEA) on Taylor series.

    The model's tables (joint placements, axes, inertias, gravity) are copied at
    construction; the model is not kept or changed.

    Parameters
    ----------
    model : pinocchio.Model
        A tree of revolute and prismatic joints, one coordinate each (nq = nv).
    """

    def __init__(self, model: pin.Model) -> None:
        if model.nq != model.nv:
            raise ParameterError("model", f"nq = {model.nq}, nv = {model.nv}",
                                 "one coordinate per joint (nq = nv)")  # fmt: skip
        self.nv = int(model.nv)
        self._parents = [int(p) for p in model.parents]
        self._index = [int(model.joints[j].idx_v) for j in range(model.njoints)]
        self._revolute, self._axis, self._rot0, self._pos0 = [False], [np.zeros(3)], [], []
        self._mass, self._lever, self._inertia = [0.0], [np.zeros(3)], [np.zeros((3, 3))]
        self._rot0.append(np.eye(3))
        self._pos0.append(np.zeros(3))
        for j in range(1, model.njoints):
            revolute, axis = _joint_axis(model.joints[j])
            placement = model.jointPlacements[j]
            Y = model.inertias[j]
            self._revolute.append(revolute)
            self._axis.append(axis)
            self._rot0.append(np.array(placement.rotation))
            self._pos0.append(np.array(placement.translation))
            self._mass.append(float(Y.mass))
            self._lever.append(np.array(Y.lever))
            self._inertia.append(np.array(Y.inertia))
        self._gravity = np.array(model.gravity.linear)

    def _joint_transform(self, j: int, qj: _Array) -> tuple[_Array, _Array | None]:
        """The series of joint j's placement in its parent, (R, t); t ``None``: constant."""
        R0, p0, a = self._rot0[j], self._pos0[j], self._axis[j]
        L, batch = qj.shape[0], qj.shape[1:]
        if self._revolute[j]:
            s, c = sin_cos(qj)
            K = _skew(a)
            one = np.zeros_like(c)
            one[0] = 1.0
            R = (one[..., None, None] * np.eye(3) + s[..., None, None] * K
                 + (one - c)[..., None, None] * (K @ K))  # fmt: skip
            return np.asarray(R0 @ R), None  # about the joint's origin: the offset holds
        R = np.broadcast_to(R0, (L, *batch, 3, 3)).copy()
        R[1:] = 0.0
        t = qj[..., None] * (R0 @ a)
        t[0] += p0
        return R, t

    def placement(
        self, q: _Array, joint: int, offset: pin.SE3 | None = None
    ) -> tuple[_Array, _Array]:
        """The series of a frame's world placement along q's jet (forward kinematics).

        Parameters
        ----------
        q : numpy.ndarray
            The jet of the joint positions, shape (L, …, nv).
        joint : int
            The Pinocchio joint index the frame is attached to (0: the world).
        offset : pinocchio.SE3, optional
            The frame's placement in that joint's frame; identity by default.

        Returns
        -------
        tuple of numpy.ndarray
            The series of the rotation, shape (L, …, 3, 3), and of the position, shape
            (L, …, 3), m per sᵏ.
        """
        L, batch = q.shape[0], q.shape[1:-1]
        chain = []
        while joint > 0:
            chain.append(joint)
            joint = self._parents[joint]
        R = np.zeros((L, *batch, 3, 3))
        R[0] = np.eye(3)
        p = np.zeros((L, *batch, 3))
        for j in reversed(chain):
            Rl, t = self._joint_transform(j, q[..., self._index[j]])
            shift = np.broadcast_to(self._pos0[j], p.shape).copy() if t is None else t
            if t is None:
                shift[1:] = 0.0
            p = p + series_product(R, shift, _matvec)
            R = series_product(R, Rl, np.matmul)
        if offset is not None:
            p = p + _matvec(R, np.array(offset.translation))
            R = np.asarray(R @ np.array(offset.rotation))
        return R, p

    def rnea(self, q: _Array, dq: _Array, ddq: _Array) -> _Array:
        """The jet of τ(t) = RNEA(q(t), q̇(t), q̈(t)).

        Parameters
        ----------
        q, dq, ddq : numpy.ndarray
            The jets of the joint positions, rates and accelerations, each shape
            (L, …, nv) (rad or m, per sᵏ); the three must agree (``dq`` the
            :func:`derivative` of ``q``'s longer jet, and so on), or τ is the inverse
            dynamics of whatever they describe.

        Returns
        -------
        numpy.ndarray
            The jet of the generalised forces, shape (L, …, nv), N·m or N per sᵏ.
        """
        L, batch = q.shape[0], q.shape[1:-1]
        shape = (L, *batch, 3)
        nj = len(self._parents)
        w: list[_Array] = [np.zeros(shape)]
        v: list[_Array] = [np.zeros(shape)]
        dw: list[_Array] = [np.zeros(shape)]
        dv: list[_Array] = [np.zeros(shape)]
        dv[0][0] = -self._gravity
        rot: list[_Array] = [np.zeros((L, *batch, 3, 3))]
        pos: list[_Array | None] = [None]
        fl: list[_Array] = [np.zeros(shape)]
        fa: list[_Array] = [np.zeros(shape)]
        for j in range(1, nj):
            i, p, a = self._index[j], self._parents[j], self._axis[j]
            vj, aj = dq[..., i], ddq[..., i]
            p0 = self._pos0[j]
            R, t = self._joint_transform(j, q[..., i])
            RT = np.swapaxes(R, -1, -2)
            # the parent's motion in this joint's frame: ω' = Rᵀω, v' = Rᵀ(v − t × ω)
            w_j = series_product(RT, w[p], _matvec)
            dw_j = series_product(RT, dw[p], _matvec)
            if t is None:
                v_j = series_product(RT, v[p] - cross(p0, w[p]), _matvec)
                dv_j = series_product(RT, dv[p] - cross(p0, dw[p]), _matvec)
            else:
                v_j = series_product(RT, v[p] - series_product(t, w[p], cross), _matvec)
                dv_j = series_product(RT, dv[p] - series_product(t, dw[p], cross), _matvec)
            sv = vj[..., None] * a  # S q̇ (angular for revolute, linear for prismatic)
            if self._revolute[j]:
                dw_j = dw_j + aj[..., None] * a + series_product(w_j, sv, cross)
                dv_j = dv_j + series_product(v_j, sv, cross)
                w_j = w_j + sv
            else:
                dv_j = dv_j + aj[..., None] * a + series_product(w_j, sv, cross)
                v_j = v_j + sv
            m, cm, Ic = self._mass[j], self._lever[j], self._inertia[j]
            # Y·(v, ω): f = m(v − c × ω), n = I_c ω + c × f; then the bias v ×* (Y v)
            pl = m * (v_j - cross(cm, w_j))
            pa = _matvec(Ic, w_j) + cross(cm, pl)
            f_l = m * (dv_j - cross(cm, dw_j))
            f_a = _matvec(Ic, dw_j) + cross(cm, f_l)
            f_l = f_l + series_product(w_j, pl, cross)
            f_a = f_a + series_product(w_j, pa, cross) + series_product(v_j, pl, cross)
            w.append(w_j)
            v.append(v_j)
            dw.append(dw_j)
            dv.append(dv_j)
            rot.append(R)
            pos.append(t)
            fl.append(f_l)
            fa.append(f_a)
        tau = np.zeros((L, *batch, self.nv))
        for j in range(nj - 1, 0, -1):
            a, p = self._axis[j], self._parents[j]
            tau[..., self._index[j]] = (fa[j] if self._revolute[j] else fl[j]) @ a
            if p > 0:
                Rf = series_product(rot[j], fl[j], _matvec)
                fl[p] = fl[p] + Rf
                fa[p] = fa[p] + series_product(rot[j], fa[j], _matvec)
                t = pos[j]
                fa[p] = fa[p] + (
                    cross(self._pos0[j], Rf) if t is None else series_product(t, Rf, cross)
                )
        return tau
