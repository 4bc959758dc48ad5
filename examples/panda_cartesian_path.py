"""A flexible Franka Panda tracking a Cartesian path with DSAC (6-D pose output).

Seven joints and a six-component pose are not square, so joint 7 (the flange roll) is
locked and joints 1–6 track the pose: fingers are locked by default too.

Run: python examples/panda_cartesian_path.py [--out DIR]
"""

import argparse

import numpy as np

from fjmanip import DSAC, PolylineTrajectory, TaskSpaceOutput, simulate
from fjmanip.arms import flexible_arm
from fjmanip.figures import save_case_figures
from fjmanip.report import format_summary, run_summary
from fjmanip.tuning import scaled_dsac_gains

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="example_output")
parser.add_argument("--duration", type=float, default=8.0)
args = parser.parse_args()

plant = flexible_arm("panda", actuated_joints=[f"panda_joint{i}" for i in range(1, 7)])
q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8])
start = plant.link.frame_kinematics(q0, np.zeros(6))
output = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation)
s = 0.1  # m: a square in the y-z plane, constant orientation
waypoints = start.position + np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
trajectory = PolylineTrajectory(
    [np.concatenate([p, np.zeros(3)]) for p in waypoints], speed=0.05, closed=True
)

controller = DSAC(scaled_dsac_gains(plant, output, q0, 500.0, 1500.0, 2.0, 5.0))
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
        "Panda (joints 1-6), DSAC, 6-D pose",
        run_summary(result, plant, output, controller.gains.kv),
    )
)
for p in save_case_figures(result, None, args.out, "panda_pose_dsac", "DSAC, Panda"):
    print("wrote", p)
