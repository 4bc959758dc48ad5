"""DSAC on the planar three-link arm tracking a square with an (x, y, θ) output.

The end effector traces a 2 m square at 0.4 m/s while the last link keeps θ = 0
(the "rz" component: the SO(3) logarithm, which for a planar arm is the chain angle).
Gains: the paper's structure with rates scaled per axis by the effective inertia
(fjmanip.tuning), since the paper's numbers are sized for its two-link arm.

Run: python examples/planar_three_link_square.py [--out DIR]
"""

import argparse

from fjmanip import DSAC, PolylineTrajectory, TaskSpaceOutput, inverse_kinematics, simulate
from fjmanip.arms import flexible_arm
from fjmanip.figures import save_case_figures
from fjmanip.report import format_summary, run_summary
from fjmanip.tuning import scaled_dsac_gains

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="example_output")
parser.add_argument("--duration", type=float, default=20.0)
args = parser.parse_args()

plant = flexible_arm("planar_three_link")  # urdf/planar_three_link{.urdf,.motor.toml}
output = TaskSpaceOutput(("x", "y", "rz"))
corners = [[7, -1, 0], [7, 1, 0], [5, 1, 0], [5, -1, 0], [7, -1, 0]]  # x (m), y (m), θ (rad)
trajectory = PolylineTrajectory(corners, speed=0.4, closed=True)
q0 = inverse_kinematics(plant.link, output, trajectory(0.0)[0], q_seed=[-0.5, 1.0, -0.5])

controller = DSAC(scaled_dsac_gains(plant, output, q0, 15.0, 50.0, 0.1, 0.2))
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
        "planar three-link, DSAC, (x, y, θ)",
        run_summary(result, plant, output, controller.gains.kv),
    )
)
for p in save_case_figures(result, trajectory, args.out, "planar_three_link_dsac", "DSAC, 3-link"):
    print("wrote", p)
