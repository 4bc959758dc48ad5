"""A flexible Franka Panda tracking a Cartesian path with DSAC (6-D pose output).

Seven joints and a six-component pose are not square, so joint 7 (the flange roll) is
locked and joints 1–6 track the pose; the fingers are locked by default too. The tool
traces a 10 cm square in the y–z plane at 5 cm/s with constant orientation.

Run: python examples/panda_cartesian_path.py [--out DIR]
"""

import numpy as np
from _common import ALPHA, example_arguments, simulate_and_report

from fjmanip import DSAC, PolylineTrajectory, TaskSpaceOutput
from fjmanip.controllers.tuning import scaled_dsac_gains
from fjmanip.plant import flexible_arm

args = example_arguments(__doc__, duration=8.0)
plant = flexible_arm("panda", actuated_joints=[f"panda_joint{i}" for i in range(1, 7)])
q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8])
start = plant.link.frame_kinematics(q0, np.zeros(6))
output = TaskSpaceOutput(
    ("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation, alpha=ALPHA
)
s = 0.1  # m
corners = start.position + np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
trajectory = PolylineTrajectory(
    [np.concatenate([p, np.zeros(3)]) for p in corners], speed=0.05, closed=True
)
controller = DSAC(scaled_dsac_gains(plant, output, q0, 500.0, 1500.0, 2.0, 5.0))
simulate_and_report(
    "Panda (joints 1-6), DSAC, 6-D pose",
    "panda_pose_dsac",
    plant,
    controller,
    output,
    args.out,
    trajectory=trajectory,
    duration=args.duration,
    q0=q0,
)
