"""Closed-form dynamics and kinematics of a planar two-link arm (textbook formulas).

Links are uniform rods (centre of mass at l/2, I = m l^2 / 12), joints about z.
Independent of Pinocchio: these are the formulas the Pinocchio model is checked against.
"""

from __future__ import annotations

import numpy as np


class TwoLink:
    def __init__(self, l1: float, l2: float, m1: float, m2: float) -> None:
        self.l1, self.l2, self.m1, self.m2 = l1, l2, m1, m2
        self.lc1, self.lc2 = l1 / 2, l2 / 2
        self.I1, self.I2 = m1 * l1**2 / 12, m2 * l2**2 / 12

    def M(self, q):
        c2 = np.cos(q[1])
        m1, m2, l1, lc1, lc2, I1, I2 = (
            self.m1,
            self.m2,
            self.l1,
            self.lc1,
            self.lc2,
            self.I1,
            self.I2,
        )
        m11 = m1 * lc1**2 + I1 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I2
        m12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
        m22 = m2 * lc2**2 + I2
        return np.array([[m11, m12], [m12, m22]])

    def C(self, q, dq):
        h = -self.m2 * self.l1 * self.lc2 * np.sin(q[1])
        return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])

    def fk(self, q):
        l1, l2 = self.l1, self.l2
        return np.array(
            [
                l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]),
                l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1]),
            ]
        )

    def J(self, q):
        l1, l2 = self.l1, self.l2
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
        return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])

    def xdot(self, q, dq):
        """Eq. (5), lower half."""
        l1, l2 = self.l1, self.l2
        w = dq[0] + dq[1]
        return np.array(
            [
                -l1 * np.sin(q[0]) * dq[0] - l2 * np.sin(q[0] + q[1]) * w,
                l1 * np.cos(q[0]) * dq[0] + l2 * np.cos(q[0] + q[1]) * w,
            ]
        )

    def jdot_qdot(self, q, dq):
        l1, l2 = self.l1, self.l2
        w = dq[0] + dq[1]
        return np.array(
            [
                -l1 * np.cos(q[0]) * dq[0] ** 2 - l2 * np.cos(q[0] + q[1]) * w**2,
                -l1 * np.sin(q[0]) * dq[0] ** 2 - l2 * np.sin(q[0] + q[1]) * w**2,
            ]
        )
