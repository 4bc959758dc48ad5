"""The base as a component: what differs between a fixed and a free base is asked of it."""

from __future__ import annotations

import pytest

import fjmanip
from fjmanip.errors import ParameterError
from fjmanip.loop.events import StiffnessChange
from fjmanip.paper import paper_controller, paper_plant
from fjmanip.plant import FIXED_BASE, FixedBase, FreeFloatingBase, FreeFloatingPlant
from fjmanip.steppers import LieRK4Stepper, RK4Stepper, make_stepper


@pytest.fixture(scope="module")
def plants():
    fixed = fjmanip.plant.flexible_arm("planar_three_link", gravity=False)
    return fixed, FreeFloatingPlant(fixed.link, fixed.motor)


def test_each_plant_holds_its_base(plants):
    fixed, free = plants
    assert fixed.base is FIXED_BASE and isinstance(fixed.base, FixedBase)
    assert isinstance(free.base, FreeFloatingBase) and free.base.spacecraft is free.spacecraft
    assert (fixed.base.free, free.base.free) == (fixed.floating, free.floating) == (False, True)


def test_the_state_size_is_the_joints_plus_the_bases_entries(plants):
    for plant in plants:
        assert plant.state_size == 4 * plant.n + plant.base.state_entries
    assert plants[1].initial_state([0.1] * plants[1].n).shape == (plants[1].state_size,)


@pytest.mark.parametrize("backend", ["numpy", "native", "lie"])
def test_the_base_says_which_steppers_integrate_it(plants, backend):
    for plant in plants:
        ok = backend in plant.base.steppers
        assert (plant.base.stepper_reason(backend) is None) == ok
    assert RK4Stepper.unsupported_reason(plants[1]) == plants[1].base.stepper_hint
    assert LieRK4Stepper.unsupported_reason(plants[0]) == plants[0].base.stepper_hint
    with pytest.raises(ParameterError, match="Lie-group"):
        make_stepper(plants[1], 1e-3, 1, "numpy")


def test_events_are_refused_on_a_free_base_with_the_bases_reason(plants):
    assert plants[0].base.events_reason is None
    event = StiffnessChange(0.5, 0.5)
    paper = paper_plant("nominal")
    on_craft = FreeFloatingPlant(paper.link, paper.motor)
    with pytest.raises(ParameterError, match="fixed-base plants") as caught:
        fjmanip.simulate(on_craft, paper_controller("dsac"), duration=0.01, events=[event])
    assert on_craft.base.events_reason in str(caught.value)
