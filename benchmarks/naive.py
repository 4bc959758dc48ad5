"""The paper's nominal plant and DSAC written the way a researcher would in plain NumPy.

An independent implementation for the benchmarks: closed-form two-link dynamics
(no Pinocchio), a straightforward loop, np.linalg.solve, RK4, and the adaptation laws
(39), (40), (52) written literally with the stacked-identity matrices R and T. It shares
nothing with fjmanip but the numbers, so matching trajectories cross-validate both.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

L1 = L2 = 4.5
M1 = M2 = 1.5075
JM = np.array([1.0, 1.0])
K = np.array([500.0, 500.0])
ALPHA, WN, ZETA = 0.5, 10.0, 0.9


def mass(q):
    lc, I1 = L1 / 2, M1 * L1**2 / 12
    c2 = np.cos(q[1])
    m11 = M1 * lc**2 + I1 + M2 * (L1**2 + lc**2 + 2 * L1 * lc * c2) + I1
    m12 = M2 * (lc**2 + L1 * lc * c2) + I1
    m22 = M2 * lc**2 + I1
    return np.array([[m11, m12], [m12, m22]])


def coriolis(q, dq):
    h = -M2 * L1 * (L2 / 2) * np.sin(q[1])
    return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])


def fk(q):
    return np.array(
        [L1 * np.cos(q[0]) + L2 * np.cos(q[0] + q[1]), L1 * np.sin(q[0]) + L2 * np.sin(q[0] + q[1])]
    )


def jac(q):
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


def rhs(x, tau):
    q, dq, qm, dqm = x[0:2], x[2:4], x[4:6], x[6:8]
    spring = K * (qm - q)
    ddq = np.linalg.solve(mass(q), spring - coriolis(q, dq) @ dq)
    ddqm = (tau - spring) / JM
    return np.concatenate([dq, ddq, dqm, ddqm])


def rk4_step(x, tau, h):
    """One classical RK4 step of the plant with tau held."""
    k1 = rhs(x, tau)
    k2 = rhs(x + 0.5 * h * k1, tau)
    k3 = rhs(x + 0.5 * h * k2, tau)
    k4 = rhs(x + h * k3, tau)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def square(t):
    corners = np.array([[6.3, -6.3], [6.3, 6.3], [-6.3, 6.3], [-6.3, -6.3], [6.3, -6.3]])
    side = min(int(t // 15.0), 3)
    d = (corners[side + 1] - corners[side]) / 15.0
    return corners[side] + d * (t - 15.0 * side), d


def run_dsac(q0, duration=60.0, dt=1e-3, substeps=1):
    """Simulate the nominal plant under DSAC; return (t, q, tau) arrays."""
    I2, Z2 = np.eye(2), np.zeros((2, 2))
    Am = np.block([[Z2, I2], [-(WN**2) * I2, -2 * ZETA * WN * I2]])
    Bm = np.block([[Z2, Z2], [WN**2 * I2, Z2]])
    Cm = np.hstack([ALPHA * I2, I2])
    E = expm(np.block([[Am, Bm], [np.zeros((4, 8))]]) * dt)
    Phi, Gam = E[:4, :4], E[:4, 4:]
    R = np.vstack([I2, I2])  # eq. (40): stacked identities, T = R here
    G_pe, G_ie = 15 * I2, 50 * I2
    G_px = G_pu = 0.1 * np.eye(4)
    G_ix = G_iu = 0.2 * np.eye(4)
    s_e, s_x = 0.1 * I2, np.diag([0.9, 0.9, 0.4, 0.4])
    Kv = 120 * I2
    KIe, KIx, KIu = np.zeros((2, 2)), np.zeros((2, 4)), np.zeros((2, 4))
    prev = None
    x = np.concatenate([q0, np.zeros(2), q0, np.zeros(2)])
    xd0, vd0 = square(0.0)
    xm = np.concatenate([xd0, vd0])
    N = round(duration / dt)
    # log what fjmanip's result holds: state, torque, end-effector path and rate
    ts, qs, taus = np.zeros(N), np.zeros((N, 2)), np.zeros((N, 2))
    states, xs, xdots = np.zeros((N, 8)), np.zeros((N, 2)), np.zeros((N, 2))
    h = dt / substeps
    for k in range(N):
        t = k * dt
        q, dq, dqm = x[0:2], x[2:4], x[6:8]
        J = jac(q)
        xr = fk(q)
        xrdot = J @ dq
        y = ALPHA * xr + xrdot
        xd, vd = square(t)
        um = np.concatenate([xd, vd])
        e = Cm @ xm - y
        # rates of the integral gains, eqs. (39b), (40b), (40d), written literally
        g_e = np.diag(np.diag(np.outer(e, e))) @ G_ie
        g_x = R.T @ np.diag(np.diag(np.outer(R @ e, xm))) @ G_ix
        g_u = R.T @ np.diag(np.diag(np.outer(R @ e, um))) @ G_iu
        if prev is not None:  # Tustin on K' = g - sigma K, eq. (52)
            a_e = 0.5 * dt * np.diag(s_e)
            a_x = 0.5 * dt * np.diag(s_x)
            KIe = ((1 - a_e) * KIe + 0.5 * dt * (g_e + prev[0])) / (1 + a_e)
            KIx = ((1 - a_x) * KIx + 0.5 * dt * (g_x + prev[1])) / (1 + a_x)
            KIu = ((1 - a_x) * KIu + 0.5 * dt * (g_u + prev[2])) / (1 + a_x)
        prev = (g_e, g_x, g_u)
        Ke = np.diag(np.diag(np.outer(e, e))) @ G_pe + KIe
        Kx = R.T @ np.diag(np.diag(np.outer(R @ e, xm))) @ G_px + KIx
        Ku = R.T @ np.diag(np.diag(np.outer(R @ e, um))) @ G_pu + KIu
        tau = J.T @ (Ke @ e + Kx @ xm + Ku @ um) + Kv @ (dq - dqm)  # eq. (23)
        ts[k], qs[k], taus[k] = t, q, tau
        states[k], xs[k], xdots[k] = x, xr, xrdot
        for _ in range(substeps):
            x = rk4_step(x, tau, h)
        xm = Phi @ xm + Gam @ um
    return ts, qs, taus
