// The flexible-joint plant of fjmanip's compiled core and its RK4 step: the same method,
// stages and weights as fjmanip.steppers.rk4.RK4Stepper, on z = [q, q_m, dq, dq_m] with the
// motor torque held over the step. The link dynamics are Pinocchio's Articulated-Body
// Algorithm on a model rebuilt from the arrays Python passes (single-axis joints only);
// springs and friction are the built-in models of fjmanip.motor (drive.hpp); coupling is
//   0 "none"          eqs. (1)-(2):  M q'' + C q' + g + f = L,  J_m q_m'' + L = tau
//   1 "constant"      eqs. (A1)-(A2) by block elimination; the model passed in already
//                     carries the Schur complement M - S J_m^-1 S^T
//   2 "rotor_bodies"  the exact 2n-joint rotor-body tree, one ABA call.
// Used by the closed loop (loop.hpp); bound to Python in module.cpp.
#pragma once

#include <pinocchio/multibody.hpp>

#include "algorithms.hpp"
#include "drive.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace fjm {

using Vec = Eigen::VectorXd;

// y = A x and y = A^T x for the small dynamic matrices of the per-sample paths: a plain
// loop, which the compiler inlines (Eigen's dynamic-size product calls its general kernel,
// whose overhead dominates at these sizes).
template <class M>
inline void matvec(const M& A, const double* x, double* y) {
  const int r = static_cast<int>(A.rows()), c = static_cast<int>(A.cols());
  for (int i = 0; i < r; ++i) {
    double s = 0.0;
    for (int j = 0; j < c; ++j) s += A(i, j) * x[j];
    y[i] = s;
  }
}

template <class M>
inline void matTvec(const M& A, const double* x, double* y) {
  const int r = static_cast<int>(A.rows()), c = static_cast<int>(A.cols());
  for (int j = 0; j < c; ++j) y[j] = 0.0;
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) y[j] += A(i, j) * x[i];
}

// What the closed loop steps: a plant of state size state_size(), one control period at a
// time with the torque held.
struct Stepper {
  virtual ~Stepper() = default;
  virtual int state_size() const = 0;
  virtual void step(const double* z_in, const double* tau, double* z_out) = 0;
};

struct Plant : Stepper, Drive {
  pinocchio::Model model;
  pinocchio::Data data;
  int coupling = 0;
  std::vector<int> li, ri;
  Eigen::MatrixXd S, ST, SJ;  // S, S^T and S J_m^-1 (coupling 1)
  double h = 1e-3;
  int substeps = 1;
  // work buffers
  Vec L, tl, b2, rhs, qa, va, ta, z, zs;
  std::vector<double> wdot_scratch;
  Eigen::MatrixXd K;  // state size x 4, one column per stage

  int state_size() const override { return 4 * n + internal_size(); }

  // [q''; q_m''] at the state z (4n, then the internal states) into out (2n), then the
  // internal states' rates. ABA in Pinocchio's WORLD convention: the same accelerations as
  // LOCAL to rounding, and faster on these small trees.
  void acc(const double* z, const double* tau, double* out) {
    const Eigen::Map<const Vec> q(z, n), qm(z + n, n), dq(z + 2 * n, n), dqm(z + 3 * n, n);
    for (int i = 0; i < n; ++i) defl[i] = qm[i] - q[i];
    if (has_damping)
      for (int i = 0; i < n; ++i) defl_rate[i] = dqm[i] - dq[i];
    springs(L.data());
    if (!internal.empty()) stateful(L.data(), dq.data(), dqm.data(), z + 4 * n, out + 2 * n);
    link_torques(L.data(), dq.data(), dqm.data(), tl.data());
    if (coupling == 0) {
      const Vec& ddq = pin::aba(model, data, q, dq, tl, pinocchio::Convention::WORLD);
      for (int i = 0; i < n; ++i) {
        out[i] = ddq[i];
        out[n + i] = (tau[i] - L[i]) * inv_jm[i];
      }
    } else if (coupling == 1) {
      for (int i = 0; i < n; ++i) b2[i] = tau[i] - L[i];
      matvec(SJ, b2.data(), rhs.data());
      for (int i = 0; i < n; ++i) rhs[i] = tl[i] - rhs[i];
      const Vec& ddq = pin::aba(model, data, q, dq, rhs, pinocchio::Convention::WORLD);
      for (int i = 0; i < n; ++i) out[i] = ddq[i];
      for (int i = 0; i < n; ++i) {
        double s = 0.0;
        for (int j = 0; j < n; ++j) s += ST(i, j) * ddq[j];
        out[n + i] = (b2[i] - s) * inv_jm[i];
      }
    } else {
      for (int i = 0; i < n; ++i) {
        qa[li[i]] = q[i];
        qa[ri[i]] = qm[i];
        va[li[i]] = dq[i];
        va[ri[i]] = dqm[i];
        ta[li[i]] = tl[i];
        ta[ri[i]] = tau[i] - L[i];
      }
      const Vec& a = pin::aba(model, data, qa, va, ta, pinocchio::Convention::WORLD);
      for (int i = 0; i < n; ++i) {
        out[i] = a[li[i]];
        out[n + i] = a[ri[i]];
      }
    }
  }

  // The transmission torques at state z (fjmanip.plant.base.transmission_torques): the
  // springs through the backlash, their damping and the hysteresis torque, into L (n).
  void transmission(const double* z, double* Lout) {
    const Eigen::Map<const Vec> q(z, n), qm(z + n, n), dq(z + 2 * n, n), dqm(z + 3 * n, n);
    for (int i = 0; i < n; ++i) defl[i] = qm[i] - q[i];
    if (has_damping)
      for (int i = 0; i < n; ++i) defl_rate[i] = dqm[i] - dq[i];
    springs(Lout);
    if (!internal.empty()) {
      wdot_scratch.resize(internal_size());
      stateful(Lout, dq.data(), dqm.data(), z + 4 * n, wdot_scratch.data());
    }
  }

  // One period: `substeps` classical RK4 steps of size h, tau held.
  void step(const double* z_in, const double* tau, double* z_out) override {
    const int N = state_size(), n2 = 2 * n;
    z = Eigen::Map<const Vec>(z_in, N);  // the buffers keep their size: no allocation
    const double hh = 0.5 * h;
    const double c[3] = {hh, hh, h};
    const double w[4] = {h / 6.0, 2.0 * h / 6.0, 2.0 * h / 6.0, h / 6.0};
    for (int s = 0; s < substeps; ++s) {
      zs = z;
      for (int i = 0; i < 4; ++i) {
        double* Ki = K.col(i).data();
        for (int j = 0; j < n2; ++j) Ki[j] = zs[n2 + j];
        acc(zs.data(), tau, Ki + n2);
        if (i < 3)
          for (int j = 0; j < N; ++j) zs[j] = Ki[j] * c[i] + z[j];
      }
      for (int j = 0; j < N; ++j)
        z[j] += w[0] * K(j, 0) + w[1] * K(j, 1) + w[2] * K(j, 2) + w[3] * K(j, 3);
    }
    Eigen::Map<Vec>(z_out, N) = z;
  }
};

inline pinocchio::JointModel make_joint(int type, const double* axis) {
  const Eigen::Vector3d a(axis[0], axis[1], axis[2]);
  switch (type) {
    case 0: return pinocchio::JointModelRX();
    case 1: return pinocchio::JointModelRY();
    case 2: return pinocchio::JointModelRZ();
    case 3: return pinocchio::JointModelRevoluteUnaligned(a);
    case 4: return pinocchio::JointModelPX();
    case 5: return pinocchio::JointModelPY();
    case 6: return pinocchio::JointModelPZ();
    case 7: return pinocchio::JointModelPrismaticUnaligned(a);
    case 8: return pinocchio::JointModelFreeFlyer();
    default: throw std::invalid_argument("unsupported joint type code " + std::to_string(type));
  }
}

inline Vec copy_vec(const double* p, int n) { return Eigen::Map<const Vec>(p, n); }


// A Pinocchio model from the arrays Python passes: joints 1..nj (the universe is implicit):
// parent index, type code, axis (3), placement (rotation row-major 9, translation 3),
// inertia (mass, lever 3, rotational inertia row-major 9), gravity (3).
inline pinocchio::Model build_model(int nj, const int* parents, const int* types,
                                    const double* axes, const double* placements,
                                    const double* inertias, const double* gravity) {
  pinocchio::Model model;
  for (int j = 0; j < nj; ++j) {
    const double* P = placements + 12 * j;
    Eigen::Matrix3d R;
    R << P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8];
    const pinocchio::SE3 M(R, Eigen::Vector3d(P[9], P[10], P[11]));
    const auto jid = model.addJoint(static_cast<pinocchio::JointIndex>(parents[j]),
                                    make_joint(types[j], axes + 3 * j), M,
                                    "j" + std::to_string(j + 1));
    const double* Y = inertias + 13 * j;
    Eigen::Matrix3d I;
    I << Y[4], Y[5], Y[6], Y[7], Y[8], Y[9], Y[10], Y[11], Y[12];
    model.appendBodyToJoint(jid, pinocchio::Inertia(Y[0], Eigen::Vector3d(Y[1], Y[2], Y[3]), I),
                            pinocchio::SE3::Identity());
  }
  model.gravity.linear(Eigen::Vector3d(gravity[0], gravity[1], gravity[2]));
  return model;
}

}  // namespace fjm
