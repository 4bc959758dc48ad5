"""DSAC and DMSAC on a flexible UR5 with a 6-D task-space output (position + SO(3) log).

The tool frame traces a 10 cm square in the y–z plane at 5 cm/s with constant
orientation; orientation is the rotation vector log(R_refᵀ R) relative to the initial
orientation, so the error is taken on SO(3), not with Euler angles.

Run: python examples/ur5_pose_6d.py [--out DIR]
"""

import numpy as np
from _common import ALPHA, example_arguments, simulate_and_report

from fjmanip import DMSAC, DSAC, PolylineTrajectory, TaskSpaceOutput
from fjmanip.controllers.tuning import scaled_dmsac_gains, scaled_dsac_gains
from fjmanip.plant import flexible_arm

args = example_arguments(__doc__, duration=8.0)
plant = flexible_arm("ur5")
q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
start = plant.link.frame_kinematics(q0, np.zeros(6))
output = TaskSpaceOutput(
    ("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation, alpha=ALPHA
)
s = 0.1  # m
offsets = np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
poses = [np.concatenate([start.position + d, np.zeros(3)]) for d in offsets]
trajectory = PolylineTrajectory(poses, speed=0.05, closed=True)
controllers = {
    "dsac": DSAC(scaled_dsac_gains(plant, output, q0, 2000.0, 5000.0, 2.0, 5.0)),
    "dmsac": DMSAC(scaled_dmsac_gains(plant, output, q0, 2000.0, 5000.0)),
}
for name, controller in controllers.items():
    simulate_and_report(
        f"UR5, {name.upper()}, 6-D pose",
        f"ur5_pose_{name}",
        plant,
        controller,
        output,
        args.out,
        trajectory=trajectory,
        duration=args.duration,
        q0=q0,
    )
