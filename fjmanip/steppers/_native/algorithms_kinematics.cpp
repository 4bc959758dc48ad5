// Pinocchio's derivative and kinematics algorithms, instantiated once (see algorithms.hpp).

#include "algorithms.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

namespace fjm::pin {

void rnea_derivatives(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v,
                      VecIn a) {
  pinocchio::computeRNEADerivatives(model, data, q, v, a);
}

void gravity_derivatives(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, Mat& out) {
  pinocchio::computeGeneralizedGravityDerivatives(model, data, q, out);
}

void forward_kinematics(const pinocchio::Model& model, pinocchio::Data& data, VecIn q) {
  pinocchio::forwardKinematics(model, data, q);
}

void joint_jacobians(const pinocchio::Model& model, pinocchio::Data& data, VecIn q) {
  pinocchio::computeJointJacobians(model, data, q);
}

const pinocchio::SE3& frame_placement(const pinocchio::Model& model, pinocchio::Data& data,
                                      pinocchio::FrameIndex frame) {
  return pinocchio::updateFramePlacement(model, data, frame);
}

void frame_jacobian(const pinocchio::Model& model, pinocchio::Data& data,
                    pinocchio::FrameIndex frame, pinocchio::ReferenceFrame rf, Mat& J) {
  pinocchio::getFrameJacobian(model, data, frame, rf, J);
}

void integrate(const pinocchio::Model& model, VecIn q, VecIn v, Vec& out) {
  pinocchio::integrate(model, q, v, out);
}

}  // namespace fjm::pin
