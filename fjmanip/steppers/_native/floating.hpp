// The free-floating plant of fjmanip's compiled core: the arm's tree on a free-flyer
// spacecraft (fjmanip.plant.floating.FreeFloatingPlant) stepped by Runge-Kutta-Munthe-Kaas
// RK4, the method, stages and weights of fjmanip.steppers.lie.LieRK4Stepper.
//
// State z = [q (n), q_m (n), dq (n), dq_m (n), base pose (7: p, quaternion x y z w),
// base twist (6: v, w in the base frame)]. The tree's configuration is q0 (+) xi with xi in
// the tangent space at the step's start (pinocchio::integrate); xi' = dexp^-1_xi v, whose
// base block is Jlog6(exp6(xi)) (the joints' is the identity); classical RK4 on (xi, v)
// (q0 (+) xi composes the base pose with exp6(xi_b) once per stage, kept for Jlog6)
// and one final q0 (+) xi keep fourth order and the quaternion on the unit sphere.
// Coupling "none": the rotors are flat coordinates (J_m q_m'' = tau - L); "rotor_bodies":
// they are joints of the tree.
#pragma once

#include "algorithms.hpp"
#include "free_aba.hpp"
#include "plant.hpp"

#include <pinocchio/spatial/explog.hpp>

namespace fjm {

// Jlog6(exp6(xi)), the inverse of the SE(3) exponential's Jacobian, from xi itself: the
// formula of Pinocchio's Jlog3/Jlog6 (src/spatial/log.hxx) with the rotation's log taken
// as xi's angular part (which it is for |xi_w| < pi: a step's stage is far inside) rather
// than recovered from exp6's rotation by log3 (its acos and atan2 were two thirds of the
// call), and sin t / (1 - cos t) written cot(t/2), which loses no digits at small angles
// (1 - cos t does: at t = 1e-4 Pinocchio's Jlog3 is exact to about 1e-9 only, the
// difference between the two). p is the translation of exp6(xi).
inline void jlog6_at_exp(const Eigen::Matrix<double, 6, 1>& xi, const Eigen::Vector3d& p,
                         Eigen::Matrix<double, 6, 6>& J) {
  const Eigen::Vector3d w = xi.tail<3>();
  const double t = w.norm(), t2 = t * t;
  const bool small = t < pinocchio::TaylorSeriesExpansion<double>::precision<3>();
  double alpha, diag, beta, beta_dot_over_theta;
  if (small) {
    alpha = 1.0 / 12.0 + t2 / 720.0;
    diag = 0.5 * (2.0 - t2 / 6.0);
    beta = 1.0 / 12.0 + t2 / 720.0;
    beta_dot_over_theta = 1.0 / 360.0;
  } else {
    const double tinv = 1.0 / t, t2inv = tinv * tinv;
    const double cot_half = std::cos(0.5 * t) / std::sin(0.5 * t);  // sin t / (1 - cos t)
    const double s_half = std::sin(0.5 * t);
    const double inv_2_2ct = 1.0 / (4.0 * s_half * s_half);  // 1 / (2 (1 - cos t))
    const double st = std::sin(t);
    alpha = t2inv - cot_half * 0.5 * tinv;
    diag = 0.5 * t * cot_half;
    beta = t2inv - st * tinv * inv_2_2ct;
    beta_dot_over_theta = -2.0 * t2inv * t2inv + (1.0 + st * tinv) * t2inv * inv_2_2ct;
  }
  Eigen::Matrix3d Jl3 = alpha * w * w.transpose();  // Jlog3: the rotation blocks
  Jl3.diagonal().array() += diag;
  pinocchio::addSkew(0.5 * w, Jl3);
  const double wTp = w.dot(p);
  const Eigen::Vector3d v3 =
      (beta_dot_over_theta * wTp) * w - (t2 * beta_dot_over_theta + 2.0 * beta) * p;
  Eigen::Matrix3d Cm = v3 * w.transpose();
  Cm.noalias() += beta * w * p.transpose();
  Cm.diagonal().array() += wTp * beta;
  pinocchio::addSkew(0.5 * p, Cm);
  J.topLeftCorner<3, 3>() = Jl3;
  J.bottomRightCorner<3, 3>() = Jl3;
  J.topRightCorner<3, 3>().noalias() = Cm * Jl3;
  J.bottomLeftCorner<3, 3>().setZero();
}

struct FloatPlant : Stepper, Drive {
  pinocchio::Model model;
  bool rotor_bodies = false;
  std::vector<int> link_q, link_v, rotor_q, rotor_v;  // in the tree's q and v
  double h = 1e-3;
  int substeps = 1;
  int nq = 0, nv = 0, nw = 0, nflat = 0;  // nflat: nv plus the flat rotor coordinates;
                                          // nw: and the internal states after them
  // work buffers
  Vec q0, qf, xi, w0, w, qx0, dxi, dw, tf, L, tl, zc, K1x, K2x, K3x, K4x, K1w, K2w, K3w, K4w;
  Vec qs, dqs, qms, dqms, acc;
  pinocchio::SE3 M0;
  FreeRootABA dynamics;  // the accelerations on the tree (the same as pinocchio::aba)

  int state_size() const override { return 4 * n + 13 + internal_size(); }

  void init_buffers() {
    nq = model.nq, nv = model.nv, nflat = rotor_bodies ? nv : nv + n;
    nw = nflat + internal_size();
    for (Vec* v : {&q0, &qf}) v->setZero(nq);
    for (Vec* v : {&xi, &w0, &w, &dxi, &dw, &K1x, &K2x, &K3x, &K4x, &K1w, &K2w, &K3w, &K4w})
      v->setZero(nw);
    tf.setZero(nv), L.setZero(n), tl.setZero(n), qx0.setZero(n), zc.setZero(state_size());
    qs.setZero(n), dqs.setZero(n), qms.setZero(n), dqms.setZero(n), acc.setZero(nv);
    dynamics.init(model);
  }

  // The tree's configuration (base pose, link angles, rotor angles with rotor bodies).
  void full_configuration(const double* q, const double* qm, const double* base, Vec& out) const {
    for (int i = 0; i < 7; ++i) out[i] = base[i];
    for (int i = 0; i < n; ++i) out[link_q[i]] = q[i];
    if (rotor_bodies)
      for (int i = 0; i < n; ++i) out[rotor_q[i]] = qm[i];
  }

  // q0 (+) xi into qf: the base by M0 exp6(xi_b) (E: that exponential), the joints by
  // addition (pinocchio::integrate's rule for this tree, with E kept for Jlog6). The
  // stages need the joints alone (the dynamics do not depend on the base pose): `pose`
  // false leaves the base entries of qf as they are.
  void compose(const Vec& x, pinocchio::SE3& E, bool pose = true) {
    const Eigen::Matrix<double, 6, 1> xb = x.head<6>();
    E = pinocchio::exp6(xb);
    for (int j = 7; j < nq; ++j) qf[j] = q0[j] + x[j - 1];
    if (!pose) return;
    const pinocchio::SE3 M = M0 * E;
    qf.head<3>() = M.translation();
    Eigen::Quaterniond quat(M.rotation());
    quat.normalize();
    qf[3] = quat.x(), qf[4] = quat.y(), qf[5] = quat.z(), qf[6] = quat.w();
  }

  // (xi', w') at the stage (q0 (+) xi, qx0 + xi_x, w).
  void derivative(const Vec& x, const Vec& wv, const double* tau, Vec& ox, Vec& ow) {
    pinocchio::SE3 E;
    compose(x, E, false);
    for (int i = 0; i < n; ++i) {
      qs[i] = qf[link_q[i]];
      dqs[i] = wv[link_v[i]];
      qms[i] = rotor_bodies ? qf[rotor_q[i]] : qx0[i] + x[nv + i];
      dqms[i] = rotor_bodies ? wv[rotor_v[i]] : wv[nv + i];
    }
    for (int i = 0; i < n; ++i) defl[i] = qms[i] - qs[i];
    if (has_damping)
      for (int i = 0; i < n; ++i) defl_rate[i] = dqms[i] - dqs[i];
    springs(L.data());
    if (!internal.empty())
      stateful(L.data(), dqs.data(), dqms.data(), wv.data() + nflat, ow.data() + nflat);
    link_torques(L.data(), dqs.data(), dqms.data(), tl.data());
    tf.setZero();
    for (int i = 0; i < n; ++i) tf[link_v[i]] = tl[i];
    if (rotor_bodies)
      for (int i = 0; i < n; ++i) tf[rotor_v[i]] = tau[i] - L[i];
    dynamics.run(qf, wv, tf, acc);
    const Vec& a = acc;
    ox = wv;  // the joints' (and flat coordinates') xi' is their rate
    Eigen::Matrix<double, 6, 6> Jl;
    jlog6_at_exp(x.head<6>(), E.translation(), Jl);
    ox.head<6>() = Jl * wv.head<6>();
    ow.head(nv) = a;
    if (!rotor_bodies)
      for (int i = 0; i < n; ++i) ow[nv + i] = (tau[i] - L[i]) * inv_jm[i];
  }

  void rkmk4(const double* z, const double* tau, double* out) {
    const double* base = z + 4 * n;
    full_configuration(z, z + n, base, q0);
    const Eigen::Quaterniond quat0(base[6], base[3], base[4], base[5]);
    M0 = pinocchio::SE3(quat0.toRotationMatrix(), Eigen::Vector3d(base[0], base[1], base[2]));
    for (int i = 0; i < 6; ++i) w0[i] = base[7 + i];
    for (int i = 0; i < n; ++i) w0[link_v[i]] = z[2 * n + i];
    if (rotor_bodies) {
      for (int i = 0; i < n; ++i) w0[rotor_v[i]] = z[3 * n + i];
    } else {
      for (int i = 0; i < n; ++i) qx0[i] = z[n + i], w0[nv + i] = z[3 * n + i];
    }
    const int m = internal_size();  // first-order states, carried with the rates
    for (int i = 0; i < m; ++i) w0[nflat + i] = z[4 * n + 13 + i];
    xi.setZero();
    derivative(xi, w0, tau, K1x, K1w);
    xi = (0.5 * h) * K1x, w = w0 + (0.5 * h) * K1w;
    derivative(xi, w, tau, K2x, K2w);
    xi = (0.5 * h) * K2x, w = w0 + (0.5 * h) * K2w;
    derivative(xi, w, tau, K3x, K3w);
    xi = h * K3x, w = w0 + h * K3w;
    derivative(xi, w, tau, K4x, K4w);
    dxi = (K1x + 2.0 * (K2x + K3x) + K4x) * (h / 6.0);
    dw = (K1w + 2.0 * (K2w + K3w) + K4w) * (h / 6.0);
    pinocchio::SE3 E;
    compose(dxi, E);
    w = w0 + dw;
    for (int i = 0; i < n; ++i) out[i] = qf[link_q[i]], out[2 * n + i] = w[link_v[i]];
    if (rotor_bodies) {
      for (int i = 0; i < n; ++i) out[n + i] = qf[rotor_q[i]], out[3 * n + i] = w[rotor_v[i]];
    } else {
      for (int i = 0; i < n; ++i) out[n + i] = qx0[i] + dxi[nv + i], out[3 * n + i] = w[nv + i];
    }
    for (int i = 0; i < 7; ++i) out[4 * n + i] = qf[i];
    for (int i = 0; i < 6; ++i) out[4 * n + 7 + i] = w[i];
    for (int i = 0; i < m; ++i) out[4 * n + 13 + i] = w[nflat + i];
  }

  void step(const double* z_in, const double* tau, double* z_out) override {
    const int N = state_size();
    zc = Eigen::Map<const Vec>(z_in, N);
    for (int s = 0; s < substeps; ++s) {
      rkmk4(zc.data(), tau, z_out);
      zc = Eigen::Map<const Vec>(z_out, N);
    }
  }
};

}  // namespace fjm
