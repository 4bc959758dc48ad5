"""DSAC and DMSAC on a flexible UR5 with a 6-D task-space output (position + SO(3) log).

The tool frame traces a 10 cm square in the y–z plane at 5 cm/s with constant
orientation; orientation is the rotation vector log(R_refᵀ R) relative to the initial
orientation, so the error is taken on SO(3), not with Euler angles.

Run: python examples/ur5_pose_6d.py [--out DIR]
"""

import argparse

import numpy as np

from fjmanip import DMSAC, DSAC, PolylineTrajectory, TaskSpaceOutput, simulate
from fjmanip.arms import flexible_arm
from fjmanip.figures import save_case_figures
from fjmanip.report import format_summary, run_summary
from fjmanip.tuning import scaled_dmsac_gains, scaled_dsac_gains

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="example_output")
parser.add_argument("--duration", type=float, default=8.0)
args = parser.parse_args()

plant = flexible_arm("ur5")
q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
start = plant.link.frame_kinematics(q0, np.zeros(6))
output = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation)
s = 0.1  # m
offsets = np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
poses = [np.concatenate([start.position + d, np.zeros(3)]) for d in offsets]
trajectory = PolylineTrajectory(poses, speed=0.05, closed=True)

controllers = {
    "dsac": DSAC(scaled_dsac_gains(plant, output, q0, 2000.0, 5000.0, 2.0, 5.0)),
    "dmsac": DMSAC(scaled_dmsac_gains(plant, output, q0, 2000.0, 5000.0)),
}
for name, controller in controllers.items():
    result = simulate(
        plant.link,
        controller,
        plant=plant,
        output=output,
        trajectory=trajectory,
        duration=args.duration,
        q0=q0,
    )
    print(
        format_summary(
            f"UR5, {name.upper()}, 6-D pose",
            run_summary(result, plant, output, controller.gains.kv),
        )
    )
    save_case_figures(result, None, args.out, f"ur5_pose_{name}", f"{name.upper()}, UR5 pose")
print("figures in", args.out)
