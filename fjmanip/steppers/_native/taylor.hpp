// Truncated Taylor series and a Pinocchio tree's kinematics and inverse dynamics on them
// (fjmanip/robot/taylor.py TaylorModel, fjmanip/outputs/series.py): the series of
// RNEA(q(t), q'(t), q''(t)) and of a frame's placement along a jet, every coefficient exact.
// A series is a vector of L coefficients c_k = f^(k)(0) / k!; products are Cauchy products
// truncated at order L - 1.

#pragma once

#include <Eigen/Dense>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace fjm {

using V3s = std::vector<Eigen::Vector3d>;
using M3s = std::vector<Eigen::Matrix3d>;
using Jet = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  // L x n

inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d K;
  K << 0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0;
  return K;
}

inline V3s zeros3(int L) { return V3s(L, Eigen::Vector3d::Zero()); }

// out_k = sum_{i<=k} A_i b_{k-i} (matrix-vector), a_i x b_{k-i} (cross), s_i b_{k-i} (scalar)
inline V3s mul_mv(const M3s& A, const V3s& b) {
  const int L = static_cast<int>(b.size());
  V3s out = zeros3(L);
  for (int k = 0; k < L; ++k)
    for (int i = 0; i <= k; ++i) out[k].noalias() += A[i] * b[k - i];
  return out;
}
inline M3s mul_mm(const M3s& A, const M3s& B) {
  const int L = static_cast<int>(B.size());
  M3s out(L, Eigen::Matrix3d::Zero());
  for (int k = 0; k < L; ++k)
    for (int i = 0; i <= k; ++i) out[k].noalias() += A[i] * B[k - i];
  return out;
}
inline V3s mul_cross(const V3s& a, const V3s& b) {
  const int L = static_cast<int>(b.size());
  V3s out = zeros3(L);
  for (int k = 0; k < L; ++k)
    for (int i = 0; i <= k; ++i) out[k] += a[i].cross(b[k - i]);
  return out;
}
inline V3s mul_sv(const std::vector<double>& s, const V3s& b) {
  const int L = static_cast<int>(b.size());
  V3s out = zeros3(L);
  for (int k = 0; k < L; ++k)
    for (int i = 0; i <= k; ++i) out[k] += s[i] * b[k - i];
  return out;
}
inline std::vector<double> mul_ss(const std::vector<double>& a, const std::vector<double>& b) {
  const int L = static_cast<int>(b.size());
  std::vector<double> out(L, 0.0);
  for (int k = 0; k < L; ++k)
    for (int i = 0; i <= k; ++i) out[k] += a[i] * b[k - i];
  return out;
}

// sin u(t), cos u(t): s' = u' c, c' = -u' s, coefficient by coefficient
inline void sin_cos(const std::vector<double>& u, std::vector<double>& s, std::vector<double>& c) {
  const int L = static_cast<int>(u.size());
  s.assign(L, 0.0), c.assign(L, 0.0);
  s[0] = std::sin(u[0]), c[0] = std::cos(u[0]);
  for (int k = 1; k < L; ++k) {
    double sk = 0.0, ck = 0.0;
    for (int j = 1; j <= k; ++j) {
      sk += j * u[j] * c[k - j];
      ck += j * u[j] * s[k - j];
    }
    s[k] = sk / k, c[k] = -ck / k;
  }
}

// The jet of the derivative: (k + 1) c_{k+1}, one row shorter.
inline Jet jet_derivative(const Jet& a) {
  Jet d(a.rows() - 1, a.cols());
  for (long k = 0; k + 1 < a.rows(); ++k) d.row(k) = static_cast<double>(k + 1) * a.row(k + 1);
  return d;
}

struct TaylorTree {
  int nj = 1, nv = 0;  // joints with the universe (index 0)
  std::vector<int> parent{0}, index{0};
  std::vector<char> revolute{0};
  V3s axis{Eigen::Vector3d::Zero()}, pos0{Eigen::Vector3d::Zero()},
      lever{Eigen::Vector3d::Zero()};
  M3s rot0{Eigen::Matrix3d::Identity()}, inertia{Eigen::Matrix3d::Zero()};
  std::vector<double> mass{0.0};
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();

  TaylorTree() = default;
  // From a model of single-axis joints and their type codes (plant.hpp make_joint: 0-2
  // RX..RZ, 3 revolute about `axes`, 4-6 PX..PZ, 7 prismatic along `axes`).
  TaylorTree(const pinocchio::Model& md, const std::vector<int>& types, const double* axes) {
    nj = static_cast<int>(md.njoints), nv = static_cast<int>(md.nv);
    for (int j = 1; j < nj; ++j) {
      const int t = types[j - 1];
      if (t < 0 || t > 7) throw std::invalid_argument("Taylor series: single-axis joints only");
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      if (t % 4 < 3)
        a[t % 4] = 1.0;
      else
        a = Eigen::Vector3d(axes[3 * (j - 1)], axes[3 * (j - 1) + 1], axes[3 * (j - 1) + 2]).normalized();
      parent.push_back(static_cast<int>(md.parents[j]));
      index.push_back(static_cast<int>(md.joints[j].idx_v()));
      revolute.push_back(t < 4);
      axis.push_back(a);
      rot0.push_back(md.jointPlacements[j].rotation());
      pos0.push_back(md.jointPlacements[j].translation());
      mass.push_back(md.inertias[j].mass());
      lever.push_back(md.inertias[j].lever());
      inertia.push_back(md.inertias[j].inertia().matrix());
    }
    gravity = md.gravity.linear();
  }

  // Joint j's placement in its parent along its coordinate's series: R, and t (set only
  // for a prismatic joint; a revolute one keeps the constant offset pos0).
  void transform(int j, const std::vector<double>& qj, M3s& R, V3s& t, bool& moving) const {
    const int L = static_cast<int>(qj.size());
    R.assign(L, Eigen::Matrix3d::Zero());
    if (revolute[j]) {
      std::vector<double> s, c;
      sin_cos(qj, s, c);
      const Eigen::Matrix3d K = skew(axis[j]), K2 = K * K;
      for (int k = 0; k < L; ++k) {
        const double one = k == 0 ? 1.0 : 0.0;
        R[k] = rot0[j] * (one * Eigen::Matrix3d::Identity() + s[k] * K + (one - c[k]) * K2);
      }
      moving = false;
      return;
    }
    R[0] = rot0[j];
    t = zeros3(L);
    const Eigen::Vector3d ra = rot0[j] * axis[j];
    for (int k = 0; k < L; ++k) t[k] = qj[k] * ra;
    t[0] += pos0[j];
    moving = true;
  }

  // The jet of tau = RNEA(q, q', q'') from the three jets (L x nv each).
  Jet rnea(const Jet& q, const Jet& dq, const Jet& ddq) const {
    const int L = static_cast<int>(q.rows());
    std::vector<V3s> w(nj), v(nj), dw(nj), dv(nj), fl(nj), fa(nj), pos(nj);
    std::vector<M3s> rot(nj);
    std::vector<char> moving(nj, 0);
    w[0] = v[0] = dw[0] = dv[0] = zeros3(L);
    dv[0][0] = -gravity;
    std::vector<double> qj(L), vj(L), aj(L);
    for (int j = 1; j < nj; ++j) {
      const int i = index[j], p = parent[j];
      const Eigen::Vector3d& a = axis[j];
      for (int k = 0; k < L; ++k) qj[k] = q(k, i), vj[k] = dq(k, i), aj[k] = ddq(k, i);
      bool mv = false;
      transform(j, qj, rot[j], pos[j], mv);
      moving[j] = mv;
      M3s RT(L);
      for (int k = 0; k < L; ++k) RT[k] = rot[j][k].transpose();
      w[j] = mul_mv(RT, w[p]);
      dw[j] = mul_mv(RT, dw[p]);
      V3s tw, tdw;
      if (!mv) {
        tw = zeros3(L), tdw = zeros3(L);
        for (int k = 0; k < L; ++k) tw[k] = pos0[j].cross(w[p][k]), tdw[k] = pos0[j].cross(dw[p][k]);
      } else {
        tw = mul_cross(pos[j], w[p]), tdw = mul_cross(pos[j], dw[p]);
      }
      for (int k = 0; k < L; ++k) tw[k] = v[p][k] - tw[k], tdw[k] = dv[p][k] - tdw[k];
      v[j] = mul_mv(RT, tw);
      dv[j] = mul_mv(RT, tdw);
      V3s sv(L);
      for (int k = 0; k < L; ++k) sv[k] = vj[k] * a;
      if (revolute[j]) {
        const V3s c1 = mul_cross(w[j], sv), c2 = mul_cross(v[j], sv);
        for (int k = 0; k < L; ++k) {
          dw[j][k] += aj[k] * a + c1[k];
          dv[j][k] += c2[k];
          w[j][k] += sv[k];
        }
      } else {
        const V3s c1 = mul_cross(w[j], sv);
        for (int k = 0; k < L; ++k) {
          dv[j][k] += aj[k] * a + c1[k];
          v[j][k] += sv[k];
        }
      }
      const double m = mass[j];
      const Eigen::Vector3d& cm = lever[j];
      const Eigen::Matrix3d& Ic = inertia[j];
      V3s pl(L), pa(L);
      fl[j].resize(L), fa[j].resize(L);
      for (int k = 0; k < L; ++k) {
        pl[k] = m * (v[j][k] - cm.cross(w[j][k]));
        pa[k] = Ic * w[j][k] + cm.cross(pl[k]);
        fl[j][k] = m * (dv[j][k] - cm.cross(dw[j][k]));
        fa[j][k] = Ic * dw[j][k] + cm.cross(fl[j][k]);
      }
      const V3s b1 = mul_cross(w[j], pl), b2 = mul_cross(w[j], pa), b3 = mul_cross(v[j], pl);
      for (int k = 0; k < L; ++k) {
        fl[j][k] += b1[k];
        fa[j][k] += b2[k] + b3[k];
      }
    }
    Jet tau = Jet::Zero(L, nv);
    for (int j = nj - 1; j > 0; --j) {
      const int p = parent[j];
      const V3s& f = revolute[j] ? fa[j] : fl[j];
      for (int k = 0; k < L; ++k) tau(k, index[j]) = f[k].dot(axis[j]);
      if (p > 0) {
        const V3s Rf = mul_mv(rot[j], fl[j]), Rn = mul_mv(rot[j], fa[j]);
        V3s tf;
        if (!moving[j]) {
          tf = zeros3(L);
          for (int k = 0; k < L; ++k) tf[k] = pos0[j].cross(Rf[k]);
        } else {
          tf = mul_cross(pos[j], Rf);
        }
        for (int k = 0; k < L; ++k) {
          fl[p][k] += Rf[k];
          fa[p][k] += Rn[k];
          fa[p][k] += tf[k];
        }
      }
    }
    return tau;
  }

  // The series of a frame's world placement (R, p) along q's jet; the frame hangs on
  // `joint` (0: the world) at `offset`.
  void placement(const Jet& q, int joint, const pinocchio::SE3& offset, M3s& R, V3s& p) const {
    const int L = static_cast<int>(q.rows());
    std::vector<int> chain;
    for (int j = joint; j > 0; j = parent[j]) chain.push_back(j);
    R.assign(L, Eigen::Matrix3d::Zero());
    R[0].setIdentity();
    p = zeros3(L);
    std::vector<double> qj(L);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int j = *it;
      for (int k = 0; k < L; ++k) qj[k] = q(k, index[j]);
      M3s Rl;
      V3s t;
      bool mv = false;
      transform(j, qj, Rl, t, mv);
      if (!mv) {
        t = zeros3(L);
        t[0] = pos0[j];
      }
      const V3s shift = mul_mv(R, t);
      for (int k = 0; k < L; ++k) p[k] += shift[k];
      R = mul_mm(R, Rl);
    }
    for (int k = 0; k < L; ++k) {
      p[k] += R[k] * offset.translation();
      R[k] = R[k] * offset.rotation();
    }
  }
};

// phi(t) = log(Re(t)) from Re's series by phi' = J_r^-1(phi) omega_b, J_r^-1 = I + [phi]x / 2
// + beta(|phi|^2) [phi]x^2, beta by its power series `b` (fjmanip/outputs/series.py).
inline V3s log_series(const M3s& Re, const std::vector<double>& b) {
  const int L = static_cast<int>(Re.size());
  M3s Rd(L - 1), RT(L - 1);
  for (int k = 0; k + 1 < L; ++k) Rd[k] = static_cast<double>(k + 1) * Re[k + 1], RT[k] = Re[k].transpose();
  const M3s W = mul_mm(RT, Rd);
  V3s w(L - 1);
  for (int k = 0; k + 1 < L; ++k) w[k] = Eigen::Vector3d(W[k](2, 1), W[k](0, 2), W[k](1, 0));
  V3s phi = zeros3(L);
  phi[0] = pinocchio::log3(Re[0]);
  for (int k = 0; k + 1 < L; ++k) {
    const V3s pk(phi.begin(), phi.begin() + k + 1), wk(w.begin(), w.begin() + k + 1);
    std::vector<double> s(k + 1, 0.0);
    for (int i = 0; i <= k; ++i)
      for (int r = 0; r <= i; ++r) s[i] += pk[r].dot(pk[i - r]);
    std::vector<double> beta(k + 1, 0.0);
    beta[0] = b.back();
    for (int mm = static_cast<int>(b.size()) - 2; mm >= 0; --mm) {
      beta = mul_ss(beta, s);
      beta[0] += b[mm];
    }
    const V3s c1 = mul_cross(pk, wk), c2 = mul_cross(pk, c1), c3 = mul_sv(beta, c2);
    phi[k + 1] = (wk[k] + 0.5 * c1[k] + c3[k]) / static_cast<double>(k + 1);
  }
  return phi;
}

}  // namespace fjm
