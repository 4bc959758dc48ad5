// The articulated-body algorithm on a free-flyer root, in body coordinates: the joint
// accelerations and the base's spatial acceleration of a tree of single-axis joints on a
// free-floating base with no gravity (Featherstone, Rigid Body Dynamics Algorithms, 2008,
// Table 7.1 with the floating base of Sec. 9.4). The same accelerations as
// pinocchio::aba on the free-flyer tree (fjmanip.plant.floating), to rounding, at a cost
// close to the fixed-base arm's: with no gravity the base pose does not enter the
// dynamics, so the base is a body whose 6 x 6 articulated inertia is solved once per call
// instead of a generic six-axis joint.
//
// Spatial vectors follow Pinocchio's order (linear, then angular); the base twist is in
// the base frame (the free flyer's v), and so is the base acceleration returned (its a).
#pragma once

#include <pinocchio/multibody.hpp>

#include <Eigen/Cholesky>
#include <stdexcept>
#include <vector>

namespace fjm {

struct FreeRootABA {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  int nb = 0;                             // bodies after the base
  std::vector<int> parent;                // -1: the base, else a body index (< own)
  std::vector<int> iq, iv;                // each body's joint entry in the tree's q and v
  std::vector<pinocchio::SE3> placement;  // joint placement in the parent body's frame
  std::vector<Eigen::Vector3d> axis;      // the joint's axis in its frame
  std::vector<char> revolute;             // revolute (1) or prismatic (0)
  std::vector<pinocchio::Inertia> inertia_sp;  // each body's spatial inertia (own frame)
  Mat6 base_inertia;
  // work buffers
  std::vector<pinocchio::SE3> X;  // the body's frame in the base's
  std::vector<Vec6> S, v, c, pA, U, a;
  std::vector<Mat6> IA;
  std::vector<double> D, u;
  Mat6 IA0;
  Vec6 pA0;
  Eigen::LDLT<Mat6> ldlt;

  // From a Pinocchio model whose joint 1 is a free flyer and every other joint has one axis.
  void init(const pinocchio::Model& m) {
    nb = m.njoints - 2;
    if (nb < 0 || m.joints[1].nv() != 6)
      throw std::invalid_argument("free-root ABA: joint 1 must be a free flyer");
    base_inertia = m.inertias[1].matrix();
    parent.resize(nb), iq.resize(nb), iv.resize(nb), placement.resize(nb);
    axis.resize(nb), revolute.resize(nb), inertia_sp.resize(nb), X.resize(nb), IA.resize(nb);
    for (auto* w : {&S, &v, &c, &pA, &U, &a}) w->resize(nb);
    D.resize(nb), u.resize(nb);
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(m.nq);
    for (int b = 0; b < nb; ++b) {
      const int j = b + 2;
      if (m.joints[j].nv() != 1 || m.joints[j].nq() != 1)
        throw std::invalid_argument("free-root ABA: single-axis joints after the root");
      parent[b] = m.parents[j] == 1 ? -1 : static_cast<int>(m.parents[j]) - 2;
      iq[b] = m.joints[j].idx_q(), iv[b] = m.joints[j].idx_v();
      placement[b] = m.jointPlacements[j];
      inertia_sp[b] = m.inertias[j];
      pinocchio::JointData jd = m.joints[j].createData();
      m.joints[j].calc(jd, q0);
      const Vec6 s = jd.S().matrix();
      revolute[b] = s.tail<3>().squaredNorm() > 0.0;
      axis[b] = revolute[b] ? Eigen::Vector3d(s.tail<3>()) : Eigen::Vector3d(s.head<3>());
    }
  }

  // a (nv) = [base acceleration (6); joint accelerations] at joint positions q (the
  // tree's nq, base entries unused), velocities w (nv) and joint-space forces tf (nv, base
  // entries zero: no wrench on the base). Every spatial quantity is expressed in the
  // inertial frame that coincides with the base frame at this instant (Pinocchio's WORLD
  // convention with the base at the identity): the articulated inertias then add up
  // without frame changes, and the base's spatial acceleration there is its v-dot.
  void run(const Eigen::VectorXd& q, const Eigen::VectorXd& w, const Eigen::VectorXd& tf,
           Eigen::VectorXd& out) {
    const Vec6 v0 = w.head<6>();
    IA0 = base_inertia;
    pA0 = pinocchio::Motion(v0).cross(pinocchio::Force(base_inertia * v0)).toVector();
    for (int b = 0; b < nb; ++b) {  // outward: placements, velocities, bias forces
      const double qb = q[iq[b]], dq = w[iv[b]];
      const Eigen::Vector3d& ax = axis[b];
      pinocchio::SE3 J;
      if (revolute[b]) {
        const double s = std::sin(qb), co = std::cos(qb);
        Eigen::Matrix3d K;
        K << 0.0, -ax[2], ax[1], ax[2], 0.0, -ax[0], -ax[1], ax[0], 0.0;
        J = pinocchio::SE3(Eigen::Matrix3d::Identity() + s * K + (1.0 - co) * (K * K),
                           Eigen::Vector3d::Zero());
      } else {
        J = pinocchio::SE3(Eigen::Matrix3d::Identity(), qb * ax);
      }
      X[b] = parent[b] < 0 ? placement[b] * J : X[parent[b]] * (placement[b] * J);
      Vec6 sj = Vec6::Zero();  // the joint's axis in the (base) frame
      const Eigen::Vector3d axw = X[b].rotation() * ax;
      if (revolute[b]) {
        sj.tail<3>() = axw;
        sj.head<3>() = X[b].translation().cross(axw);
      } else {
        sj.head<3>() = axw;
      }
      S[b] = sj;
      const Vec6& vp = parent[b] < 0 ? v0 : v[parent[b]];
      v[b] = vp + sj * dq;
      const pinocchio::Motion vb(v[b]);
      c[b] = vb.cross(pinocchio::Motion(sj * dq)).toVector();
      IA[b] = X[b].act(inertia_sp[b]).matrix();
      pA[b] = vb.cross(pinocchio::Force(IA[b] * v[b])).toVector();
    }
    for (int b = nb - 1; b >= 0; --b) {  // inward: articulated inertias and bias forces
      U[b].noalias() = IA[b] * S[b];
      D[b] = S[b].dot(U[b]);
      u[b] = tf[iv[b]] - S[b].dot(pA[b]);
      Mat6& Ia = IA[b];
      Ia.noalias() -= U[b] * (U[b].transpose() / D[b]);
      Vec6& pa = pA[b];
      pa.noalias() += Ia * c[b];
      pa += U[b] * (u[b] / D[b]);
      if (parent[b] < 0) {
        IA0 += Ia, pA0 += pa;
      } else {
        IA[parent[b]] += Ia, pA[parent[b]] += pa;
      }
    }
    ldlt.compute(IA0);
    const Vec6 a0 = ldlt.solve(-pA0);
    out.head<6>() = a0;
    for (int b = 0; b < nb; ++b) {  // outward: accelerations
      const Vec6& ap = parent[b] < 0 ? a0 : a[parent[b]];
      a[b] = ap + c[b];
      const double qdd = (u[b] - U[b].dot(a[b])) / D[b];
      a[b] += S[b] * qdd;
      out[iv[b]] = qdd;
    }
  }
};

}  // namespace fjm
