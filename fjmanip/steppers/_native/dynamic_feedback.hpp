// De Luca's dynamic feedback linearisation of the coupled flexible-joint model
// (fjmanip/controllers/dynamic_feedback.py DynamicFeedbackLinearization, law 6 of loop.hpp):
// the flat map q -> (q_m, tau) by back-substitution on the Taylor series of the plant's
// inverse dynamics, q'' and q''' by Newton's method (the chord method: a Jacobian kept
// across samples for a few iterations) from the measured state, the
// compensator q^(4) .. q^(N-1), and tau at q^(N) = v. The same steps, in the same order, as
// the Python law.

#pragma once

#include "algorithms.hpp"
#include "taylor.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace fjm {

struct DynamicFeedback {
  TaylorTree link, coupled;  // the nominal links; with rotor bodies, the 2n-body tree
  int coupling = 0;          // 0 none, 1 constant S, 2 rotor bodies
  std::vector<int> li, ri;   // rotor bodies: the links' and rotors' coordinates in the tree
  Eigen::MatrixXd S, Mr, A, B, xi;  // S, S J_m^-1 S^T or 0; the ideal model; the compensator
  Eigen::MatrixXd Jac;              // the kept Jacobian of Newton's residual (the chord)
  Eigen::VectorXd jm, K, gains, u;
  int n = 0, depth = 0, N = 4, max_newton = 12, chord = 3;
  double period = 0.0, tol = 1e-12;
  bool have_u = false, have_J = false, predict_hold = true;
  long newton = 0;
  // task space: the output frame on the nominal links, its rows, R_ref, beta's series
  bool task = false, has_rot = false;
  int frame_joint = 0;
  pinocchio::SE3 frame_offset = pinocchio::SE3::Identity();
  std::vector<int> rows;
  Eigen::Matrix3d Rref = Eigen::Matrix3d::Identity();
  std::vector<double> beta, fact;

  // The jets of the link rows (and, when `motor` is given, the rotor rows) of the inverse
  // dynamics along the jets of q and q_m.
  void model_rows(const Jet& q, const Jet& qm, Jet& lrows, Jet* motor) const {
    const Jet dq = jet_derivative(q), dqm = jet_derivative(qm);
    const Jet ddq = jet_derivative(dq), ddqm = jet_derivative(dqm);
    const long L = ddq.rows();
    if (coupling == 2) {
      Jet qa(L, 2 * n), va(L, 2 * n), aa(L, 2 * n);
      for (int i = 0; i < n; ++i) {
        qa.col(li[i]) = q.col(i).head(L), qa.col(ri[i]) = qm.col(i).head(L);
        va.col(li[i]) = dq.col(i).head(L), va.col(ri[i]) = dqm.col(i).head(L);
        aa.col(li[i]) = ddq.col(i), aa.col(ri[i]) = ddqm.col(i);
      }
      const Jet tau = coupled.rnea(qa, va, aa);
      lrows.resize(L, n);
      if (motor != nullptr) motor->resize(L, n);
      for (int i = 0; i < n; ++i) {
        lrows.col(i) = tau.col(li[i]);
        if (motor != nullptr) motor->col(i) = tau.col(ri[i]);
      }
      return;
    }
    lrows = link.rnea(q.topRows(L), dq.topRows(L), ddq);
    if (coupling == 1) {
      lrows += ddqm * S.transpose();
      lrows += ddq * Mr.transpose();
    }
    if (motor != nullptr) {
      *motor = ddq * S;
      for (int i = 0; i < n; ++i) motor->col(i) += jm[i] * ddqm.col(i);
    }
  }

  // q_m's jet by back-substitution: d + 1 sweeps of q_m = q + K^-1 l(q, q_m); the last
  // sweep's link rows in `lrows`.
  Jet sweep(const Jet& jet, Jet& lrows) const {
    Jet qm = jet;
    for (int s = 0; s <= depth; ++s) {
      model_rows(jet, qm, lrows, nullptr);
      qm = jet;
      for (int i = 0; i < n; ++i) qm.col(i).head(lrows.rows()) += lrows.col(i) / K[i];
    }
    return qm;
  }

  Eigen::VectorXd residual(Jet jet, const Eigen::VectorXd& uu, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& dq, const Eigen::VectorXd& qm,
                           const Eigen::VectorXd& dqm) const {
    jet.row(2) = uu.head(n).transpose() / 2.0;
    jet.row(3) = uu.tail(n).transpose() / 6.0;
    Jet lrows;
    sweep(jet, lrows);
    Eigen::VectorXd r(2 * n);
    for (int i = 0; i < n; ++i) {
      r[i] = lrows(0, i) - K[i] * (qm[i] - q[i]);
      r[n + i] = lrows(1, i) - K[i] * (dqm[i] - dq[i]);
    }
    return r;
  }

  // The output's series x .. x^(N) (times k!) along the jet: q itself, or the frame's
  // position and SO(3) log relative to R_ref.
  Jet output_rates(const Jet& jet) const {
    const int L = static_cast<int>(jet.rows());
    Jet x(L, n);
    if (!task) {
      x = jet;
    } else {
      M3s R;
      V3s p;
      link.placement(jet, frame_joint, frame_offset, R, p);
      V3s phi;
      if (has_rot) {
        M3s Re(L);
        for (int k = 0; k < L; ++k) Re[k] = Rref.transpose() * R[k];
        phi = log_series(Re, beta);
      }
      for (int k = 0; k < L; ++k)
        for (int i = 0; i < n; ++i) x(k, i) = rows[i] < 3 ? p[k][rows[i]] : phi[k][rows[i] - 3];
    }
    for (int k = 0; k < L; ++k) x.row(k) *= fact[k];
    return x;
  }

  // The jet of the same motion about t + s: c'_k = sum_{j >= k} C(j, k) s^(j - k) c_j.
  Jet shifted(const Jet& c, double s) const {
    const int L = static_cast<int>(c.rows());
    Jet out = Jet::Zero(L, c.cols());
    for (int k = 0; k < L; ++k)
      for (int j = k; j < L; ++j)
        out.row(k) += c.row(j) * (fact[j] / (fact[k] * fact[j - k]) * std::pow(s, j - k));
    return out;
  }

  // tau at the measured state; false with `err` when Newton's method does not converge.
  // du, ddu: the command's rates; Jy: J_y at q (task space).
  bool torque(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
              const Eigen::VectorXd& qm, const Eigen::VectorXd& dqm, const Eigen::VectorXd& xm,
              const Eigen::VectorXd& um, const Eigen::VectorXd& du, const Eigen::VectorXd& ddu,
              const pinocchio::Model& md, pinocchio::Data& dd, const Eigen::MatrixXd& Jy,
              Eigen::VectorXd& tau, std::string& err) {
    (void)t;
    // the reference q_d .. q_d^(N) from the ideal model
    Jet ref(N + 1, n);
    ref.row(0) = xm.head(n).transpose();
    ref.row(1) = xm.tail(n).transpose();
    Eigen::VectorXd d = A * xm + B * um;
    for (int k = 0; k < N - 1; ++k) {
      ref.row(k + 2) = d.tail(n).transpose();
      Eigen::VectorXd next = A * d;
      if (k == 0) next += B * du;
      if (k == 1) next += B * ddu;
      d = next;
    }
    // the jet: q, q', (q'', q''' by Newton), the compensator, q^(N) = 0 for now
    Jet jet = Jet::Zero(N + 1, n);
    jet.row(0) = q.transpose(), jet.row(1) = dq.transpose();
    for (int k = 4; k < N; ++k) jet.row(k) = xi.row(k - 4) / fact[k];
    if (!have_u) {
      u.setZero(2 * n);
      u.head(n) = pin::aba(md, dd, q, dq, K.cwiseProduct(qm - q));
    }
    bool converged = false;
    double last = 0.0;
    int kept = 0;
    for (int it = 0; it < max_newton && !converged; ++it) {
      Eigen::VectorXd r0;
      if (!have_J || kept == chord) {  // a fresh Jacobian at u, by central differences
        Eigen::VectorXd h(2 * n);
        for (int j = 0; j < 2 * n; ++j) h[j] = 1e-4 * (1.0 + std::abs(u[j]));
        r0 = residual(jet, u, q, dq, qm, dqm);
        Jac.resize(2 * n, 2 * n);
        for (int j = 0; j < 2 * n; ++j) {
          Eigen::VectorXd up = u, um_ = u;
          up[j] += h[j], um_[j] -= h[j];
          Jac.col(j) = (residual(jet, up, q, dq, qm, dqm) - residual(jet, um_, q, dq, qm, dqm)) /
                       (2.0 * h[j]);
        }
        have_J = true, kept = 0;
      } else {  // the chord: the kept Jacobian
        r0 = residual(jet, u, q, dq, qm, dqm);
      }
      const Eigen::VectorXd step = Jac.partialPivLu().solve(r0);
      u -= step;
      ++kept;
      ++newton;
      converged = true;
      last = 0.0;
      for (int j = 0; j < 2 * n; ++j) {
        last = std::max(last, std::abs(step[j]));
        if (!(std::abs(step[j]) <= tol * (1.0 + std::abs(u[j])))) converged = false;
      }
    }
    if (!converged) {
      std::ostringstream o;
      o << "Newton's method for (q'', q''') did not converge in " << max_newton
        << " iterations (last step " << std::setprecision(3) << last << ")";
      err = o.str();
      return false;
    }
    jet.row(2) = u.head(n).transpose() / 2.0;
    jet.row(3) = u.tail(n).transpose() / 6.0;
    // v from the error law on the output, then (task space) the joint derivative q^(N)
    const Jet x = output_rates(jet);
    Eigen::VectorXd v = ref.row(N).transpose();
    for (int k = 0; k < N; ++k) v += gains[k] * (ref.row(k) - x.row(k)).transpose();
    if (task) {
      const Eigen::VectorXd rhs = v - x.row(N).transpose();
      v = Jy.partialPivLu().solve(rhs);
    }
    jet.row(N) = v.transpose() / fact[N];
    // tau of the flat map half a period ahead (the hold's mean), or now
    const Jet at = predict_hold ? shifted(jet, 0.5 * period) : jet;
    Jet lrows, motor;
    const Jet qmj = sweep(at, lrows);
    model_rows(at, qmj, lrows, &motor);
    for (int i = 0; i < n; ++i) tau[i] = motor(0, i) + K[i] * (qmj(0, i) - at(0, i));
    // the compensator and the next guess: the chain of integrators over T, v held
    const int len = N - 1;  // q'' .. q^(N)
    Jet chain(len, n);
    for (int k = 0; k < N - 2; ++k) chain.row(k) = jet.row(k + 2) * fact[k + 2];
    chain.row(len - 1) = v.transpose();
    Jet ahead = Jet::Zero(len, n);
    for (int k = 0; k < len; ++k)
      for (int j = 0; j < len - k; ++j)
        ahead.row(k) += chain.row(k + j) * (std::pow(period, j) / fact[j]);
    for (int k = 0; k < N - 4; ++k) xi.row(k) = ahead.row(k + 2);
    u.head(n) = ahead.row(0).transpose(), u.tail(n) = ahead.row(1).transpose();
    have_u = true;
    return true;
  }
};

}  // namespace fjm
