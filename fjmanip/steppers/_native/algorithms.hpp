// Pinocchio's algorithms on the double-precision model, behind plain (non-template)
// functions: the closed loop and the plant (loop.hpp, plant.hpp, dynamic_feedback.hpp)
// call these, and each algorithm is instantiated once over Pinocchio's joint collection,
// in its own translation unit (algorithms_dynamics.cpp, algorithms_kinematics.cpp)
// compiled beside module.cpp, instead of once per argument expression in one unit.
// Vector arguments are Eigen::Ref views: a VectorXd or a contiguous segment binds without
// a copy, any other expression is evaluated once into the view's own storage.

#pragma once

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

namespace fjm::pin {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using VecIn = const Eigen::Ref<const Vec>&;

// ---- dynamics (algorithms_dynamics.cpp) ----
// pinocchio::aba: the joint accelerations (data.ddq).
const Vec& aba(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v, VecIn tau,
               pinocchio::Convention convention = pinocchio::Convention::LOCAL);
// pinocchio::rnea: the joint torques (data.tau).
const Vec& rnea(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v, VecIn a);
// pinocchio::crba: the joint-space inertia, upper triangle only (data.M).
const Mat& crba(const pinocchio::Model& model, pinocchio::Data& data, VecIn q);
// pinocchio::computeGeneralizedGravity: g(q) (data.g).
const Vec& gravity(const pinocchio::Model& model, pinocchio::Data& data, VecIn q);
// pinocchio::computeCoriolisMatrix: C(q, v) (data.C).
const Mat& coriolis_matrix(const pinocchio::Model& model, pinocchio::Data& data, VecIn q,
                           VecIn v);

// ---- derivatives and kinematics (algorithms_kinematics.cpp) ----
// pinocchio::computeRNEADerivatives: data.dtau_dq, data.dtau_dv, data.M.
void rnea_derivatives(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v,
                      VecIn a);
// pinocchio::computeGeneralizedGravityDerivatives: dg/dq into `out` (nv x nv, set by caller).
void gravity_derivatives(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, Mat& out);
// pinocchio::forwardKinematics at q.
void forward_kinematics(const pinocchio::Model& model, pinocchio::Data& data, VecIn q);
// pinocchio::computeJointJacobians at q (and the joints' placements).
void joint_jacobians(const pinocchio::Model& model, pinocchio::Data& data, VecIn q);
// pinocchio::updateFramePlacement: data.oMf[frame], from the joints' placements.
const pinocchio::SE3& frame_placement(const pinocchio::Model& model, pinocchio::Data& data,
                                      pinocchio::FrameIndex frame);
// pinocchio::getFrameJacobian after joint_jacobians, into `J` (6 x nv, zeroed by caller).
void frame_jacobian(const pinocchio::Model& model, pinocchio::Data& data,
                    pinocchio::FrameIndex frame, pinocchio::ReferenceFrame rf, Mat& J);
// pinocchio::integrate: q (+) v into `out` (nq).
void integrate(const pinocchio::Model& model, VecIn q, VecIn v, Vec& out);

}  // namespace fjm::pin
