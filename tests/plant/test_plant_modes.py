"""One plant class per coupling mode, chosen by the motor layer; pickling; refusals."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from fjmanip import FlexibleJointPlant, LinearStiffness, MotorLayer, load_robot
from fjmanip.errors import ParameterError
from fjmanip.motor import COUPLING_MODES
from fjmanip.plant import ConstantCouplingPlant, ReducedPlant, RotorBodyPlant, flexible_arm
from fjmanip.robot import write_planar_chain


def test_the_motor_layer_picks_the_plant_class(paper_robot):
    classes = {"none": ReducedPlant, "constant": ConstantCouplingPlant}
    classes["rotor_bodies"] = RotorBodyPlant
    assert set(FlexibleJointPlant.modes()) == set(COUPLING_MODES) == set(classes)
    for mode, cls in classes.items():
        plant = FlexibleJointPlant(
            paper_robot, MotorLayer([0.2, 0.2], LinearStiffness(100.0 * np.ones(2)), coupling=mode)
        )
        assert type(plant) is cls and plant.coupling == mode


def test_a_class_refuses_another_mode(paper_robot):
    with pytest.raises(ParameterError, match="coupling"):
        RotorBodyPlant(paper_robot, MotorLayer([0.2, 0.2], LinearStiffness([1.0, 1.0])))
    with pytest.raises(ParameterError, match="no other plant class"):

        class Again(FlexibleJointPlant, coupling="none"):
            pass


@pytest.mark.parametrize("mode", COUPLING_MODES)
def test_a_plant_pickles_to_the_same_dynamics(paper_robot, mode, rng):
    motor = MotorLayer([0.2, 0.3], LinearStiffness([100.0, 80.0]), coupling=mode)
    plant = FlexibleJointPlant(paper_robot, motor, name="p")
    other = pickle.loads(pickle.dumps(plant))
    assert type(other) is type(plant) and other.name == "p"
    z, tau = rng.normal(size=8), rng.normal(size=2)
    np.testing.assert_array_equal(other.rhs(z, tau), plant.rhs(z, tau))


def test_spatial_plant_pickles():
    plant = flexible_arm("ur5")
    z = np.linspace(-0.5, 0.5, 24)
    np.testing.assert_array_equal(
        pickle.loads(pickle.dumps(plant)).rhs(z, np.ones(6)), plant.rhs(z, np.ones(6))
    )


def test_constant_coupling_with_an_indefinite_schur_complement_is_refused(tmp_path):
    link = load_robot(write_planar_chain(tmp_path / "c.urdf", [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]))
    with pytest.raises(ParameterError, match="positive definiteness"):
        FlexibleJointPlant(
            link, MotorLayer([1.0] * 3, LinearStiffness([100.0] * 3), coupling="constant")
        )
    # the consistent variant and small rotors are fine
    FlexibleJointPlant(
        link,
        MotorLayer(
            [1.0] * 3, LinearStiffness([100.0] * 3), coupling="constant", rotor_on_link_inertia=True
        ),
    )
    FlexibleJointPlant(
        link, MotorLayer([0.01] * 3, LinearStiffness([100.0] * 3), coupling="constant")
    )
