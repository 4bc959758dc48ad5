"""The friction identification's figure: friction against velocity, and the residual.

One row per joint: the logged friction torque against the rate (a cloud of samples) with
each model's prediction along the same samples; the card model's residual against time;
and against position (where cogging, ripple and a rigid-model error show as a pattern).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .fit import ModelFit, predict
from .models import FrictionFitModel
from .prepare import JointData

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["friction_figure"]

#: Most samples drawn per cloud (evenly thinned beyond).
_MAX_POINTS = 6000


def friction_figure(
    fits: Mapping[str, Mapping[str, tuple[ModelFit, FrictionFitModel]]],
    data: Sequence[JointData],
    best: Mapping[str, tuple[ModelFit, FrictionFitModel]],
) -> Figure:
    """The figure of a friction identification (module docstring).

    Parameters
    ----------
    fits : mapping
        Joint → model name → (fit, model).
    data : sequence of JointData
        The fitted logs' data.
    best : mapping
        Joint → the card model's (fit, model).
    """
    from matplotlib.figure import Figure

    joints = list(fits)
    fig = Figure(figsize=(13.0, 3.6 * len(joints)), layout="constrained")
    axes = fig.subplots(len(joints), 3, squeeze=False)
    for row, j in zip(axes, joints, strict=True):
        segs = [s for d in data for s in d.joints[j]]
        v = np.concatenate([s.v for s in segs])
        y = np.concatenate([s.y for s in segs])
        t = np.concatenate([s.t for s in segs])
        q = np.concatenate([s.q for s in segs])
        step = max(1, v.size // _MAX_POINTS)
        ax = row[0]
        ax.plot(v[::step], y[::step], ".", ms=1.5, color="0.6", label="logged")
        for name, (fit, model) in fits[j].items():
            p = predict(model, fit.extras, segs, fit.theta, fit.levels)
            ax.plot(v[::step], p[::step], ".", ms=1.0, label=f"{name} ({fit.rms:.3g} N·m)")
        ax.set(xlabel="rate (rad/s)", ylabel="friction torque (N·m)", title=f"{j}")
        ax.legend(fontsize=7, markerscale=6)
        fit, model = best[j]
        r = predict(model, fit.extras, segs, fit.theta, fit.levels) - y
        row[1].plot(t[::step], r[::step], ".", ms=1.0, color="C3")
        row[1].set(xlabel="time (s)", ylabel="residual (N·m)", title=f"{fit.model}: residual")
        row[2].plot(q[::step], r[::step], ".", ms=1.0, color="C3")
        row[2].set(
            xlabel="angle (rad)",
            ylabel="residual (N·m)",
            title=f"{fit.model}: residual against position",
        )
    return fig
