"""Generated from the registries: every built-in model has a compiled counterpart and a test.

The parameters come from :data:`fjmanip.motor.STIFFNESS_MODELS`,
:data:`fjmanip.motor.FRICTION_MODELS`, :data:`fjmanip.motor.layer.COUPLING_MODES` and
:data:`fjmanip.loop.compiled.COMPILED_CONTROLLERS`: a model or law added to one of them
without an example here, or without its compiled form (a function in drive.hpp), fails
these tests.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import fjmanip
from fjmanip.loop.compiled import COMPILED_CONTROLLERS
from fjmanip.motor import (
    FRICTION_MODELS,
    HYSTERESIS_MODELS,
    STIFFNESS_MODELS,
    CoulombViscousFriction,
    CubicSoftWindupStiffness,
    DahlHysteresis,
    LinearStiffness,
    LuGreFriction,
    MotorLayer,
    NoFriction,
    StribeckFriction,
    TanhFriction,
    ThreeSlopeStiffness,
    ViscousFriction,
)
from fjmanip.motor.layer import COUPLING_MODES
from fjmanip.motor.stateful import StatefulElement
from fjmanip.plant import FreeFloatingPlant
from fjmanip.steppers import LieRK4Stepper, RK4Stepper
from fjmanip.steppers.native import (
    NATIVE_FRICTION,
    NATIVE_STATEFUL,
    NATIVE_STIFFNESS,
    NativeStepper,
    native_available,
    native_floating_plant,
    native_module,
)

pytestmark = pytest.mark.skipif(not native_available(), reason="compiled core not built")

#: One instance per registered model, for n joints.
STIFFNESS_EXAMPLES = {
    "linear": lambda n: LinearStiffness(np.linspace(300.0, 900.0, n)),
    "cubic_soft_windup": lambda n: CubicSoftWindupStiffness(
        np.linspace(20.0, 40.0, n), np.linspace(400.0, 700.0, n), np.linspace(50.0, 100.0, n), 2.0
    ),
    # breakpoints at 2/300 and 2/300 + 3/600 rad: the ±0.02 rad deflections below cross both
    "three_slope": lambda n: ThreeSlopeStiffness(
        np.full(n, 300.0), np.full(n, 600.0), np.linspace(900.0, 1200.0, n), 2.0, 5.0
    ),
}
FRICTION_EXAMPLES = {
    "none": lambda n: NoFriction(),
    "viscous": lambda n: ViscousFriction(np.linspace(0.1, 0.4, n)),
    "tanh": lambda n: TanhFriction(np.tile([[0.2], [30.0], [3.0], [0.1], [8.0], [0.05]], (1, n))),
    "coulomb_viscous": lambda n: CoulombViscousFriction(
        np.linspace(0.2, 0.4, n), np.linspace(0.3, 0.5, n), 0.1, 0.15, 0.05
    ),
    "stribeck": lambda n: StribeckFriction(0.2, np.linspace(0.3, 0.5, n), 0.5, 0.1, 1.5, 0.05),
    "lugre": lambda n: LuGreFriction(200.0, 1.0, 0.05, 0.2, np.linspace(0.3, 0.5, n), 0.05),
}
HYSTERESIS_EXAMPLES = {
    "dahl": lambda n: DahlHysteresis(np.linspace(80.0, 120.0, n), np.linspace(0.3, 0.5, n)),
}


def test_every_registered_model_has_an_example_and_a_compiled_branch():
    for name, cls in STIFFNESS_MODELS.items():
        assert name in STIFFNESS_EXAMPLES, f"add an example of stiffness model {name!r} here"
        assert cls in NATIVE_STIFFNESS, f"{name!r}: a branch in plant.hpp, NATIVE_STIFFNESS"
    for name, cls in FRICTION_MODELS.items():
        assert name in FRICTION_EXAMPLES, f"add an example of friction model {name!r} here"
        table = NATIVE_STATEFUL if issubclass(cls, StatefulElement) else NATIVE_FRICTION
        assert cls in table, f"{name!r}: a form in drive.hpp, NATIVE_FRICTION/NATIVE_STATEFUL"
    for name, cls in HYSTERESIS_MODELS.items():
        assert name in HYSTERESIS_EXAMPLES, f"add an example of hysteresis model {name!r} here"
        assert cls in NATIVE_STATEFUL, f"{name!r}: a form in drive.hpp's kStatefulForms"
    assert set(STIFFNESS_EXAMPLES) == set(STIFFNESS_MODELS.names())
    assert set(FRICTION_EXAMPLES) == set(FRICTION_MODELS.names())


@pytest.mark.parametrize("n", [1, 4])
def test_each_models_spec_matches_its_compiled_form(n):
    """The spec's form name is in drive.hpp's table, and its parameter table has its rows."""
    lib = native_module()
    stateful = (NATIVE_STATEFUL, dict(lib.stateful_forms()))
    for examples, table, forms in (
        (STIFFNESS_EXAMPLES, NATIVE_STIFFNESS, dict(lib.stiffness_forms())),
        (FRICTION_EXAMPLES, NATIVE_FRICTION, dict(lib.friction_forms())),
        (HYSTERESIS_EXAMPLES, *stateful),
    ):
        for make in examples.values():
            model = make(n)
            if isinstance(model, StatefulElement):
                table, forms = stateful
            assert table[type(model)] == type(model).native_name
            params = model.native_parameters(n)
            assert params.shape == (forms[type(model).native_name], n)
            assert params.dtype == np.float64 and params.flags.c_contiguous


def test_a_subclass_of_a_built_in_model_runs_on_the_numpy_stepper():
    """A user's subclass may change the law: only the exact built-in types are compiled."""

    class Stiffer(LinearStiffness):
        def torque(self, deflection):
            return 2.0 * super().torque(deflection)

    link = fjmanip.load_robot("planar_three_link")
    motor = MotorLayer(np.full(3, 0.05), Stiffer(np.full(3, 500.0)), NoFriction())
    reason = NativeStepper.unsupported_reason(fjmanip.FlexibleJointPlant(link, motor))
    assert reason is not None and "Stiffer" in reason


#: The drive elements beside the spring and friction, each alone (every one is compiled).
DRIVES = {
    "plain": {},
    "damped": {"damping": 1.2},
    "backlash": {"backlash": 0.01},
    "smooth_backlash": {"backlash": 0.01, "backlash_smoothing": 1e-3, "damping": 0.5},
    "motor_friction": {"motor_friction": "stribeck"},
    "motor_lugre": {"motor_friction": "lugre"},
    "hysteresis": {"hysteresis": "dahl"},
    "all": {
        "damping": 0.8,
        "backlash": 0.01,
        "backlash_smoothing": 1e-3,
        "motor_friction": "lugre",
        "hysteresis": "dahl",
    },
}


def _motor(stiffness, friction, coupling, n, drive="plain"):
    examples = {**FRICTION_EXAMPLES, **HYSTERESIS_EXAMPLES}
    extra = {
        k: examples[v](n) if isinstance(v, str) else np.full(n, v) * np.linspace(0.5, 1.5, n)
        for k, v in DRIVES[drive].items()
    }
    return MotorLayer(np.linspace(0.02, 0.06, n), STIFFNESS_EXAMPLES[stiffness](n),
                      FRICTION_EXAMPLES[friction](n), coupling=coupling, **extra)  # fmt: skip


CASES = list(itertools.product(STIFFNESS_MODELS.names(), FRICTION_MODELS.names()))


def test_a_users_stateful_element_runs_on_numpy_and_the_reason_says_so():
    """Only the built-in stateful elements' exact types are compiled."""

    class MyDahl(DahlHysteresis):
        pass

    link = fjmanip.load_robot("planar_three_link")
    motor = MotorLayer(np.full(3, 0.05), LinearStiffness(np.full(3, 500.0)),
                       hysteresis=MyDahl(np.full(3, 50.0), 0.5))  # fmt: skip
    plant = fjmanip.FlexibleJointPlant(link, motor)
    reason = NativeStepper.unsupported_reason(plant)
    assert reason is not None and "internal states" in reason and "MyDahl" in reason
    assert fjmanip.steppers.make_stepper(plant, 1e-3, 1).backend == "numpy"


def _with_internal(plant, z, rng):
    """z with small random internal states appended (bristles, hysteresis torques)."""
    w = rng.normal(scale=1e-3, size=plant.internal_size)
    return np.concatenate([z, w])


@pytest.mark.parametrize("drive", DRIVES)
@pytest.mark.parametrize("coupling", COUPLING_MODES)
@pytest.mark.parametrize(("stiffness", "friction"), CASES)
def test_compiled_step_equals_numpy_on_a_fixed_base(stiffness, friction, coupling, drive, rng):
    link = fjmanip.load_robot("planar_three_link")  # planar: every coupling mode applies
    motor = _motor(stiffness, friction, coupling, link.n, drive)
    _compiled_steps_equal_numpy(fjmanip.FlexibleJointPlant(link, motor), rng)


@pytest.mark.parametrize("coupling", [c for c in COUPLING_MODES if c != "constant"])
@pytest.mark.parametrize(("stiffness", "friction"), CASES)
def test_every_element_at_once_on_a_spatial_fixed_base_arm(stiffness, friction, coupling, rng):
    link = fjmanip.load_robot("ur5")
    plant = fjmanip.FlexibleJointPlant(link, _motor(stiffness, friction, coupling, link.n, "all"))
    _compiled_steps_equal_numpy(plant, rng)


def _compiled_steps_equal_numpy(plant, rng):
    """Five compiled steps from a random state (internal states too) equal NumPy's."""
    n = plant.n
    q = rng.uniform(-1, 1, n)
    z = np.concatenate([q, q + np.linspace(-0.02, 0.02, n), rng.normal(size=n), rng.normal(size=n)])
    z = _with_internal(plant, z, rng)
    tau = rng.normal(size=n)
    a, b = NativeStepper(plant, 1e-3, 2), RK4Stepper(plant, 1e-3, 2)
    for _ in range(5):
        za, zb = a.step(z, tau), b.step(z, tau)
        assert np.abs(za - zb).max() <= 1e-12 * max(1.0, np.abs(zb).max())
        z = zb


@pytest.mark.parametrize("drive", DRIVES)
@pytest.mark.parametrize("coupling", [c for c in COUPLING_MODES if c != "constant"])
@pytest.mark.parametrize(("stiffness", "friction"), CASES)
def test_compiled_rkmk4_equals_the_lie_stepper_on_a_free_base(
    stiffness, friction, coupling, drive, rng
):
    link = fjmanip.load_robot("ur5", gravity=False)
    plant = FreeFloatingPlant(link, _motor(stiffness, friction, coupling, link.n, drive))
    n = plant.n
    q = rng.uniform(-1, 1, n)
    z = plant.initial_state(
        q, rng.normal(size=n), q + np.linspace(-0.02, 0.02, n), rng.normal(size=n)
    )
    z[plant.state_parts["base_twist"]] += 0.2 * rng.normal(size=6)
    z[plant.state_size - plant.internal_size :] = rng.normal(scale=1e-3, size=plant.internal_size)
    tau = rng.normal(size=n)
    a, b = native_floating_plant(plant, 1e-3, 2), LieRK4Stepper(plant, 1e-3, 2)
    for _ in range(5):
        za, zb = np.asarray(a.step(z, tau)), b.step(z, tau)
        assert np.abs(za - zb).max() <= 1e-12 * max(1.0, np.abs(zb).max())
        z = zb


def _trajectory(output):
    """The paper's square, or in joint space its corners' joint angles."""
    from fjmanip.loop import PolylineTrajectory
    from fjmanip.outputs.kinematics import inverse_kinematics
    from fjmanip.paper import paper_initial_configuration, paper_robot, paper_trajectory

    square = paper_trajectory()
    if not isinstance(output, fjmanip.JointSpaceOutput):
        return square
    from fjmanip.paper import paper_output

    link, q = paper_robot(), paper_initial_configuration()
    corners = []
    for x in square.vertices:  # each corner's angles on the branch nearest the last
        q = q + np.remainder(inverse_kinematics(link, paper_output(), x, q_seed=q) - q + np.pi,
                             2 * np.pi) - np.pi  # fmt: skip
        corners.append(q)
    return PolylineTrajectory(corners, durations=np.diff(square.vertex_times))


def _stiffer(plant, scale):
    """The plant with its springs' tangent stiffness scaled (a nominal model for a law)."""
    from fjmanip.motor.stiffness import LinearStiffness

    k = plant.motor.stiffness.tangent_stiffness(np.zeros(plant.n)) * scale
    return fjmanip.FlexibleJointPlant(plant.link, plant.motor.replace(stiffness=LinearStiffness(k)))


def _law(cls, plant, output, ideal):
    """An instance of each compiled law for the paper's arm (a law added without one fails)."""
    from fjmanip.paper import paper_dmsac_gains, paper_dsac_gains, paper_initial_configuration

    m = output.dim
    if cls == "FeedbackLinearization on (x, y)":
        return fjmanip.FeedbackLinearization.design(plant, output, ideal)
    made = {
        fjmanip.DSAC: lambda: fjmanip.DSAC(paper_dsac_gains()),
        fjmanip.DMSAC: lambda: fjmanip.DMSAC(paper_dmsac_gains()),
        fjmanip.FixedGainComposite: lambda: fjmanip.FixedGainComposite([40.0] * m, 120.0),
        fjmanip.ModelBasedComposite: lambda: fjmanip.ModelBasedComposite(
            plant, output, ideal, kp=100.0, kd=20.0, kv=120.0
        ),
        fjmanip.MotorPDGravity: lambda: fjmanip.MotorPDGravity(
            plant, output, [400.0] * 2, [40.0] * 2
        ),
        fjmanip.TorqueFeedbackPBC: lambda: fjmanip.TorqueFeedbackPBC.design(
            plant, output, paper_initial_configuration(), 10.0
        ),
        fjmanip.TorqueFeedbackImpedance: lambda: fjmanip.TorqueFeedbackImpedance.design(
            plant, output, paper_initial_configuration(), 10.0
        ),
        fjmanip.FeedbackLinearization: lambda: fjmanip.FeedbackLinearization.design(
            plant, fjmanip.JointSpaceOutput(alpha=output.alpha).bind(plant.link), ideal
        ),
        fjmanip.DynamicFeedbackLinearization: lambda: fjmanip.DynamicFeedbackLinearization.design(
            plant, output, ideal
        ),  # on the task output; the coupled plants' cases: tests/controllers
        fjmanip.CorrectedComposite: lambda: fjmanip.CorrectedComposite(  # on DSAC; its
            fjmanip.DSAC(paper_dsac_gains()), _stiffer(plant, 100.0), output, ideal
        ),  # model's springs stiffer: the paper's arm has ε ~ 1, where the correction diverges
    }
    assert cls in made, f"add an instance of {cls.__name__} here"
    return made[cls]()


#: Each compiled law, and feedback linearisation once more on the task output (its jet).
ENGINE_CASES = [*COMPILED_CONTROLLERS, "FeedbackLinearization on (x, y)"]


@pytest.mark.parametrize("cls", ENGINE_CASES, ids=lambda c: getattr(c, "__name__", c))
def test_every_compiled_law_equals_the_python_engine(cls):
    from fjmanip.loop import build_loop, run_loop
    from fjmanip.paper import (
        paper_ideal_model,
        paper_initial_configuration,
        paper_output,
        paper_plant,
    )

    plant, out, ideal = paper_plant("nominal"), paper_output(), paper_ideal_model()

    def run(engine):
        ctrl = _law(cls, plant, out, ideal)
        output = getattr(ctrl, "output", out)  # a joint-space law brings its own
        loop = build_loop(plant, ctrl, output=output, trajectory=_trajectory(output),
                          ideal_model=ideal, duration=2.0,
                          q0=paper_initial_configuration())  # fmt: skip
        return run_loop(loop, engine)

    a, b = run("python"), run("compiled")
    assert b.metadata["engine"] == "compiled"
    for key in ("q", "qm", "dq", "dqm", "x"):
        assert np.abs(a.signal(key) - b.signal(key)).max() <= 1e-9, key


def test_each_compiled_law_hands_the_loop_a_typed_spec():
    """compiled_law() gives a CompiledLaw of its own code; gravity compensation adds g(q)."""
    import dataclasses

    from fjmanip.controllers.baselines import GravityCompensation
    from fjmanip.controllers.compiled_law import CompiledLaw
    from fjmanip.loop import build_loop
    from fjmanip.paper import paper_ideal_model, paper_output, paper_plant

    plant, out, ideal = paper_plant("nominal"), paper_output(), paper_ideal_model()
    codes = {}
    for cls in COMPILED_CONTROLLERS:
        ctrl = _law(cls, plant, out, ideal)
        output = getattr(ctrl, "output", out)
        loop = build_loop(plant, ctrl, output=output, trajectory=_trajectory(output),
                          ideal_model=ideal, duration=0.1)  # fmt: skip
        ctrl.reset(loop.dimensions())
        spec = ctrl.compiled_law()
        assert isinstance(spec, CompiledLaw) and dataclasses.is_dataclass(spec)
        assert spec.gravity is None and spec.kv.shape == (plant.n,)
        codes.setdefault(type(spec).code, type(spec))
        assert codes[type(spec).code] is type(spec), "two spec classes share a law code"
        wrapped = GravityCompensation(ctrl, plant)
        wrapped.reset(loop.dimensions())
        assert wrapped.compiled_law().gravity is plant.link
