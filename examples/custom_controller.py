"""A user-written controller passed to simulate(): Cartesian PD through Jᵀ plus motor damping.

Any callable controller(t, measurement) -> tau works. Here, on the paper's arm and
square: τ = Jᵀ [K_p (x_m − x) + K_d (ẋ_m − ẋ)] + K_v (q̇ − q̇_m), tracking the ideal
model's state x_m = [x_rm; ẋ_rm] with fixed gains, for comparison with DSAC/DMSAC.

Run: python examples/custom_controller.py [--out DIR]
"""

import numpy as np
from _common import example_arguments, report_figures

import fjmanip
from fjmanip.analysis.metrics import polyline_metrics

args = example_arguments(__doc__, duration=60.0)

KP, KD, KV = 20.0, 15.0, 35.0  # N/m, N·s/m, N·m·s/rad


def cartesian_pd(t: float, m: fjmanip.Measurement) -> np.ndarray:
    """τ = Jᵀ(K_p e_x + K_d e_v) + K_v(q̇ − q̇_m)."""
    force = KP * (m.x_m[:2] - m.x) + KD * (m.x_m[2:] - m.xdot)
    return m.jacobian.T @ force + KV * (m.dq - m.dqm)


trajectory = fjmanip.paper_trajectory()
result = fjmanip.simulate(
    "paper_two_link",
    cartesian_pd,
    plant="nominal",
    trajectory=trajectory,
    duration=args.duration,
    q0=fjmanip.paper_initial_configuration(),
)
m = polyline_metrics(result, trajectory)
wall = result.metadata["wall_time_s"]
print(f"Cartesian PD on the paper's arm [{result.status}, {wall:.1f} s wall]")
print(
    f"  overshoots {np.round(m['overshoot_m'], 3).tolist()} m, "
    f"RMS path error {m['rms_error_m']:.4f} m, peak torque "
    f"{np.round(m['peak_torque_Nm'], 1).tolist()} N·m"
)
print(f"  tracking error after the transient: {', '.join(result.output_labels)}")
report_figures(result, trajectory, args.out, "custom_pd", "user PD, paper arm")
