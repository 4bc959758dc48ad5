"""Registries: read-only families by name, extended by copy, with helpful errors."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from fjmanip import motor_layer_from_dict
from fjmanip.errors import ParameterError, UnknownNameError
from fjmanip.motor import STIFFNESS_MODELS, StiffnessModel
from fjmanip.registry import Registry


def test_unknown_names_list_the_known_ones():
    reg = Registry("fruit", {"apple": 1, "pear": 2})
    with pytest.raises(UnknownNameError, match="unknown fruit 'plum'; known: apple, pear") as ei:
        reg["plum"]
    assert isinstance(ei.value, KeyError) and isinstance(ei.value, ParameterError)
    assert "plum" not in reg and "apple" in reg and list(reg) == ["apple", "pear"]
    with pytest.raises(UnknownNameError, match=r"fruit \(basket\.kind\)"):
        reg.lookup("plum", "basket.kind")


def test_registries_never_change_but_extend_by_copy():
    reg = Registry("fruit", {"apple": 1})
    more = reg.with_entries({"pear": 2})
    assert reg.names() == ("apple",) and more.names() == ("apple", "pear")
    with pytest.raises(TypeError):
        reg["pear"] = 2  # type: ignore[index]


@dataclass(frozen=True, eq=False)
class _TanhSpring(StiffnessModel):
    """A user's saturating spring L = k_max tanh(δ k / k_max)."""

    k: np.ndarray
    k_max: float

    @property
    def n(self) -> int:
        return int(self.k.shape[0])

    def torque(self, d):
        return self.k_max * np.tanh(d * self.k / self.k_max)

    def potential(self, d):
        return float(np.sum(self.k_max**2 / self.k * np.log(np.cosh(d * self.k / self.k_max))))

    def tangent_stiffness(self, d):
        return self.k / np.cosh(d * self.k / self.k_max) ** 2

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> _TanhSpring:
        return cls(np.full(n, float(table["k"])), float(table["k_max"]))


def test_a_user_model_is_one_class_plus_one_registration():
    cfg = {"motor": {"rotor_inertia": [1.0, 2.0]}, "stiffness": {"model": "tanh", "k": 50.0}}
    cfg["stiffness"]["k_max"] = 5.0
    with pytest.raises(UnknownNameError, match=r"stiffness\.model"):
        motor_layer_from_dict(cfg)
    models = STIFFNESS_MODELS.with_entries({"tanh": _TanhSpring})
    layer = motor_layer_from_dict(cfg, stiffness_models=models)
    assert isinstance(layer.stiffness, _TanhSpring) and layer.n == 2
    assert "tanh" not in STIFFNESS_MODELS
