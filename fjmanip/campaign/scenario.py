"""What a campaign varies: a scenario turns a point of the parameter space into a closed loop.

A :class:`Scenario` is a picklable description (no live Pinocchio object): each worker
rebuilds the plant, controller and loop from it and a point's parameters. It declares the
parameters it knows, each with its domain, so that a typo or an impossible range is
refused before anything runs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError, UnknownNameError
from ..loop.closed_loop import ClosedLoop
from .perturb import PER_JOINT
from .space import Distribution, LogUniform, Normal, ParameterSpace, Uniform

__all__ = ["CallableScenario", "Parameter", "Scenario"]


@dataclass(frozen=True)
class Parameter:
    """A parameter a scenario knows.

    Attributes
    ----------
    description : str
        What it is, with its unit.
    domain : str
        ``"positive"``, ``"nonnegative"`` or ``"choice"``.
    choices : tuple of str
        The allowed values of a ``"choice"`` parameter.
    """

    description: str
    domain: str = "positive"
    choices: tuple[str, ...] = ()

    def check_value(self, name: str, value: Any) -> None:
        """Refuse a value outside the domain.

        Parameters
        ----------
        name : str
            The parameter's name.
        value : Any
            The value.
        """
        if self.domain == "choice":
            if value not in self.choices:
                raise ParameterError(name, value, f"one of {', '.join(self.choices)}")
            return
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ParameterError(name, value, "a number") from None
        ok = np.isfinite(v) and (v > 0 if self.domain == "positive" else v >= 0)
        if not ok:
            raise ParameterError(name, value, f"{self.domain} ({self.description})")

    def check_distribution(self, name: str, dist: Distribution) -> None:
        """Refuse a distribution that can draw outside the domain.

        Parameters
        ----------
        name : str
            The parameter's name.
        dist : Distribution
            The distribution.
        """
        if self.domain == "choice":
            raise ParameterError(name, dist, "a grid of choices, not a distribution")
        if isinstance(dist, Uniform | LogUniform):
            self.check_value(name, dist.low)
            self.check_value(name, dist.high)
        elif isinstance(dist, Normal):
            if not np.isfinite(dist.low):
                raise ParameterError(
                    name, dist, f"clipped to its {self.domain} domain (give Normal(..., low=...))"
                )
            self.check_value(name, dist.low)


class Scenario:
    """Family base: the picklable base run of a campaign and the parameters it varies."""

    #: The parameters this scenario knows, by name.
    parameters: Mapping[str, Parameter] = {}

    def build(self, point: Mapping[str, Any], seed: int) -> ClosedLoop:
        """The closed loop of one point.

        Parameters
        ----------
        point : mapping
            Parameter values by name.
        seed : int
            The run's seed (for noise).
        """
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        """A JSON-serialisable description."""
        return {"type": type(self).__name__}

    def prepare(self, space: ParameterSpace | None = None) -> Scenario:
        """Work done once, in the parent, before the runs (e.g. a nominal design run).

        Parameters
        ----------
        space : ParameterSpace, optional
            The campaign's space (what the runs will need).
        """
        return self

    def joint_count(self) -> int | None:
        """The arm's number of joints, for checking per-joint indices (None: unknown)."""
        return None

    def check(self, space: ParameterSpace) -> None:
        """Refuse unknown parameter names and impossible ranges, before anything runs.

        Parameters
        ----------
        space : ParameterSpace
            The campaign's space.
        """
        import re

        known = tuple(self.parameters)
        joints = self.joint_count()
        for name in space.names:
            base = name.split("[")[0]
            if name not in self.parameters and base not in self.parameters:
                raise UnknownNameError("campaign parameter", name, known)
            if name in self.parameters:
                continue
            m = re.fullmatch(r"(\w+)\[(\d+)\]", name)
            if m is None:
                raise ParameterError("--vary", name, f"{base}[i] with i a joint index 0, 1, ...")
            if base not in PER_JOINT:
                raise ParameterError("--vary", name, f"{base} without an index: one value for "
                                     f"the run (per joint: {', '.join(PER_JOINT)})")  # fmt: skip
            if joints is not None and int(m.group(2)) >= joints:
                raise ParameterError("--vary", name, f"an index from 0 to {joints - 1}: the arm "
                                     f"has {joints} joints")  # fmt: skip
        for name, values in space.grid.items():
            p = self.parameters.get(name) or self.parameters[name.split("[")[0]]
            for v in values:
                p.check_value(name, v)
        for name, dist in space.random.items():
            p = self.parameters.get(name) or self.parameters[name.split("[")[0]]
            p.check_distribution(name, dist)


class CallableScenario(Scenario):
    """A scenario from a user's function ``build(point, seed) -> ClosedLoop``.

    The function must be picklable (defined at module level) for process and Dask
    workers.

    Parameters
    ----------
    build : callable
        ``build(point, seed) -> ClosedLoop``.
    parameters : mapping of str to Parameter
        The parameters it reads from ``point``.
    """

    def __init__(
        self,
        build: Callable[[Mapping[str, Any], int], ClosedLoop],
        parameters: Mapping[str, Parameter],
    ) -> None:
        self._build = build
        self.parameters = dict(parameters)

    def build(self, point: Mapping[str, Any], seed: int) -> ClosedLoop:
        """``build(point, seed)``."""
        return self._build(point, seed)

    def describe(self) -> dict[str, Any]:
        """The function's name and the parameters."""
        name = getattr(self._build, "__qualname__", repr(self._build))
        return {"type": "CallableScenario", "build": name, "parameters": list(self.parameters)}
