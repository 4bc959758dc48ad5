"""DSAC on the planar three-link arm tracking a square with an (x, y, θ) output.

The end effector traces a 2 m square at 0.4 m/s while the last link keeps θ = 0
(the "rz" component: the SO(3) logarithm, which for a planar arm is the chain angle).
Gains: the paper's structure with rates scaled per axis by the effective inertia
(fjmanip.tuning), since the paper's numbers are sized for its two-link arm.

Run: python examples/planar_three_link_square.py [--out DIR]
"""

from _common import ALPHA, example_arguments, simulate_and_report

from fjmanip import DSAC, PolylineTrajectory, TaskSpaceOutput, inverse_kinematics
from fjmanip.controllers.tuning import scaled_dsac_gains
from fjmanip.plant import flexible_arm

args = example_arguments(__doc__, duration=20.0)
plant = flexible_arm("planar_three_link")  # urdf/planar_three_link{.urdf,.motor.toml}
output = TaskSpaceOutput(("x", "y", "rz"), alpha=ALPHA)
corners = [[7, -1, 0], [7, 1, 0], [5, 1, 0], [5, -1, 0], [7, -1, 0]]  # x (m), y (m), θ (rad)
trajectory = PolylineTrajectory(corners, speed=0.4, closed=True)
q0 = inverse_kinematics(plant.link, output, trajectory(0.0)[0], q_seed=[-0.5, 1.0, -0.5])
controller = DSAC(scaled_dsac_gains(plant, output, q0, 15.0, 50.0, 0.1, 0.2))
simulate_and_report(
    "planar three-link, DSAC, (x, y, θ)",
    "planar_three_link_dsac",
    plant,
    controller,
    output,
    args.out,
    trajectory=trajectory,
    duration=args.duration,
    q0=q0,
)
