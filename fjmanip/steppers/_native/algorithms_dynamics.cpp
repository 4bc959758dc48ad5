// Pinocchio's dynamics algorithms, instantiated once (see algorithms.hpp).

#include "algorithms.hpp"

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace fjm::pin {

const Vec& aba(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v, VecIn tau,
               pinocchio::Convention convention) {
  return pinocchio::aba(model, data, q, v, tau, convention);
}

const Vec& rnea(const pinocchio::Model& model, pinocchio::Data& data, VecIn q, VecIn v, VecIn a) {
  return pinocchio::rnea(model, data, q, v, a);
}

const Mat& crba(const pinocchio::Model& model, pinocchio::Data& data, VecIn q) {
  return pinocchio::crba(model, data, q);
}

const Vec& gravity(const pinocchio::Model& model, pinocchio::Data& data, VecIn q) {
  return pinocchio::computeGeneralizedGravity(model, data, q);
}

const Mat& coriolis_matrix(const pinocchio::Model& model, pinocchio::Data& data, VecIn q,
                           VecIn v) {
  return pinocchio::computeCoriolisMatrix(model, data, q, v);
}

}  // namespace fjm::pin
