"""The state of the art beside the paper's laws, on the paper's arm and the UR5.

Four controllers of the flexible-joint literature, each designed from the nominal model
by its documented rule, on the paper's arm (its square, in task space; its corners in
joint space) and on the UR5 (joint-space steps; a 10 cm square in 6-D pose):

* ``FeedbackLinearization`` (Spong 1987): the reduced model's exact linearisation, in joint
  space or on the output, four error poles at the ideal model's bandwidth. It inverts the
  reduced model, so on the UR5 it runs with the rotors' inertial coupling left out
  (``coupling="none"``): on the UR5's own drive, with rotors as bodies, static feedback
  does not linearise the arm and the law diverges.
* ``DynamicFeedbackLinearization`` (De Luca and Lucibello 1998): the exact linearisation of
  the coupled model by dynamic feedback, on the UR5's own drive (rotors as bodies, chains of
  coupled links d = 3: relative degree 10), in joint space and in 6-D pose.
* ``TorqueFeedbackPBC`` and ``TorqueFeedbackImpedance`` (Albu-Schäffer, Ott, Hirzinger
  2007; Ott 2008): joint-torque feedback that halves the rotors' apparent inertia where the
  sampling allows it, and a motor-side PD with gravity compensated on the static
  equilibrium, or that PD as a Cartesian impedance on the output. The impedance is
  designed at the start; on the paper's square the joint damping JᵀD_xJ it implies grows
  past what one control period of the halved rotor inertia holds, and it diverges.
* ``CorrectedComposite`` (Spong, Khorasani, Kokotović 1987): the paper's DMSAC with the
  integral-manifold correction (on the paper's arm it diverges: ε is close to 1 there).

Run: python examples/state_of_the_art.py [--out DIR]
"""

import numpy as np
from _common import ALPHA, describe_run, example_arguments, ideal_model

import fjmanip
from fjmanip import (
    CorrectedComposite,
    DynamicFeedbackLinearization,
    FeedbackLinearization,
    JointSpaceOutput,
    PolylineTrajectory,
    TaskSpaceOutput,
    TorqueFeedbackImpedance,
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
    describe(title, prefix, result, trajectory)


def describe(title, prefix, result, trajectory):
    """Print a run's status, its tracking error after 1 s and its peak torque, and plot."""
    describe_run(title, prefix, result, trajectory, args.out)


def report_or_divergence(*arguments):
    """:func:`report`, or the time and quantity of a divergence (a measured outcome too)."""
    try:
        report(*arguments)
    except fjmanip.SimulationDiverged as exc:
        print(f"{arguments[0]} [diverged at t = {exc.time:.3f} s: {exc.quantity}]")


def laws(plant, output, q0):
    """Each law designed on ``plant`` (the nominal model) for ``output`` from ``q0``."""
    im = ideal_model(output)
    return {
        "feedback linearisation": lambda: FeedbackLinearization.design(plant, output, im),
        "torque feedback + PBC": lambda: TorqueFeedbackPBC.design(plant, output, q0,
                                                                  im.bandwidth),
        "torque feedback + impedance": lambda: TorqueFeedbackImpedance.design(
            plant, output, q0, im.bandwidth),
    }  # fmt: skip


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
for space, output, path in (("joint space", joint, joint_square), ("task space", task, square)):
    for name, make in laws(paper, output, paper_q0).items():
        if name.endswith("impedance") and output is joint:
            continue  # the impedance is on a task-space output
        tag = name.split()[0] + ("_imp" if "impedance" in name else "")
        report_or_divergence(f"paper arm, {name}, {space}", f"paper_{tag}_{space[0]}",
                             paper, make(), output, path, 20.0, paper_q0)  # fmt: skip
report_or_divergence("paper arm, DMSAC + manifold correction, task space", "paper_manifold",
                     paper, CorrectedComposite(fjmanip.paper_controller("dmsac"), paper, task,
                                               ideal_model(task)),
                     task, square, 20.0, paper_q0)  # fmt: skip

# The UR5: joint-space steps out and back, and a 10 cm square in 6-D pose.
ur5 = flexible_arm("ur5")
reduced = fjmanip.FlexibleJointPlant(ur5.link, ur5.motor.replace(coupling="none"), "ur5")
q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])  # rad
step = np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.4])  # rad, out and back in 3 s each
steps = PolylineTrajectory([q0, q0 + step, q0], durations=[3.0, 3.0])
joint6 = JointSpaceOutput(alpha=ALPHA).bind(ur5.link)
start = ur5.link.frame_kinematics(q0, np.zeros(6))
pose = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation,
                       alpha=ALPHA)  # fmt: skip
s = 0.1  # m
offsets = np.array([[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s], [0, 0, 0]])
poses = [np.concatenate([start.position + d, np.zeros(3)]) for d in offsets]
pose_square = PolylineTrajectory(poses, speed=0.05, closed=True)
for space, output, path in (("joint space", joint6, steps), ("6-D pose", pose, pose_square)):
    for name, make in laws(ur5, output, q0).items():
        if name.endswith("impedance") and output is joint6:
            continue
        tag = name.split()[0] + ("_imp" if "impedance" in name else "")
        if name.startswith("feedback"):  # the reduced model's drive (module docstring)
            report_or_divergence(
                f"UR5 (reduced model), {name}, {space}", f"ur5_{tag}_{space[0]}", reduced,
                FeedbackLinearization.design(reduced, output, ideal_model(output)), output,
                path, args.duration, q0,
            )  # fmt: skip
            continue
        report_or_divergence(f"UR5, {name}, {space}", f"ur5_{tag}_{space[0]}", ur5, make(),
                             output, path, args.duration, q0)  # fmt: skip
    # the same arm's own, coupled drive, linearised by dynamic feedback
    report_or_divergence(f"UR5, dynamic feedback linearisation, {space}",
                         f"ur5_dynamic_{space[0]}", ur5,
                         DynamicFeedbackLinearization.design(ur5, output, ideal_model(output)),
                         output, path, args.duration, q0)  # fmt: skip
# The corrected composite on the UR5 in 6-D pose: DMSAC designed for the arm on its demo
# path (fjmanip.simulate with a law's name; the any-arm design), with the correction.
corrected = fjmanip.simulate("ur5", "dmsac_manifold", output="task:x,y,z,rx,ry,rz",
                             duration=args.duration)  # fmt: skip
describe("UR5, DMSAC + manifold correction, 6-D pose", "ur5_manifold", corrected, None)
