"""What a robot measures, and the chain that gives a controller only that.

A :class:`Sensors` names the robot's sensors: link encoders (q), motor encoders (θ),
joint-torque sensors (τ_J), and where the rates come from: tachometers, the encoders'
backward differences, or an observer's estimate. :meth:`Sensors.wrap` puts in front of any
controller the stages that make its measurement what those sensors give:

1. :class:`SensorMask` blanks every signal the sensors do not read (NaN; τ_J ``None``);
2. a state observer fills in what no sensor reads, when an encoder is missing or the
   rates are estimated (:class:`~fjmanip.observers.NicosiaTomeiObserver` by default, or
   :class:`~fjmanip.observers.KalmanObserver`), from the encoders and torque sensors
   there are; or :class:`~fjmanip.observers.DifferencedRates` the rates, from both
   encoders;
3. :class:`ModelJointTorque`, for a controller that reads τ_J on a robot without torque
   sensors: the model's transmission torque of the angles and rates handed on (the
   spring model's torque, as the torque-feedback literature does without sensors).

The last stage refuses a measurement with a blank left in it, so a controller can never
read what the robot does not measure. The full set (both encoders and tachometers, the
default) wraps nothing: the loop's measurement is the robot's (Sec. II.B).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_finite, readonly
from ..controllers.base import Controller, LoopDimensions, Measurement
from ..errors import ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from .base import Observed, Observer
from .differences import DifferencedRates
from .kalman import KalmanObserver
from .nicosia_tomei import NicosiaTomeiObserver

__all__ = ["ESTIMATORS", "RATES", "SENSOR_WORDS", "ModelJointTorque", "SensorMask", "Sensors"]

#: Where the rates come from.
RATES: tuple[str, ...] = ("tachometers", "differences", "estimated")
#: The state observers that estimate what no sensor reads.
ESTIMATORS: tuple[str, ...] = ("nicosia-tomei", "kalman")
#: The words of a sensor string (:meth:`Sensors.parse`), joined by "+".
SENSOR_WORDS: tuple[str, ...] = ("link-encoders", "motor-encoders", "torque-sensors",
                                 *RATES, *ESTIMATORS)  # fmt: skip


@dataclass(frozen=True)
class Sensors:
    """The sensors a robot has (module docstring).

    Parameters
    ----------
    link : bool
        Link encoders: q.
    motor : bool
        Motor encoders: θ.
    torque : bool
        Joint-torque sensors: τ_J.
    rates : str or None
        ``"tachometers"`` (measured q̇, θ̇: both encoders), ``"differences"`` (the
        encoders' backward differences over the control period: both encoders) or
        ``"estimated"`` (the state observer's); ``None``: tachometers with both
        encoders, estimated otherwise.
    estimator : str
        The state observer, one of :data:`ESTIMATORS`, when one is needed.
    rate : float or None
        The Nicosia–Tomei observer's designed decay rate, 1/s; its rule by default.
    model : FlexibleJointPlant or None
        The observer's and the model torque's plant model (a nominal one, to study model
        error); the plant simulated by default.
    initial : array_like or None
        The state observer's first prediction [q, θ, q̇, θ̇], shape (4n,) (rad, rad/s), to
        study its convergence from a wrong start; by default it starts at rest at the
        run's first angles, the motors holding them. Only with an observer (an estimated
        state).
    """

    link: bool = True
    motor: bool = True
    torque: bool = False
    rates: str | None = None
    estimator: str = "nicosia-tomei"
    rate: float | None = None
    model: FlexibleJointPlant | None = field(default=None, compare=False, repr=False)
    initial: Any = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.link or self.motor):
            raise ParameterError(
                "sensors", self.spec(), "at least one encoder: link-encoders, motor-encoders"
            )
        if self.rates is None:
            object.__setattr__(self, "rates", "tachometers" if self.full_angles else "estimated")
        if self.rates not in RATES:
            raise ParameterError("sensors.rates", self.rates, f"one of {RATES}")
        if self.rates != "estimated" and not self.full_angles:
            raise ParameterError(
                "sensors", self.spec(),
                f"both encoders for rates from {self.rates}: with an angle unread the "
                "observer estimates every rate (leave the rates' word out)",
            )  # fmt: skip
        if self.estimator not in ESTIMATORS:
            raise ParameterError("sensors.estimator", self.estimator, f"one of {ESTIMATORS}")
        if self.model is not None and not isinstance(self.model, FlexibleJointPlant):
            raise ParameterError("sensors.model", self.model, "a FlexibleJointPlant")
        if self.rate is not None and not (np.isfinite(self.rate) and self.rate > 0):
            raise ParameterError("sensors.rate", self.rate, "a positive decay rate, 1/s")
        if self.initial is not None:
            z = as_finite("sensors.initial", self.initial)
            if z.ndim != 1 or z.size % 4:
                raise ParameterError(
                    "sensors.initial", np.asarray(self.initial).tolist(),
                    "the observer's first prediction [q, θ, q̇, θ̇]: 4n finite numbers",
                )  # fmt: skip
            if not self.needs_observer:
                raise ParameterError(
                    "sensors.initial", self.spec(),
                    "a suite with a state observer (an encoder left out, or estimated "
                    "rates): these sensors read the state, so no observer starts anywhere",
                )  # fmt: skip
            object.__setattr__(self, "initial", readonly(z))

    @property
    def full_angles(self) -> bool:
        """Whether both the link and the motor encoders are there."""
        return self.link and self.motor

    @property
    def full(self) -> bool:
        """Whether the robot measures the whole state (both encoders and tachometers)."""
        return self.full_angles and self.rates == "tachometers"

    @property
    def needs_observer(self) -> bool:
        """Whether a state observer must estimate what no sensor reads."""
        return self.rates == "estimated"

    @property
    def encoders(self) -> tuple[str, ...]:
        """The observer's sensor names (:data:`~fjmanip.observers.SENSORS`) read."""
        return tuple(s for s, on in (("motor", self.motor), ("link", self.link),
                                     ("torque", self.torque)) if on)  # fmt: skip

    @classmethod
    def parse(cls, text: str, option: str = "sensors") -> Sensors:
        """A suite from words of :data:`SENSOR_WORDS` joined by "+".

        E.g. ``"motor-encoders"`` (θ alone; the rest estimated by the Nicosia–Tomei
        observer), ``"motor-encoders+torque-sensors+kalman"``,
        ``"link-encoders+motor-encoders+differences"``.

        Parameters
        ----------
        text : str
            The words.
        option : str, optional
            The option's name in error messages (``"--sensors"`` on the command line).
        """
        words = [w.strip().lower() for w in str(text).split("+") if w.strip()]
        bad = [w for w in words if w not in SENSOR_WORDS]
        if not words or bad:
            raise ParameterError(option, text, f"words of {SENSOR_WORDS} joined by '+'")
        rates = [w for w in words if w in RATES]
        estimator = [w for w in words if w in ESTIMATORS]
        if len(rates) > 1 or len(estimator) > 1:
            raise ParameterError(option, text, "at most one source of rates and one estimator")
        try:
            suite = cls(link="link-encoders" in words, motor="motor-encoders" in words,
                        torque="torque-sensors" in words, rates=rates[0] if rates else None,
                        estimator=estimator[0] if estimator else "nicosia-tomei")  # fmt: skip
        except ParameterError as exc:  # the rule broken, named by the option given
            raise ParameterError(option, text, exc.requirement) from exc
        if estimator and not suite.needs_observer:  # a word that would do nothing
            raise ParameterError(
                option, text, f"without {estimator[0]}: with {suite.rates} for the rates no state "
                "observer runs (name an estimator only where the rates are 'estimated')",
            )  # fmt: skip
        return suite

    def spec(self) -> str:
        """The suite as :meth:`parse` reads it."""
        words = [w for w, on in (("link-encoders", self.link), ("motor-encoders", self.motor),
                                 ("torque-sensors", self.torque)) if on]  # fmt: skip
        words.append(str(self.rates or ("tachometers" if self.full_angles else "estimated")))
        if self.rates == "estimated":
            words.append(self.estimator)
        return "+".join(words)

    def wrap(
        self,
        controller: Controller,
        model: FlexibleJointPlant,
        output: Output,
        q0: ArrayLike,
        initial: ArrayLike | None = None,
    ) -> Controller:
        """The controller behind the stages that give it only what the sensors read.

        Parameters
        ----------
        controller : Controller
            Any control law.
        model : FlexibleJointPlant
            The plant simulated: the observer's and the model torque's model unless the
            suite names its own (:attr:`model`).
        output : Output
            The loop's output, bound to the arm.
        q0 : array_like
            The observer's linearisation point, shape (n,), rad (the run's start).
        initial : array_like, optional
            The observer's first prediction [q, θ, q̇, θ̇], shape (4n,); the suite's
            :attr:`initial` by default, else at rest at q0.
        """
        if self.full:  # the loop's measurement is the robot's; τ_J the model's of it
            return controller
        model = self.model if self.model is not None else model
        if initial is None and self.initial is not None:
            if self.initial.size != 4 * model.n:
                raise ParameterError(
                    "sensors.initial", self.initial.tolist(),
                    f"[q, θ, q̇, θ̇] of the {model.n}-joint arm: {4 * model.n} numbers "
                    f"(got {self.initial.size})",
                )  # fmt: skip
            initial = self.initial
        needs_torque = bool(getattr(controller, "measures_joint_torque", False))
        stages: list[Observer] = [SensorMask(self, output, model)]
        if self.needs_observer:
            if self.estimator == "kalman":
                stages.append(KalmanObserver(model, q0, output, sensors=self.encoders,
                                             initial=initial))  # fmt: skip
            else:
                stages.append(NicosiaTomeiObserver(model, q0, output, sensors=self.encoders,
                                                   rate=self.rate, initial=initial))  # fmt: skip
        elif self.rates == "differences":
            stages.append(DifferencedRates(output, model.link))
        stages.append(ModelJointTorque(model, needs_torque and not self.torque))
        return Observed(controller, *stages)

    def describe(self) -> dict[str, Any]:
        """The suite, for a run's metadata."""
        return {"spec": self.spec(), "link_encoders": self.link,
                "motor_encoders": self.motor, "torque_sensors": self.torque,
                "rates": self.rates,
                "estimator": self.estimator if self.needs_observer else None,
                "observer_rate_per_s": self.rate,
                "observer_initial": None if self.initial is None else self.initial.tolist(),
                "model": None if self.model is None else self.model.describe()}  # fmt: skip


def _blank(a: Any) -> NDArray[np.float64]:
    return np.full(np.shape(a), np.nan)


class SensorMask(Observer):
    """Blank what the sensors do not read: NaN in its place, τ_J ``None``.

    Parameters
    ----------
    sensors : Sensors
        What the robot measures.
    output : Output
        The loop's output (its signals are blanked with the angles or rates they need).
    model : FlexibleJointPlant
        The model (the sizes).
    """

    def __init__(self, sensors: Sensors, output: Output, model: FlexibleJointPlant) -> None:
        self.sensors, self.output, self.name = sensors, output, "sensors"
        self.needs_joint_torque = sensors.torque
        self._n = model.n

    def reset(self, dims: LoopDimensions) -> None:
        """Nothing to forget.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        self._begin(dims, self._n)

    def update(self, t: float, meas: Measurement) -> Measurement:
        """The measurement with the unread signals blanked.

        Parameters
        ----------
        t : float
            Time, s.
        meas : Measurement
            The loop's measurement.
        """
        s = self.sensors
        blank: dict[str, Any] = {}
        if not s.link:
            blank.update(q=_blank(meas.q), x=_blank(meas.x), jacobian=_blank(meas.jacobian))
        if not s.motor:
            blank["qm"] = _blank(meas.qm)
        if s.rates != "tachometers":
            blank.update(dq=_blank(meas.dq), dqm=_blank(meas.dqm), xdot=_blank(meas.xdot))
        if blank:
            blank.update(y=_blank(meas.y), e_y=_blank(meas.e_y))
        if not s.torque:
            blank["tau_j"] = None
        return meas._replace(**blank)

    def log(self) -> dict[str, NDArray[np.float64]]:
        """Nothing logged."""
        return {}

    def describe(self) -> dict[str, Any]:
        """Type, name and the suite."""
        return {**super().describe(), **self.sensors.describe()}


class ModelJointTorque(Observer):
    """The model's joint torque of the handed-on state, where the robot has no sensors.

    Also the chain's last check: a measurement with a blank left in it is refused.

    Parameters
    ----------
    model : FlexibleJointPlant
        The model: τ_J = its transmission torque of [q, θ, q̇, θ̇] handed on.
    active : bool
        Whether to compute τ_J (the controller reads it, the robot has no sensors).
    """

    def __init__(self, model: FlexibleJointPlant, active: bool) -> None:
        self.model, self.active, self.name = model, bool(active), "model_torque"

    def reset(self, dims: LoopDimensions) -> None:
        """Preallocate the log of τ_J.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        self._begin(dims, self.model.n)

    def update(self, t: float, meas: Measurement) -> Measurement:
        """Check nothing is blank; add the model's τ_J when active.

        Parameters
        ----------
        t : float
            Time, s.
        meas : Measurement
            The measurement the earlier stages handed on.
        """
        blank = [f for f in ("q", "dq", "qm", "dqm", "x", "xdot", "jacobian", "y", "e_y")
                 if not np.all(np.isfinite(getattr(meas, f)))]  # fmt: skip
        if blank:
            raise ParameterError(
                "sensors", blank,
                "covered: these signals reached the controller unread and unestimated "
                "(a sensor suite that leaves them out needs an observer)",
            )  # fmt: skip
        if not self.active:
            return meas
        z = np.concatenate((meas.q, meas.qm, meas.dq, meas.dqm))
        tau_j = np.asarray(self.model.transmission_torques(z), float)
        self._record(tau_j)
        return meas._replace(tau_j=tau_j)

    def log_width(self, n: int) -> int:
        """τ_J per update when active: n columns, none otherwise.

        Parameters
        ----------
        n : int
            Joints.
        """
        return n if self.active else 0

    def log(self) -> dict[str, NDArray[np.float64]]:
        """``tau_j``: the model's joint torque handed on, shape (updates, n), N·m."""
        return {"tau_j": self._log[: self._calls].copy()} if self.active else {}

    def describe(self) -> dict[str, Any]:
        """Type, name and whether it computes τ_J."""
        return {**super().describe(), "joint_torque": "model" if self.active else None}
