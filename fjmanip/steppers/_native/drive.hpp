// The joints' drive in fjmanip's compiled core: each built-in stiffness and friction model
// of fjmanip.motor as one function of its parameter table, listed in a table of forms.
//
// A model's parameters are a row-major (rows x n) table, one column per joint, packed by
// the model's own `native_parameters` (fjmanip/motor/stiffness.py, friction.py); Python
// finds the model's form here by its `native_name`. Adding a model to the compiled engines
// is one function below and one line in its table.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace fjm {

// L_i(d): the elastic torque of joint i at deflection d = q_m - q; p: (rows x n), row-major.
using SpringFn = double (*)(const double* p, int n, int i, double d);
// tau_f,i(w): the link-side friction torque of joint i at link rate w.
using FrictionFn = double (*)(const double* p, int n, int i, double w);

struct SpringForm {
  const char* name;
  int rows;
  SpringFn torque;
};

struct FrictionForm {
  const char* name;
  int rows;
  FrictionFn torque;  // nullptr: no friction
};

// LinearStiffness, eqs. (1)-(2): k
inline double linear_spring(const double* p, int, int i, double d) { return p[i] * d; }

// CubicSoftWindupStiffness, eqs. (A3)-(A4): a1, a2, k_sw, a_sw
inline double cubic_soft_windup(const double* p, int n, int i, double d) {
  const double d2 = d * d;
  return (p[i] * d2 + p[n + i] - p[2 * n + i] * std::exp(-p[3 * n + i] * d2)) * d;
}

// ViscousFriction: b
inline double viscous_friction(const double* p, int, int i, double w) { return p[i] * w; }

// TanhFriction, eq. (A5): gamma_1 .. gamma_6
inline double tanh_friction(const double* p, int n, int i, double w) {
  const double g0 = p[i], t1 = std::tanh(p[n + i] * w), t2 = std::tanh(p[2 * n + i] * w);
  const double t3 = std::tanh(p[4 * n + i] * w);
  return g0 * t1 + (-g0) * t2 + p[3 * n + i] * t3 + p[5 * n + i] * w;
}

inline constexpr std::array<SpringForm, 2> kSpringForms{{
    {"linear", 1, linear_spring},
    {"cubic_soft_windup", 4, cubic_soft_windup},
}};

inline constexpr std::array<FrictionForm, 3> kFrictionForms{{
    {"none", 0, nullptr},
    {"viscous", 1, viscous_friction},
    {"tanh", 6, tanh_friction},
}};

// The joints' drive: springs and link-side friction, per joint, from their forms.
struct Drive {
  int n = 0;
  Eigen::VectorXd inv_jm;
  SpringFn spring_fn = linear_spring;
  FrictionFn friction_fn = nullptr;
  std::vector<double> spring_p, friction_p;
  bool has_friction = false;

  double spring(int i, double d) const { return spring_fn(spring_p.data(), n, i, d); }
  double friction(int i, double w) const { return friction_fn(friction_p.data(), n, i, w); }
};

}  // namespace fjm
