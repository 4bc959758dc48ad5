"""Exact feedback linearisation and joint-torque feedback with passivity-based control.

Two controllers of the flexible-joint literature beside the paper's laws, each designed
from the nominal model by its documented rule:

* ``FeedbackLinearization`` (Spong 1987): the reduced model's exact linearisation in joint
  space, four error poles at the ideal model's bandwidth. It inverts the reduced model, so
  it runs here on arms whose drive is that model: the paper's arm, and the UR5 with its
  rotors' inertial coupling left out (``coupling="none"``; on the UR5's own drive, with
  rotors as bodies, static feedback does not linearise the arm and the law diverges).
* ``TorqueFeedbackPBC`` (Albu-Schäffer, Ott, Hirzinger 2007): joint-torque feedback that
  halves the rotors' apparent inertia where the sampling allows it, and a motor-side PD
  with gravity compensated on the static equilibrium; on the paper's square (task space,
  through the inverse kinematics of the reference) and on the UR5 in joint space and 6-D
  pose.

Run: python examples/state_of_the_art.py [--out DIR]
"""

import numpy as np
from _common import ALPHA, example_arguments, ideal_model, report_figures

import fjmanip
from fjmanip import (
    FeedbackLinearization,
    JointSpaceOutput,
    PolylineTrajectory,
    TaskSpaceOutput,
    TorqueFeedbackPBC,
)
from fjmanip.outputs.kinematics import inverse_kinematics
from fjmanip.paper import paper_output, paper_plant
from fjmanip.plant import flexible_arm

args = example_arguments(__doc__, duration=8.0)


def report(title, prefix, plant, controller, output, trajectory, duration, q0):
    """Run, print the status, the tracking error after 1 s and the peak torque, and plot."""
    result = fjmanip.simulate(
        plant, controller, output=output, trajectory=trajectory,
        ideal_model=ideal_model(output), duration=duration, q0=q0,
    )  # fmt: skip
    after = result.t > 1.0
    error = np.abs(result.x - result.u_m[:, : output.dim])[after]
    peak, rms = error.max(axis=0), np.sqrt((error**2).mean(axis=0))
    cells = ", ".join(
        f"{c}: max {a:.4f} rms {b:.4f}"
        for c, a, b in zip(result.output_labels, peak, rms, strict=True)
    )
    print(f"{title} [{result.status}, {result.metadata['wall_time_s']:.1f} s wall]")
    print(f"  tracking error after the transient: {cells}")
    print(f"  peak torque (N·m): {np.round(np.abs(result.tau).max(axis=0), 2).tolist()}")
    report_figures(result, trajectory, args.out, prefix, title)


# The paper's arm: its square, in task space, and the square's corners in joint space.
paper = paper_plant("nominal")
paper_q0 = fjmanip.paper_initial_configuration()
square = fjmanip.paper_trajectory()
task = paper_output()
corners, q = [], paper_q0
for x in square.vertices:  # each corner's angles on the branch nearest the last
    q = q + np.remainder(inverse_kinematics(paper.link, task, x, q_seed=q) - q + np.pi,
                         2 * np.pi) - np.pi  # fmt: skip
    corners.append(q)
joint_square = PolylineTrajectory(corners, durations=np.diff(square.vertex_times))
joint = JointSpaceOutput(alpha=task.alpha).bind(paper.link)
report("paper arm, feedback linearisation, joint space", "paper_fl", paper,
       FeedbackLinearization.design(paper, joint, ideal_model(joint)), joint, joint_square,
       20.0, paper_q0)  # fmt: skip
report("paper arm, torque feedback + PBC, task space", "paper_pbc", paper,
       TorqueFeedbackPBC.design(paper, task, paper_q0, ideal_model(task).bandwidth), task,
       square, 20.0, paper_q0)  # fmt: skip

# The UR5: joint-space steps out and back, and a 10 cm square in 6-D pose.
ur5 = flexible_arm("ur5")
reduced = fjmanip.FlexibleJointPlant(ur5.link, ur5.motor.replace(coupling="none"), "ur5")
q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])  # rad
step = np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.4])  # rad, out and back in 3 s each
steps = PolylineTrajectory([q0, q0 + step, q0], durations=[3.0, 3.0])
joint6 = JointSpaceOutput(alpha=ALPHA).bind(ur5.link)
report("UR5 (reduced model), feedback linearisation, joint space", "ur5_fl", reduced,
       FeedbackLinearization.design(reduced, joint6, ideal_model(joint6)), joint6, steps,
       args.duration, q0)  # fmt: skip
report("UR5, torque feedback + PBC, joint space", "ur5_pbc_joint", ur5,
       TorqueFeedbackPBC.design(ur5, joint6, q0, ideal_model(joint6).bandwidth), joint6,
       steps, args.duration, q0)  # fmt: skip
start = ur5.link.frame_kinematics(q0, np.zeros(6))
pose = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation,
                       alpha=ALPHA)  # fmt: skip
s = 0.1  # m
offsets = np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
poses = [np.concatenate([start.position + d, np.zeros(3)]) for d in offsets]
report("UR5, torque feedback + PBC, 6-D pose", "ur5_pbc_pose", ur5,
       TorqueFeedbackPBC.design(ur5, pose, q0, ideal_model(pose).bandwidth), pose,
       PolylineTrajectory(poses, speed=0.05, closed=True), args.duration, q0)  # fmt: skip
