"""The paper's robustness study as a campaign scenario: its arm, plants, laws and square.

Every controller is designed on the *nominal* plant (its model, gains and the fixed gains
frozen from a nominal DMSAC run, once, in the parent); the parameters vary the *true*
plant, the gains and the sensors of each run.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..controllers.base import Controller
from ..controllers.baselines import FixedGainComposite, ModelBasedComposite, MotorPDGravity
from ..controllers.composite import DMSAC, DSAC
from ..controllers.dynamic_feedback import DynamicFeedbackLinearization
from ..controllers.feedback_linearization import FeedbackLinearization
from ..controllers.manifold_correction import CorrectedComposite
from ..controllers.torque_feedback import TorqueFeedbackImpedance, TorqueFeedbackPBC
from ..errors import ParameterError
from ..loop.closed_loop import ClosedLoop, build_loop
from ..loop.events import Event, MeasurementNoise, PayloadCapture
from ..motor.friction import TanhFriction
from ..motor.stiffness import CubicSoftWindupStiffness, LinearStiffness
from ..paper.compare import CONTROLLERS, frozen_fixed_gain
from ..paper.preset import (
    PAPER,
    paper_dmsac_gains,
    paper_dsac_gains,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)
from ..plant.base import FlexibleJointPlant
from ..plant.rigid import RigidPlant
from .perturb import per_joint, perturbed_motor, scaled_gains, scaled_link, varies
from .scenario import Parameter, Scenario
from .space import ParameterSpace

__all__ = ["PaperStudy"]

_PARAMETERS = {
    "controller": Parameter("the control law", "choice", CONTROLLERS),
    "stiffness": Parameter("joint stiffness of every joint, N·m/rad (linear plants)"),
    "stiffness_scale": Parameter("factor on every joint's spring (stiffness_scale[i]: one)"),
    "rotor_inertia_scale": Parameter("factor on every rotor inertia J_m ([i]: one)"),
    "link_mass_scale": Parameter("factor on every link's mass and inertia"),
    "payload_mass": Parameter("payload at the end effector from t = 0, kg", "nonnegative"),
    "friction_scale": Parameter(
        "factor on the tanh friction's torque terms (nonlinear plant; [i]: one joint)"
    ),
    "a1": Parameter("cubic stiffness coefficient (A3), N·m/rad³ (nonlinear plant)", "nonnegative"),
    "a2": Parameter("linear stiffness coefficient (A3), N·m/rad (nonlinear plant)"),
    "k_sw": Parameter("soft-windup depth (A4), N·m/rad (nonlinear plant)", "nonnegative"),
    "sigma_e": Parameter("σ-leakage of K_Ie (52), 1/s (DSAC, DMSAC)", "nonnegative"),
    "gain_scale": Parameter(
        "factor on the controller's adaptation rates or gains (feedback linearisation: on "
        "its error dynamics' bandwidth)"
    ),
    "kv_scale": Parameter("factor on the fast-term damping K_v"),
    "noise_q": Parameter("encoder noise std, rad (seeded by the run)", "nonnegative"),
    "noise_dq": Parameter("tachometer noise std, rad/s (seeded by the run)", "nonnegative"),
}


class PaperStudy(Scenario):
    """The paper's arm and square with any of its plants and the five controllers.

    Parameters
    ----------
    plant : str, optional
        The base plant: ``"nominal"``, ``"soft"``, ``"nonlinear"`` or ``"rigid"``.
    controller : str, optional
        The law when the space does not vary ``controller``.
    duration : float, optional
        Run length, s.
    fixed_gains : dict, optional
        ``K_e``, ``K_x``, ``K_u``, ``kv`` of the fixed-gain baseline; frozen from a
        nominal DMSAC run of ``duration`` when not given.
    """

    parameters = _PARAMETERS

    def joint_count(self) -> int:
        """The paper's arm: two joints."""
        return 2

    def __init__(
        self,
        plant: str = "nominal",
        controller: str = "dsac",
        duration: float = PAPER.duration,
        fixed_gains: dict[str, Any] | None = None,
    ) -> None:
        plant_from_name(plant, paper_robot())  # refuse an unknown plant now
        _PARAMETERS["controller"].check_value("controller", controller)
        self.plant, self.controller, self.duration = plant, controller, float(duration)
        self.fixed_gains = fixed_gains

    def _fixed(self) -> dict[str, Any]:
        if self.fixed_gains is None:
            f = frozen_fixed_gain(self.duration)
            self.fixed_gains = {"K_e": f.K_e.tolist(), "kv": f.kv.tolist(),
                                "K_x": None, "K_u": None}  # fmt: skip
        return self.fixed_gains

    def prepare(self, space: ParameterSpace | None = None) -> PaperStudy:
        """Freeze the fixed-gain baseline's gains (one nominal DMSAC run) if runs need them.

        Parameters
        ----------
        space : ParameterSpace, optional
            The campaign's space; without one the gains are frozen anyway.
        """
        laws = {self.controller} | set(space.grid.get("controller", ())) if space else None
        if laws is None or "fixed_gain" in laws:
            self._fixed()
        return self

    def _plant(self, point: Mapping[str, Any]) -> FlexibleJointPlant:
        link = paper_robot()
        if "link_mass_scale" in point:
            link = scaled_link(link, float(point["link_mass_scale"]))
        base = plant_from_name("nominal" if self.plant == "rigid" else self.plant, link)
        motor, n = base.motor, base.n
        stiffness = motor.stiffness
        if varies(point, "stiffness"):
            k = stiffness.linear_coefficients
            if k is None:
                raise ParameterError("stiffness", self.plant, "a plant with linear springs")
            stiffness = LinearStiffness(per_joint(point, "stiffness", k))
        coeffs = {k: float(point[k]) for k in ("a1", "a2", "k_sw") if k in point}
        if coeffs:
            if not isinstance(stiffness, CubicSoftWindupStiffness):
                raise ParameterError(", ".join(coeffs), self.plant, "the nonlinear plant (A3)–(A4)")
            c = {"a1": stiffness.a1, "a2": stiffness.a2, "k_sw": stiffness.k_sw}
            c.update({k: np.full(n, v) for k, v in coeffs.items()})
            stiffness = CubicSoftWindupStiffness(c["a1"], c["a2"], c["k_sw"], stiffness.a_sw)
        if varies(point, "friction_scale") and not isinstance(motor.friction, TanhFriction):
            raise ParameterError("friction_scale", self.plant, "a plant with tanh friction")
        # the scales (stiffness, rotor inertia, friction; each also per joint, [i]) as on
        # any arm, on the springs set above
        motor = perturbed_motor(motor.replace(stiffness=stiffness), point)
        if self.plant == "rigid":
            return RigidPlant(link, motor)
        return FlexibleJointPlant(link, motor, base.name)

    def _controller(self, point: Mapping[str, Any]) -> Controller:
        name = point.get("controller", self.controller)
        g, kvs = float(point.get("gain_scale", 1.0)), float(point.get("kv_scale", 1.0))
        out, ideal, dt = paper_output(), paper_ideal_model(), PAPER.control_period
        if name in ("dsac", "dmsac"):
            gains = paper_dsac_gains() if name == "dsac" else paper_dmsac_gains()
            law = DSAC if name == "dsac" else DMSAC
            return law(scaled_gains(gains, g, kvs), dt)
        if name == "fixed_gain":
            f = self._fixed()
            return FixedGainComposite(
                np.asarray(f["K_e"]) * g, np.asarray(f["kv"]) * kvs, sample_time=dt
            )
        nominal = plant_from_name("nominal", paper_robot())  # the baselines' model
        q0 = paper_initial_configuration()
        if name == "dmsac_manifold":  # DMSAC's scaled gains, with the correction
            dmsac = DMSAC(scaled_gains(paper_dmsac_gains(), g, kvs), dt)
            return CorrectedComposite(dmsac, nominal, out, ideal)
        if name == "feedback_linearization":  # g scales the error dynamics' bandwidth
            return FeedbackLinearization.design(nominal, out, ideal, g * ideal.bandwidth, dt)
        if name == "dynamic_feedback_linearization":  # so does it here
            return DynamicFeedbackLinearization.design(nominal, out, ideal, g * ideal.bandwidth, dt)
        if name == "torque_pbc":
            tp = TorqueFeedbackPBC.design(nominal, out, q0, ideal.bandwidth, sample_time=dt)
            return TorqueFeedbackPBC(nominal, out, tp.kp * g, tp.kd * g, tp.inertia_scale,
                                     0.0, dt)  # fmt: skip
        if name == "torque_impedance":
            ti = TorqueFeedbackImpedance.design(nominal, out, q0, ideal.bandwidth, sample_time=dt)
            return TorqueFeedbackImpedance(nominal, out, ti.stiffness_x * g, ti.damping_x * g,
                                           ti.inertia_scale, 0.0, dt)  # fmt: skip
        if name == "motor_pd":
            pd = MotorPDGravity.design(nominal, out, q0, ideal.bandwidth)
            return MotorPDGravity(nominal, out, pd.kp * g, pd.kd * g, dt)
        if name != "model_based":
            raise ParameterError("controller", name, f"one of {', '.join(CONTROLLERS)}")
        mb = ModelBasedComposite.design(nominal, out, ideal, paper_dmsac_gains().kv * kvs)
        return ModelBasedComposite(nominal, out, ideal, mb.kp * g, mb.kd * g, mb.kv, dt)

    def build(self, point: Mapping[str, Any], seed: int) -> ClosedLoop:
        """The loop of one point (the controller designed on the nominal plant).

        Parameters
        ----------
        point : mapping
            Parameter values by name.
        seed : int
            The run's seed (for noise).
        """
        events: list[Event] = []
        if float(point.get("payload_mass", 0.0)) > 0:
            events.append(PayloadCapture(time=0.0, mass=float(point["payload_mass"])))
        nq, ndq = float(point.get("noise_q", 0.0)), float(point.get("noise_dq", 0.0))
        if nq or ndq:
            events.append(MeasurementNoise(std_q=nq, std_dq=ndq, seed=int(seed)))
        return build_loop(
            self._plant(point), self._controller(point), output=paper_output(),
            trajectory=paper_trajectory(), ideal_model=paper_ideal_model(),
            duration=self.duration, q0=paper_initial_configuration(), events=events,
        )  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """The base plant, law and duration."""
        return {"type": "PaperStudy", "plant": self.plant, "controller": self.controller,
                "duration": self.duration}  # fmt: skip
