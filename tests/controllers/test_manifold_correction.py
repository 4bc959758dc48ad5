"""The corrected composite: its frozen slow law, its manifold derivatives, its order in ε."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fjmanip
from fjmanip.controllers import CorrectedComposite, FixedGainComposite
from fjmanip.controllers.base import LoopDimensions
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.motor.stiffness import LinearStiffness
from fjmanip.paper import (
    paper_dmsac_gains,
    paper_dsac_gains,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_plant,
)
from fjmanip.plant.rigid import rigid_limit
from fjmanip.steppers import native_available

ENGINE = "compiled" if native_available() else "python"


def _reduced(scale=1.0):
    """The paper's arm with the reduced model's drive: linear springs k·scale, no friction."""
    nominal = paper_plant("nominal")
    motor = nominal.motor
    k = motor.stiffness.tangent_stiffness(np.zeros(nominal.n)) * scale
    motor = motor.replace(stiffness=LinearStiffness(k), friction=None, coupling="none")
    return fjmanip.FlexibleJointPlant(nominal.link, motor)


def _dims(n=2, m=2, samples=10):
    return LoopDimensions(n=n, m=m, n_m=2 * m, p_m=2 * m, dt=1e-3, samples=samples)


def test_frozen_force_is_the_last_calls_u():
    """DSAC's frozen_force at the last call's own arguments is the u that call used."""
    rng = np.random.default_rng(2)
    ctrl = fjmanip.DSAC(paper_dsac_gains(), output_transform=[[1.0, 0.3], [-0.2, 1.1]])
    ctrl.reset(_dims())
    for _ in range(3):
        e, xm, um = rng.normal(size=2), rng.normal(size=4), rng.normal(size=4)
        meas = fjmanip.Measurement(0.0, *(np.zeros(2),) * 4, np.zeros(2), np.zeros(2),
                                   np.eye(2), np.zeros(2), xm, um, np.zeros(2), e)  # fmt: skip
        tau = ctrl(0.0, meas)
        np.testing.assert_allclose(ctrl.frozen_force(e, xm, um), ctrl.log()["u"][-1], rtol=1e-14)
        np.testing.assert_allclose(tau, ctrl.log()["u"][-1], rtol=1e-14)  # J = I, q̇ = q̇_m


def _corrected(plant, law=None):
    out, im = paper_output(), paper_ideal_model()
    law = law if law is not None else FixedGainComposite([60.0, 60.0], 0.0)
    return CorrectedComposite(law, plant, out, im), out, im


def test_the_slow_model_is_the_rigid_limit():
    """q̈_s of the correction is the rigid plant's (13)–(14) acceleration under τ_s."""
    plant = _reduced()
    ctrl, out, im = _corrected(plant)
    rng = np.random.default_rng(4)
    q, dq = paper_initial_configuration() + 0.1 * rng.normal(size=2), 0.1 * rng.normal(size=2)
    xm, um = rng.normal(size=4), rng.normal(size=4)
    a, L, _ = ctrl._point(q, dq, xm, um)
    sample = out.evaluate(plant.link, q, dq)
    tau = sample.jacobian.T @ ctrl.slow.frozen_force(im.C @ xm - out.y(sample), xm, um)
    rigid = rigid_limit(plant)
    z = np.concatenate((q, q, dq, dq))
    np.testing.assert_allclose(a, rigid.rhs(z, tau)[4:6], rtol=1e-10, atol=1e-12)
    M = plant.link.mass_matrix(q)
    np.testing.assert_allclose(L, M @ a + plant.link.nonlinear_effects(q, dq), rtol=1e-9)


@pytest.mark.parametrize("law", ["fixed_gain", "dsac"])
def test_the_manifold_derivatives_are_the_quasi_steady_state_flows(law):
    """L̇_s and L̈_s against differences of L_s along an accurate solution of (13) and (7).

    For DSAC the solution carries its integral gain, K̇_I = diag{e rᵀ}Γ_I − σK_I.
    """
    plant = _reduced()
    slow = (
        FixedGainComposite([60.0, 60.0], 0.0)
        if law == "fixed_gain"
        else fjmanip.DSAC(paper_dsac_gains(), output_transform=[[1.0, 0.3], [-0.2, 1.1]])
    )
    ctrl, _, im = _corrected(plant, slow)
    ctrl.reset(_dims())
    adaptive = law != "fixed_gain"
    shape = slow.integral_gain().shape if adaptive else (0,)
    rate = np.array([0.3, -0.2])  # a ramp command: u̇_m = [ẋ_rd; 0] exactly
    x0 = np.array([6.0, -6.0])

    def command(t):
        return np.concatenate((x0 + rate * t, rate))

    def gain(s):
        return s[8:].reshape(shape) if adaptive else None

    def flow(t, s):
        q, dq, xm = s[:2], s[2:4], s[4:8]
        a, _, dK = ctrl._point(q, dq, xm, command(t), gain(s))
        dK = np.zeros(0) if dK is None else dK.ravel()
        return np.concatenate((dq, a, im.A @ xm + im.B @ command(t), dK))

    q0 = paper_initial_configuration()
    K0 = np.full(int(np.prod(shape)), 0.5) if adaptive else np.zeros(0)
    s0 = np.concatenate((q0, [0.05, -0.03], x0 + 0.2, rate, K0))
    t0, h = 0.3, 1e-3
    ts = t0 + h * np.arange(-2, 3)
    sol = solve_ivp(flow, (0.0, ts[-1]), s0, method="DOP853", rtol=1e-12, atol=1e-12,
                    dense_output=True)  # fmt: skip
    states = sol.sol(ts).T
    L = np.array([ctrl._point(s[:2], s[2:4], s[4:8], command(t), gain(s))[1]
                  for t, s in zip(ts, states, strict=True)])  # fmt: skip
    dL = (L[0] - 8 * L[1] + 8 * L[3] - L[4]) / (12 * h)
    ddL = (-L[0] + 16 * L[1] - 30 * L[2] + 16 * L[3] - L[4]) / (12 * h * h)
    s = states[2]
    if adaptive:
        slow.K.K_I_c = gain(s).copy()
    L0, dL_c, ddL_c = ctrl.manifold(s[:2], s[2:4], s[4:8], command(t0), np.zeros(2))
    print(law, np.abs(dL_c - dL).max() / np.abs(dL).max(),
          np.abs(ddL_c - ddL).max() / np.abs(ddL).max())  # fmt: skip
    np.testing.assert_allclose(L0, L[2], rtol=1e-12)
    assert np.abs(dL_c - dL).max() < 1e-6 * np.abs(dL).max(), (dL_c, dL)
    assert np.abs(ddL_c - ddL).max() < 1e-4 * np.abs(ddL).max(), (ddL_c, ddL)


_RIGID: dict[float, np.ndarray] = {}


def _deviation(scale, corrected, dt, duration=1.5):
    """q − q_s of the flexible loop from the rigid one (13), started on the slow manifold.

    A regulation to a set point in joint space with constant gains (the linearised loop's
    boundary layer is damped at these gains), so that the correction's derivatives are
    exact: the ideal model rests at the set point and the command is constant.
    """
    plant = _reduced(scale)
    out = fjmanip.JointSpaceOutput(alpha=2.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(2, 10.0, 0.9, 2.0)
    ctrl = CorrectedComposite(FixedGainComposite([60.0, 60.0], 60.0), plant, out, im)
    q0 = paper_initial_configuration()
    q_t = q0 + np.array([0.2, -0.15])
    hold = CallableTrajectory(lambda t: (q_t, np.zeros(2)), 2)
    x_m0 = np.concatenate((q_t, np.zeros(2)))
    L0, dL0, _ = ctrl.manifold(q0, np.zeros(2), x_m0, x_m0.copy())
    k = plant.motor.stiffness.tangent_stiffness(np.zeros(2))
    common = dict(output=out, trajectory=hold, ideal_model=im, duration=duration, dt=dt,
                  q0=q0, x_m0=x_m0)  # fmt: skip
    law = ctrl if corrected else ctrl.law
    flexible = run_loop(build_loop(plant, law, qm0=q0 + L0 / k, dqm0=dL0 / k, **common), ENGINE)
    if dt not in _RIGID:  # the rigid plant runs on the Python engine
        _RIGID[dt] = run_loop(build_loop(rigid_limit(plant), ctrl.law, **common)).q
    return flexible.q - _RIGID[dt]


@pytest.mark.slow
def test_the_correction_leaves_no_first_order_manifold_error():
    """The composite leaves (13) by O(ε²) = O(1/k); the corrected one by less than that.

    Four times stiffer, the composite's deviation falls four times. The corrected loop's
    is the sampling's O(dt) (it halves with dt); extrapolated to dt → 0 (Richardson on
    the signals), what is left is far below the composite's at both stiffnesses.
    """
    dt = 2e-5
    plain, coarse, fine, rest = {}, {}, {}, {}
    for scale in (4.0, 16.0):
        plain[scale] = np.abs(_deviation(scale, False, dt)).max()
        a, b = _deviation(scale, True, dt), _deviation(scale, True, dt / 2)[::2]
        coarse[scale], fine[scale] = np.abs(a).max(), np.abs(b).max()
        rest[scale] = np.abs(2 * b - a).max()
    print(f"composite {plain}, corrected at dt {coarse}, at dt/2 {fine}, dt -> 0 {rest}")
    assert 3.5 < plain[4.0] / plain[16.0] < 4.6
    for scale in (4.0, 16.0):
        assert 0.4 < fine[scale] / coarse[scale] < 0.6
        assert rest[scale] < 1e-5 * plain[scale]


def _task_deviation(scale, corrected, rigid_runs, dt=1e-4):
    """max |x − x_s| of DMSAC (the paper's gains) on the paper's output, from the manifold."""
    plant = _reduced(scale)
    out, im = paper_output(), paper_ideal_model()
    ctrl = CorrectedComposite(fjmanip.DMSAC(paper_dmsac_gains()), plant, out, im)
    q0 = paper_initial_configuration()
    x_t = out.position(plant.link, q0) + np.array([-0.4, 0.3])
    hold = CallableTrajectory(lambda t: (x_t, np.zeros(2)), 2)
    x_m0 = np.concatenate((x_t, np.zeros(2)))
    common = dict(output=out, trajectory=hold, ideal_model=im, duration=2.0, dt=dt, q0=q0,
                  x_m0=x_m0)  # fmt: skip
    ctrl.reset(build_loop(plant, ctrl, **common).dimensions())  # K_I = 0, as at the start
    L0, dL0, _ = ctrl.manifold(q0, np.zeros(2), x_m0, x_m0.copy())
    k = plant.motor.stiffness.tangent_stiffness(np.zeros(2))
    law = ctrl if corrected else ctrl.law
    flexible = run_loop(build_loop(plant, law, qm0=q0 + L0 / k, dqm0=dL0 / k, **common), ENGINE)
    if not rigid_runs:
        rigid = build_loop(rigid_limit(plant), fjmanip.DMSAC(paper_dmsac_gains()), **common)
        rigid_runs.append(run_loop(rigid).x)
    return np.abs(flexible.x - rigid_runs[0]).max()


@pytest.mark.slow
def test_the_adaptive_correction_in_task_space_follows_the_quasi_steady_state():
    """DMSAC adapting on the paper's task output: the correction, with K_I moving along its
    differences, takes the loop from O(1/k) off the rigid loop to the sampling's error."""
    rigid: list = []
    for scale in (16.0, 64.0):
        plain = _task_deviation(scale, False, rigid)
        fixed = _task_deviation(scale, True, rigid)
        print(f"stiffness x{scale:g}: composite {plain:.3g} m, corrected {fixed:.3g} m")
        assert fixed < 1e-3 * plain


def test_bad_laws_and_loops_are_refused():
    plant = _reduced()
    out, im = paper_output(), paper_ideal_model()
    with pytest.raises(ParameterError, match="composite law"):
        CorrectedComposite(fjmanip.ModelBasedComposite(plant, out, im, 1.0, 1.0, 1.0), plant,
                           out, im)  # fmt: skip
    with pytest.raises(ParameterError, match="step"):
        CorrectedComposite(fjmanip.DMSAC(paper_dmsac_gains()), plant, out, im, step=0.0)
    ctrl = CorrectedComposite(fjmanip.DMSAC(paper_dmsac_gains()), plant, out, im)
    with pytest.raises(DimensionError, match="p_m = 2m"):
        ctrl.reset(LoopDimensions(n=2, m=2, n_m=4, p_m=2, dt=1e-3, samples=10))
