"""Figures of a drive: transmission torque against deflection, friction against velocity.

One column per joint of a :class:`~fjmanip.motor.MotorLayer`: the spring's torque through
the backlash's dead zone (the gap drawn as a band), and the friction torque of each side
(link and motor) against its velocity, from the models' own NumPy ``torque``. Uses
:class:`matplotlib.figure.Figure` directly (no pyplot state), so it works headless.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError
from ..motor.backlash import dead_zone
from ..motor.layer import MotorLayer

__all__ = ["drive_curves", "plot_drive"]


def drive_curves(
    motor: MotorLayer, deflection: ArrayLike, velocity: ArrayLike
) -> dict[str, NDArray[np.float64]]:
    """The curves :func:`plot_drive` draws, each of shape (K, n).

    Parameters
    ----------
    motor : MotorLayer
        The drive.
    deflection : array_like
        Deflections q_m − q, shape (K,), rad (the same on every joint).
    velocity : array_like
        Velocities, shape (K,), rad/s.

    Returns
    -------
    dict
        ``spring`` (N·m: L(δ) through the dead zone, without the damping), ``friction``
        (link side f(v)) and ``motor_friction`` (f_m(v)), N·m.
    """
    d, v, n = as_vector("deflection", deflection), as_vector("velocity", velocity), motor.n
    gap, eps = np.asarray(motor.backlash), np.asarray(motor.backlash_smoothing)
    spring = np.empty((d.size, n))
    for k, dk in enumerate(d):
        s, slope = dead_zone(np.full(n, dk), gap, eps)
        spring[k] = motor.stiffness.torque(s) * slope
    fric = np.array([motor.friction.torque(np.full(n, vk)) for vk in v])
    mfric = np.array([motor.motor_friction.torque(np.full(n, vk)) for vk in v])
    return {"spring": spring, "friction": fric, "motor_friction": mfric}


def plot_drive(
    motor: MotorLayer,
    *,
    deflection: ArrayLike | None = None,
    velocity: ArrayLike | None = None,
    joint_names: list[str] | None = None,
) -> Figure:
    """Torque against deflection (top) and friction against velocity (bottom), per joint.

    Parameters
    ----------
    motor : MotorLayer
        The drive.
    deflection : array_like, optional
        Deflections to draw, rad; ±max(4 b, 0.05) by default (b the largest gap).
    velocity : array_like, optional
        Velocities to draw, rad/s; ±1 by default.
    joint_names : list of str, optional
        Column titles (``joint 1`` … by default).
    """
    n = motor.n
    names = joint_names or [f"joint {i + 1}" for i in range(n)]
    if len(names) != n:
        raise ParameterError("joint_names", names, f"{n} names, one per joint")
    reach = max(4.0 * float(np.max(motor.backlash, initial=0.0)), 0.05)
    d = np.linspace(-reach, reach, 801) if deflection is None else deflection
    v = np.linspace(-1.0, 1.0, 801) if velocity is None else velocity
    curves = drive_curves(motor, d, v)
    d, v = np.asarray(d, float), np.asarray(v, float)
    fig = Figure(figsize=(3.2 * n, 5.6), layout="constrained")
    axes = fig.subplots(2, n, squeeze=False)
    for j in range(n):
        top, bottom = axes[0, j], axes[1, j]
        b = float(motor.backlash[j])
        if b > 0:
            top.axvspan(-b, b, color="0.9", label=f"gap ±{b:g} rad")
        top.plot(d, curves["spring"][:, j], label="spring L(δ)")
        top.set(title=names[j], xlabel="deflection q_m − q (rad)", ylabel="torque (N·m)")
        bottom.plot(v, curves["friction"][:, j], label="link side f(q̇)")
        if not motor.motor_friction.is_zero:
            bottom.plot(v, curves["motor_friction"][:, j], "--", label="motor side f_m(q̇_m)")
        bottom.set(xlabel="velocity (rad/s)", ylabel="friction torque (N·m)")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper left", fontsize="small")
    return fig
