"""The compiled stepper against the NumPy stepper and the reference accelerations."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from fjmanip import CubicSoftWindupStiffness, FlexibleJointPlant, MotorLayer, simulate
from fjmanip.errors import OptionalDependencyError, ParameterError
from fjmanip.motor.friction import FrictionModel, ViscousFriction
from fjmanip.paper import paper_controller, paper_initial_configuration, paper_plant
from fjmanip.plant import flexible_arm
from fjmanip.steppers import RK4Stepper, make_stepper
from fjmanip.steppers.native import NativeStepper, native_available, native_unsupported_reason

needs_native = pytest.mark.skipif(not native_available(), reason="compiled stepper not built")


def test_the_extension_is_built_wherever_a_compiler_is():
    # the build is optional, but an install with a C++ compiler must not silently lack it
    if shutil.which("c++") is None and shutil.which("g++") is None:
        pytest.skip("no C++ compiler on this machine")
    assert native_available(), (
        "a C++ compiler is present but fjmanip.steppers._core was not built: reinstall "
        "(pip install -e .) and read the build output (pip install -v shows it)"
    )


def _plants():
    link = paper_plant("nominal").link
    return {
        "nominal": paper_plant("nominal"),
        "nonlinear": paper_plant("nonlinear"),
        "nonlinear_consistent": paper_plant("nonlinear", consistent_inertia=True),
        "viscous_rotor_bodies": FlexibleJointPlant(
            link,
            MotorLayer(
                [0.5, 0.2],
                CubicSoftWindupStiffness([30.0, 20.0], [600.0, 400.0], [100.0, 50.0], 2.0),
                ViscousFriction([0.3, 0.1]),
                coupling="rotor_bodies",
            ),
        ),
        "ur5_rotor_bodies": flexible_arm("ur5"),
        "panda_rotor_bodies": flexible_arm("panda"),
    }


@needs_native
@pytest.mark.parametrize("name", list(_plants()))
def test_native_accelerations_and_steps_equal_numpy(name, rng):
    plant = _plants()[name]
    n = plant.n
    native, numpy_ = NativeStepper(plant, 1e-3, 2), RK4Stepper(plant, 1e-3, 2)
    buf = np.empty(4 * n)
    acc = plant.acceleration_kernel(buf)
    out = np.empty(2 * n)
    for _ in range(10):
        z = rng.normal(size=4 * n) * 0.4
        tau = rng.normal(size=n) * 3
        buf[:] = z
        acc(tau, out)
        np.testing.assert_allclose(native.accelerations(z, tau), out, rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(native.step(z, tau), numpy_.step(z, tau), rtol=0, atol=1e-12)
    x = rng.normal(size=4 * n) * 0.4
    np.testing.assert_allclose(native.step(x, tau), numpy_.step(x, tau), rtol=0, atol=1e-12)


@needs_native
@pytest.mark.parametrize("plant", ["nominal", "nonlinear"])
def test_closed_loop_is_the_same_on_both_backends(plant):
    runs = {
        b: simulate(
            "paper_two_link",
            paper_controller("dsac"),
            plant=plant,
            duration=2.0,
            q0=paper_initial_configuration(),
            backend=b,
        )
        for b in ("native", "numpy")
    }
    assert runs["native"].metadata["backend"] == "native"
    assert runs["numpy"].metadata["backend"] == "numpy"
    err = np.abs(runs["native"].q - runs["numpy"].q).max()
    print(f"{plant}: max |q_native - q_numpy| over 2 s = {err:.2e} rad")
    assert err < 1e-12


class _CoulombFriction(FrictionModel):
    """A user-defined friction model the compiled code does not know."""

    @property
    def n(self) -> None:
        return None

    def torque(self, dq):
        return 0.2 * np.sign(dq)


def test_user_models_fall_back_to_numpy():
    base = paper_plant("nominal")
    motor = MotorLayer(base.motor.rotor_inertia, base.motor.stiffness, _CoulombFriction())
    plant = FlexibleJointPlant(base.link, motor)
    assert "_CoulombFriction" in native_unsupported_reason(plant)
    assert isinstance(make_stepper(plant, 1e-3, 1, "auto"), RK4Stepper)
    if native_available():
        with pytest.raises(ParameterError, match="built-in models"):
            make_stepper(plant, 1e-3, 1, "native")


def test_unknown_backend_is_refused():
    with pytest.raises(ParameterError, match="backend"):
        make_stepper(paper_plant("nominal"), 1e-3, 1, "cuda")


MIXED = [("revolute", "0 0.6 0.8"), ("prismatic", "1 0 0"), ("revolute", "0 1 0")]
MIXED += [("prismatic", "0.6 0 0.8")]  # unaligned revolute, PX, RY, unaligned prismatic
REVOLUTE = [("revolute", "0 0.6 0.8"), ("revolute", "1 0 0"), ("revolute", "0.8 0 -0.6")]


def _joint_urdf(tmp_path, joints):
    """A serial arm with the given (type, axis) joints, offsets and full inertias."""
    body = ['<robot name="mixed"><link name="l0"/>']
    for i, (jtype, axis) in enumerate(joints, 1):
        body.append(
            f'<joint name="j{i}" type="{jtype}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0.1 0.2 0.3" rpy="0.1 -0.2 0.3"/><axis xyz="{axis}"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            f'<link name="l{i}"><inertial><origin xyz="0.05 0.1 -0.02" rpy="0.2 0 0.1"/>'
            f'<mass value="{1.0 + i}"/><inertia ixx="0.3" ixy="0.01" ixz="0.02" iyy="0.4" '
            'iyz="0.03" izz="0.5"/></inertial></link>'
        )
    body.append("</robot>")
    path = tmp_path / f"arm{len(joints)}.urdf"
    path.write_text("".join(body))
    return path


@needs_native
@pytest.mark.parametrize(("joints", "coupling"), [(MIXED, "none"), (REVOLUTE, "rotor_bodies")])
def test_every_supported_joint_type_and_gravity(tmp_path, rng, joints, coupling):
    from fjmanip import TanhFriction, load_robot

    link = load_robot(_joint_urdf(tmp_path, joints), gravity=True)
    kinds = {link.model.joints[j].shortname() for j in range(1, link.model.njoints)}
    assert "JointModelRevoluteUnaligned" in kinds
    if coupling == "none":
        assert {"JointModelPX", "JointModelRY", "JointModelPrismaticUnaligned"} <= kinds
    n = link.n
    motor = MotorLayer(
        np.linspace(0.1, 0.3, n),
        CubicSoftWindupStiffness([20.0] * n, [500.0] * n, [80.0] * n, 3.0),
        TanhFriction([0.5, 150.0, 50.0, 2.0, 100.0, 0.5]),
        coupling=coupling,
    )
    plant = FlexibleJointPlant(link, motor)
    native, numpy_ = NativeStepper(plant, 1e-3, 1), RK4Stepper(plant, 1e-3, 1)
    for _ in range(5):
        z = rng.normal(size=4 * n) * 0.3
        tau = rng.normal(size=n)
        np.testing.assert_allclose(native.step(z, tau), numpy_.step(z, tau), rtol=0, atol=1e-12)


def test_missing_extension_gives_a_clear_error(monkeypatch):
    import fjmanip.steppers.native as native

    monkeypatch.setattr(native, "_library", lambda: None)
    assert not native.native_available()
    plant = paper_plant("nominal")
    assert isinstance(make_stepper(plant, 1e-3, 1, "auto"), RK4Stepper)  # falls back
    with pytest.raises(OptionalDependencyError, match="C\\+\\+ compiler") as ei:
        make_stepper(plant, 1e-3, 1, "native")
    assert isinstance(ei.value, ImportError)
