"""Parameter spaces of a campaign: grids and seeded random samples over named parameters.

A :class:`ParameterSpace` crosses a grid (every combination of the listed values, numbers
or names) with ``samples`` random draws of the distributions (:class:`Uniform`,
:class:`Normal`, :class:`LogUniform`), from one seed: the same space and seed always give
the same points, in the same order.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = [
    "Distribution",
    "LogUniform",
    "Normal",
    "ParameterSpace",
    "Uniform",
    "parse_spec",
    "space_from_specs",
]


@dataclass(frozen=True)
class Distribution:
    """Family base of the random parameters."""

    def draw(self, rng: np.random.Generator) -> float:
        """One sample.

        Parameters
        ----------
        rng : numpy.random.Generator
            The campaign's generator.
        """
        raise NotImplementedError

    def check(self, name: str) -> None:
        """Refuse an empty or inverted range.

        Parameters
        ----------
        name : str
            The parameter, for the message.
        """


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform on [low, high].

    Parameters
    ----------
    low, high : float
        The range, low < high.
    """

    low: float
    high: float

    def draw(self, rng: np.random.Generator) -> float:
        """One sample."""
        return float(rng.uniform(self.low, self.high))

    def check(self, name: str) -> None:
        """Low < high, both finite."""
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise ParameterError(name, (self.low, self.high), "a range low < high")


@dataclass(frozen=True)
class LogUniform(Uniform):
    """Log-uniform on [low, high] (0 < low < high): equal weight per decade.

    Parameters
    ----------
    low, high : float
        The range, 0 < low < high.
    """

    def draw(self, rng: np.random.Generator) -> float:
        """One sample."""
        return float(np.exp(rng.uniform(np.log(self.low), np.log(self.high))))

    def check(self, name: str) -> None:
        """0 < low < high."""
        super().check(name)
        if self.low <= 0:
            raise ParameterError(name, (self.low, self.high), "a range 0 < low < high")


@dataclass(frozen=True)
class Normal(Distribution):
    """Normal with mean and standard deviation, optionally clipped to [low, high].

    Parameters
    ----------
    mean, std : float
        Mean and standard deviation (std > 0).
    low, high : float, optional
        Clip bounds.
    """

    mean: float
    std: float
    low: float = -np.inf
    high: float = np.inf

    def draw(self, rng: np.random.Generator) -> float:
        """One sample."""
        return float(np.clip(rng.normal(self.mean, self.std), self.low, self.high))

    def check(self, name: str) -> None:
        """Std > 0, finite mean, low < high."""
        if not (np.isfinite(self.mean) and np.isfinite(self.std) and self.std > 0):
            raise ParameterError(name, (self.mean, self.std), "a finite mean and std > 0")
        if not self.low < self.high:
            raise ParameterError(name, (self.low, self.high), "clip bounds low < high")


@dataclass(frozen=True)
class ParameterSpace:
    """A grid crossed with seeded random samples.

    Parameters
    ----------
    grid : mapping of str to sequence, optional
        Every combination of these values (numbers, or names such as controllers).
    random : mapping of str to Distribution, optional
        Drawn ``samples`` times for every grid point.
    samples : int, optional
        Random draws per grid point (1 when there is no random parameter).
    seed : int, optional
        Seed of the draws.
    """

    grid: Mapping[str, Sequence[Any]] = field(default_factory=dict)
    random: Mapping[str, Distribution] = field(default_factory=dict)
    samples: int = 1
    seed: int = 0

    def __post_init__(self) -> None:
        both = set(self.grid) & set(self.random)
        if both:
            raise ParameterError(
                "space", sorted(both), "each parameter in the grid or random, not both"
            )
        for name, values in self.grid.items():
            if isinstance(values, str) or len(values) == 0:
                raise ParameterError(name, values, "a non-empty list of values")
        for name, dist in self.random.items():
            if not isinstance(dist, Distribution):
                raise ParameterError(name, dist, "a Uniform, Normal or LogUniform")
            dist.check(name)
        if int(self.samples) != self.samples or self.samples < 1:
            raise ParameterError("samples", self.samples, "a positive integer")

    @property
    def names(self) -> list[str]:
        """Every parameter name, grid first."""
        return [*self.grid, *self.random]

    def points(self) -> list[dict[str, Any]]:
        """Every point, in a fixed order (grid-major, then draw index), as a list.

        A campaign does not call this: it streams :meth:`iter_points`.
        """
        return list(self.iter_points())

    def iter_points(self) -> Iterator[dict[str, Any]]:
        """Every point in the order of :meth:`points`, drawn one at a time as consumed.

        No list of points is made, so a space of 10⁸ runs costs no memory of its own.
        """
        rng = np.random.default_rng(self.seed)
        keys = list(self.grid)
        draws = self.samples if self.random else 1
        for combo in itertools.product(*(self.grid[k] for k in keys)):
            for _ in range(draws):
                point = dict(zip(keys, combo, strict=True))
                point.update({k: d.draw(rng) for k, d in self.random.items()})
                yield point

    def describe(self) -> dict[str, Any]:
        """The space's definition (grid values, distributions, samples, seed), for a fingerprint."""
        return {
            "grid": {k: list(v) for k, v in self.grid.items()},
            "random": {k: repr(d) for k, d in self.random.items()},
            "samples": self.samples,
            "seed": self.seed,
        }

    def __len__(self) -> int:
        n = int(np.prod([len(v) for v in self.grid.values()])) if self.grid else 1
        return n * (self.samples if self.random else 1)


_DISTRIBUTIONS = {"uniform": Uniform, "loguniform": LogUniform, "normal": Normal}


def _number(name: str, text: str, spec: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(
            f"--vary {name}", spec, "numbers in the spec (e.g. 0.5,1,2 or 50:2000:11 or "
            "uniform(0.7,1.3))",
        ) from None  # fmt: skip


def parse_spec(name: str, spec: str) -> list[Any] | Distribution:
    """One ``--vary NAME=SPEC``'s values: a grid or a distribution.

    ``a,b,c``: those values (numbers, or names such as controllers); ``a:b:n``: n values
    evenly spaced from a to b; ``a:b:n:log``: n values evenly spaced in log from a to b;
    ``uniform(a,b)``, ``loguniform(a,b)``, ``normal(mean,std[,low,high])``: drawn
    ``--samples`` times per grid point.

    Parameters
    ----------
    name : str
        The parameter (for messages).
    spec : str
        The text after ``=``.

    Raises
    ------
    ParameterError
        A spec of none of these forms (naming ``--vary``).
    """
    text = spec.strip().replace(" ", "")
    head, paren, rest = text.partition("(")
    if paren:
        if head not in _DISTRIBUTIONS or not rest.endswith(")"):
            raise ParameterError(f"--vary {name}", spec, "uniform(a,b), loguniform(a,b) or "
                                 "normal(mean,std[,low,high])")  # fmt: skip
        args = [_number(name, a, spec) for a in rest[:-1].split(",") if a]
        counts, said = ((2, 4), "2 or 4 numbers") if head == "normal" else ((2,), "2 numbers")
        if len(args) not in counts:
            raise ParameterError(f"--vary {name}", spec, f"{head}() with {said}")
        return _DISTRIBUTIONS[head](*args)
    if ":" in text:
        parts = text.split(":")
        log = parts[-1] == "log"
        parts = parts[:-1] if log else parts
        if len(parts) != 3:
            raise ParameterError(f"--vary {name}", spec, "a:b:n or a:b:n:log (n values a..b)")
        a, b, count = (_number(name, p, spec) for p in parts)
        if count != int(count) or count < 1 or (log and (a <= 0 or b <= 0)):
            raise ParameterError(f"--vary {name}", spec, "a whole n >= 1 (and a, b > 0 for log)")
        values = np.geomspace(a, b, int(count)) if log else np.linspace(a, b, int(count))
        return [float(v) for v in values]
    items = [t for t in text.split(",") if t]
    if not items:
        raise ParameterError(f"--vary {name}", spec, "a value, a list, a range or a distribution")
    try:
        return [float(t) for t in items]
    except ValueError:
        return items


def space_from_specs(
    specs: Sequence[str], samples: int = 1, seed: int = 0, grid: Mapping[str, Sequence[Any]] = {}
) -> ParameterSpace:
    """A space from ``--vary NAME=SPEC`` options (:func:`parse_spec`), with a grid besides.

    Parameters
    ----------
    specs : sequence of str
        ``NAME=SPEC`` each.
    samples, seed : int, optional
        As in :class:`ParameterSpace`.
    grid : mapping, optional
        Grid parameters given otherwise (e.g. ``controller``), first in the table.
    """
    g: dict[str, Sequence[Any]] = dict(grid)
    r: dict[str, Distribution] = {}
    for item in specs:
        name, eq, spec = item.partition("=")
        if not eq or not name or not spec:
            raise ParameterError("--vary", item, "NAME=SPEC, e.g. stiffness_scale=0.3:1.5:7")
        if name in g or name in r:
            raise ParameterError("--vary", item, f"each parameter once ({name} is given twice)")
        values = parse_spec(name, spec)
        if isinstance(values, Distribution):
            r[name] = values
        else:
            g[name] = values
    return ParameterSpace(grid=g, random=r, samples=samples if r else 1, seed=seed)
