"""DSAC and DMSAC on a flexible UR5 with a joint-space output y = α q + q̇.

Joint-space outputs make any arm square. The UR5's motor layer is urdf/ur5.motor.toml
(rotors as bodies: exact rotor–link coupling); the adaptation rates are scaled per joint
by the effective inertia, which spans 2.1 to 0.07 kg·m² on this arm.

Run: python examples/ur5_joint_space.py [--out DIR]
"""

import numpy as np
from _common import ALPHA, example_arguments, simulate_and_report

from fjmanip import DMSAC, DSAC, JointSpaceOutput, PolylineTrajectory
from fjmanip.controllers.tuning import scaled_dmsac_gains, scaled_dsac_gains
from fjmanip.plant import flexible_arm

args = example_arguments(__doc__, duration=8.0)
plant = flexible_arm("ur5")
output = JointSpaceOutput(alpha=ALPHA).bind(plant.link)
q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])  # rad
step = np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.4])  # rad, out and back in 3 s each
trajectory = PolylineTrajectory([q0, q0 + step, q0], durations=[3.0, 3.0])
controllers = {
    "dsac": DSAC(scaled_dsac_gains(plant, output, q0, 2000.0, 5000.0, 2.0, 5.0)),
    "dmsac": DMSAC(scaled_dmsac_gains(plant, output, q0, 2000.0, 5000.0)),
}
for name, controller in controllers.items():
    simulate_and_report(
        f"UR5, {name.upper()}, joint space",
        f"ur5_joint_{name}",
        plant,
        controller,
        output,
        args.out,
        trajectory=trajectory,
        duration=args.duration,
        q0=q0,
    )
