// fjmanip's compiled core as a typed Python module (nanobind): the plant stepper and the
// whole closed loop (see fjmanip/steppers/native.py and fjmanip/loop/compiled.py).
//
// Everything crosses the boundary as a named, typed argument: NumPy arrays whose dtype
// (float64 or int32), C-contiguity and shape are checked here against the sizes they must
// have, small config structs with named fields (LoopConfig), and the objects below. A
// wrong array raises fjmanip.errors.DimensionError naming the argument, the expected and
// the received shape; no pointer, code array or size travels untyped. The objects keep a
// reference to every array they read or write during a run, so none can be freed under
// them.
//
//   Tree        a Pinocchio model rebuilt from the arm's arrays (single-axis joints)
//   Kinematics  a Tree with the output's frame
//   Plant       the flexible-joint plant of plant.hpp and its RK4 step, or the free-floating
//               one of floating.hpp and its RKMK4 step
//   Loop        the closed loop of loop.hpp, advanced in chunks with the GIL released
//   ideal_states(...)  the ideal model's exact discretisation over a run

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include "loop.hpp"

#include <memory>
#include <type_traits>
#include <sstream>

namespace nb = nanobind;
using namespace fjm;

namespace {

constexpr int kAbi = 21;

using Array = nb::ndarray<nb::ro, nb::numpy, nb::device::cpu>;  // read
using Out = nb::ndarray<nb::numpy, nb::device::cpu>;             // written by the core

// A shape mismatch, raised in Python as fjmanip.errors.DimensionError(name, expected, actual).
struct ShapeError : std::exception {
  std::string name, expected, actual;
  ShapeError(std::string n, std::string e, std::string a)
      : name(std::move(n)), expected(std::move(e)), actual(std::move(a)) {}
  const char* what() const noexcept override { return name.c_str(); }
};

std::string shape_text(const std::vector<long>& s) {
  std::ostringstream o;
  o << "(";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << (s.size() == 1 ? ",)" : ")");
  return o.str();
}

template <class T>
const char* dtype_name() {
  return std::is_same<T, double>::value ? "float64" : "int32";
}

// The data of `a` after checking dtype T, C-contiguity (of a non-empty array) and shape
// (-1: any size there).
template <class T, class A>
auto data_of(const A& a, const char* name, std::vector<long> shape) {
  std::vector<long> got(a.ndim());
  for (size_t i = 0; i < a.ndim(); ++i) got[i] = static_cast<long>(a.shape(i));
  std::vector<long> want = shape;
  bool ok = got.size() == want.size();
  for (size_t i = 0; ok && i < want.size(); ++i) {
    if (want[i] < 0) want[i] = got[i];
    ok = got[i] == want[i];
  }
  if (!ok) throw ShapeError(name, shape_text(want) + " " + dtype_name<T>(), shape_text(got));
  if (a.dtype() != nb::dtype<T>())
    throw ShapeError(name, shape_text(want) + " " + dtype_name<T>(),
                     shape_text(got) + " of another dtype");
  long stride = 1, size = 1;
  for (size_t i = 0; i < a.ndim(); ++i) size *= static_cast<long>(a.shape(i));
  for (size_t i = a.ndim(); size > 0 && i-- > 0;) {  // an empty array has no layout to check
    if (a.shape(i) > 1 && a.stride(i) != stride)
      throw ShapeError(name, shape_text(want) + " C-contiguous", shape_text(got) + " strided");
    stride *= static_cast<long>(a.shape(i));
  }
  using P = std::conditional_t<std::is_same<A, Out>::value, T*, const T*>;
  return static_cast<P>(a.data());
}

template <class A>
std::vector<long> dims(const A& a) {
  std::vector<long> s(a.ndim());
  for (size_t i = 0; i < a.ndim(); ++i) s[i] = static_cast<long>(a.shape(i));
  return s;
}

struct Tree {
  pinocchio::Model model;
  int nj = 0;
  std::vector<int> types;    // the joints' type codes (plant.hpp make_joint)
  std::vector<double> axes;  // their axes (nj x 3, row-major)
};

std::shared_ptr<Tree> make_tree(const Array& parents, const Array& types, const Array& axes,
                                const Array& placements, const Array& inertias,
                                const Array& gravity) {
  if (parents.ndim() != 1) throw ShapeError("parents", "(nj,) int32", shape_text(dims(parents)));
  const long nj = static_cast<long>(parents.shape(0));
  auto t = std::make_shared<Tree>();
  t->nj = static_cast<int>(nj);
  const int* par = data_of<int>(parents, "parents", {nj});
  const int* ty = data_of<int>(types, "types", {nj});
  for (long j = 0; j < nj; ++j)
    if (par[j] < 0 || par[j] > j)
      throw std::invalid_argument("joint " + std::to_string(j + 1) + ": parent " +
                                  std::to_string(par[j]) + " is not an earlier joint");
  t->types.assign(ty, ty + nj);
  const double* ax = data_of<double>(axes, "axes", {nj, 3});
  t->axes.assign(ax, ax + 3 * nj);
  t->model = build_model(static_cast<int>(nj), par, ty, ax,
                         data_of<double>(placements, "placements", {nj, 12}),
                         data_of<double>(inertias, "inertias", {nj, 13}),
                         data_of<double>(gravity, "gravity", {3}));
  return t;
}

struct Kinematics {
  std::shared_ptr<Tree> tree;
  std::shared_ptr<Kin> kin;
};

Kinematics make_kinematics(std::shared_ptr<Tree> tree, int frame_parent, const Array& placement) {
  if (frame_parent < 0 || frame_parent > tree->nj)
    throw std::invalid_argument("frame parent " + std::to_string(frame_parent) +
                                " is not a joint of the tree");
  const double* P = data_of<double>(placement, "frame_placement", {12});
  auto k = std::make_shared<Kin>();
  k->model = tree->model;
  Eigen::Matrix3d R;
  R << P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8];
  const pinocchio::SE3 M(R, Eigen::Vector3d(P[9], P[10], P[11]));
  k->fid = k->model.addFrame(pinocchio::Frame(
      "output", static_cast<pinocchio::JointIndex>(frame_parent), M, pinocchio::OP_FRAME));
  k->data = pinocchio::Data(k->model);
  return Kinematics{tree, k};
}

// The flexible-joint plant: coupling 0 "none" (1)-(2), 1 "constant" (A1)-(A2) (the tree
// carries the Schur complement), 2 "rotor_bodies" (the 2n-joint tree); its stiffness and
// friction are forms of drive.hpp (their index there, and a rows x n parameter table).
struct PlantHandle {
  std::shared_ptr<Stepper> stepper;
  Plant* fixed = nullptr;        // a fixed base
  FloatPlant* floating = nullptr;  // or a free one
  int n = 0;
};

// [(name, rows)] of a table of drive.hpp's forms, in the order of their codes.
template <class Table>
nb::list forms_list(const Table& table) {
  nb::list out;
  for (const auto& f : table) out.append(nb::make_tuple(f.name, f.rows));
  return out;
}

// The drive (drive.hpp) from its forms' indices and parameter tables (shapes checked).
void fill_drive(Drive& p, int n, const Array& inv_jm, int stiffness_kind, const Array& stiffness,
                int friction_kind, const Array& friction, const Array& damping,
                const Array& backlash, int motor_friction_kind, const Array& motor_friction,
                const Array& internal_codes, const Array& internal) {
  const int ns = static_cast<int>(kSpringForms.size()), nf = static_cast<int>(kFrictionForms.size());
  if (stiffness_kind < 0 || stiffness_kind >= ns)
    throw std::invalid_argument("stiffness code: an index of stiffness_forms()");
  if (friction_kind < 0 || friction_kind >= nf)
    throw std::invalid_argument("friction code: an index of friction_forms()");
  if (motor_friction_kind < 0 || motor_friction_kind >= nf)
    throw std::invalid_argument("motor friction code: an index of friction_forms()");
  p.n = n;
  p.defl.assign(n, 0.0), p.fric.assign(n, 0.0), p.defl_rate.assign(n, 0.0);
  const double* d = data_of<double>(damping, "damping", {n});
  p.damping.assign(d, d + n);
  p.has_damping = false;
  for (int i = 0; i < n; ++i) p.has_damping = p.has_damping || d[i] != 0.0;
  const double* g = data_of<double>(backlash, "backlash", {2, n});  // b; smoothing
  p.gap.assign(g, g + n), p.gap_eps.assign(g + n, g + 2 * n), p.slope.assign(n, 1.0);
  p.has_backlash = false;
  for (int i = 0; i < n; ++i) p.has_backlash = p.has_backlash || g[i] != 0.0;
  const FrictionForm& mf = kFrictionForms[motor_friction_kind];
  p.motor_friction_fn = mf.torque, p.has_motor_friction = mf.torque != nullptr;
  p.mfric.assign(n, 0.0);
  if (mf.rows > 0) {
    const double* f = data_of<double>(motor_friction, "motor_friction", {mf.rows, n});
    p.motor_friction_p.assign(f, f + static_cast<long>(mf.rows) * n);
  }
  p.inv_jm = copy_vec(data_of<double>(inv_jm, "inv_jm", {n}), n);
  const SpringForm& sf = kSpringForms[stiffness_kind];
  const double* s = data_of<double>(stiffness, "stiffness", {sf.rows, n});
  p.spring_fn = sf.torque, p.spring_p.assign(s, s + static_cast<long>(sf.rows) * n);
  const FrictionForm& ff = kFrictionForms[friction_kind];
  p.friction_fn = ff.torque, p.has_friction = ff.torque != nullptr;
  if (ff.rows > 0) {
    const double* f = data_of<double>(friction, "friction", {ff.rows, n});
    p.friction_p.assign(f, f + static_cast<long>(ff.rows) * n);
  }
  // stateful elements: (form code, side) per element, their tables stacked in that order
  const int* codes = data_of<int>(internal_codes, "internal_codes", {-1, 2});
  const long k = static_cast<long>(internal_codes.shape(0));
  long rows = 0;
  const int nst = static_cast<int>(kStatefulForms.size());
  for (long e = 0; e < k; ++e) {
    if (codes[2 * e] < 0 || codes[2 * e] >= nst)
      throw std::invalid_argument("stateful code: an index of stateful_forms()");
    if (codes[2 * e + 1] < 0 || codes[2 * e + 1] > 2)
      throw std::invalid_argument("stateful side: 0 friction, 1 motor friction, 2 hysteresis");
    rows += kStatefulForms[codes[2 * e]].rows;
  }
  // (an empty table's strides are the binding's own: checked only when there are rows)
  const double* t = rows > 0 ? data_of<double>(internal, "internal", {rows, n}) : nullptr;
  p.internal.clear();
  p.st_friction = p.st_motor_friction = false;
  for (long e = 0, r = 0; e < k; ++e) {
    const StatefulForm& sf = kStatefulForms[codes[2 * e]];
    Internal el;
    el.eval = sf.eval, el.side = codes[2 * e + 1];
    el.p.assign(t + r * n, t + (r + sf.rows) * n);
    r += sf.rows;
    p.st_friction = p.st_friction || el.side == Internal::kFriction;
    p.st_motor_friction = p.st_motor_friction || el.side == Internal::kMotorFriction;
    p.internal.push_back(std::move(el));
  }
  p.st_torque.assign(n, 0.0), p.st_rate.assign(n, 0.0);
  p.st_fric.assign(n, 0.0), p.st_mfric.assign(n, 0.0);
}

PlantHandle make_plant(std::shared_ptr<Tree> tree, int n, int coupling, const Array& link_index,
                       const Array& rotor_index, const Array& S, const Array& inv_jm,
                       int stiffness_kind, const Array& stiffness, int friction_kind,
                       const Array& friction, const Array& damping, const Array& backlash,
                       int motor_friction_kind, const Array& motor_friction,
                       const Array& internal_codes, const Array& internal, double h,
                       int substeps) {
  if (n <= 0) throw std::invalid_argument("n must be > 0");
  if (coupling < 0 || coupling > 2) throw std::invalid_argument("coupling code 0, 1 or 2");
  if (!(h > 0.0) || substeps < 1) throw std::invalid_argument("h > 0 and substeps >= 1");
  const int nv = tree->model.nv;
  if (nv != (coupling == 2 ? 2 * n : n))
    throw ShapeError("tree", std::to_string(coupling == 2 ? 2 * n : n) + " joints",
                     std::to_string(nv) + " joints");
  auto p = std::make_shared<Plant>();
  fill_drive(*p, n, inv_jm, stiffness_kind, stiffness, friction_kind, friction, damping,
             backlash, motor_friction_kind, motor_friction, internal_codes, internal);
  p->model = tree->model;
  p->data = pinocchio::Data(p->model);
  p->coupling = coupling;
  if (coupling == 2) {
    const int* li = data_of<int>(link_index, "link_index", {n});
    const int* ri = data_of<int>(rotor_index, "rotor_index", {n});
    for (int i = 0; i < n; ++i)
      if (li[i] < 0 || li[i] >= nv || ri[i] < 0 || ri[i] >= nv)
        throw std::invalid_argument("link/rotor index outside the tree");
    p->li.assign(li, li + n);
    p->ri.assign(ri, ri + n);
  }
  p->S = Eigen::Map<const RowMat>(data_of<double>(S, "S", {n, n}), n, n);
  p->ST = p->S.transpose();
  p->SJ = p->S * p->inv_jm.asDiagonal();
  p->h = h;
  p->substeps = substeps;
  p->L.setZero(n), p->tl.setZero(n), p->b2.setZero(n), p->rhs.setZero(n);
  p->qa.setZero(nv), p->va.setZero(nv), p->ta.setZero(nv);
  p->z.setZero(p->state_size()), p->zs.setZero(p->state_size());
  p->K.setZero(p->state_size(), 4);
  PlantHandle out;
  out.fixed = p.get(), out.n = n, out.stepper = p;
  return out;
}

// The free-floating plant (floating.hpp) on a tree whose joint 1 is the free flyer: where
// each arm joint (and, with rotor bodies, each rotor) sits in the tree's q and v.
PlantHandle make_floating_plant(std::shared_ptr<Tree> tree, int n, bool rotor_bodies,
                                const Array& link_q, const Array& link_v, const Array& rotor_q,
                                const Array& rotor_v, const Array& inv_jm, int stiffness_kind,
                                const Array& stiffness, int friction_kind, const Array& friction,
                                const Array& damping, const Array& backlash,
                                int motor_friction_kind, const Array& motor_friction,
                                const Array& internal_codes, const Array& internal, double h,
                                int substeps) {
  if (n <= 0) throw std::invalid_argument("n must be > 0");
  if (!(h > 0.0) || substeps < 1) throw std::invalid_argument("h > 0 and substeps >= 1");
  const auto& md = tree->model;
  if (md.njoints < 2 || md.joints[1].shortname() != "JointModelFreeFlyer")
    throw std::invalid_argument("a free-floating tree has the free flyer as joint 1");
  const int nq = md.nq, nv = md.nv, want = 6 + (rotor_bodies ? 2 * n : n);
  if (nv != want) throw ShapeError("tree", std::to_string(want) + " velocities",
                                   std::to_string(nv) + " velocities");
  if (nq != nv + 1) throw std::invalid_argument("single-axis joints below the free flyer");
  auto p = std::make_shared<FloatPlant>();
  fill_drive(*p, n, inv_jm, stiffness_kind, stiffness, friction_kind, friction, damping,
             backlash, motor_friction_kind, motor_friction, internal_codes, internal);
  p->model = md;
  p->rotor_bodies = rotor_bodies;
  auto indices = [&](const Array& a, const char* name, int size, int hi, std::vector<int>& out) {
    const int* v = data_of<int>(a, name, {size});
    for (int i = 0; i < size; ++i)
      if (v[i] < 0 || v[i] >= hi) throw std::invalid_argument(std::string(name) + " outside the tree");
    out.assign(v, v + size);
  };
  indices(link_q, "link_q", n, nq, p->link_q);
  indices(link_v, "link_v", n, nv, p->link_v);
  const int nr = rotor_bodies ? n : 0;
  indices(rotor_q, "rotor_q", nr, nq, p->rotor_q);
  indices(rotor_v, "rotor_v", nr, nv, p->rotor_v);
  p->h = h;
  p->substeps = substeps;
  p->init_buffers();
  PlantHandle out;
  out.floating = p.get(), out.n = n, out.stepper = p;
  return out;
}

Out new_array(std::vector<size_t> shape) {
  size_t size = 1;
  for (size_t s : shape) size *= s;
  auto* buf = new double[size]();
  nb::capsule owner(buf, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return Out(buf, shape.size(), shape.data(), owner, nullptr, nb::dtype<double>());
}

// The closed loop's sizes and switches, by name (what used to be a 16-int array).
struct LoopConfig {
  int n = 0, m = 0, n_m = 0, p_m = 0, samples = 0, hold = 1, log_every = 1, law_log_every = 1;
  bool task_space = false, motor_side = false, gravity = false, has_rotation = false;
  int law = 0;  // 0 adaptive composite, 1 constant gains, 2 model-based, 3 motor PD
  int blocks = 1;
  double dt = 1e-3, alpha = 1.0, divergence_limit = 1e6;
};

struct LoopHandle {
  std::unique_ptr<Loop> loop;
  PlantHandle plant;
  Kinematics kin, nom, momentum;
  std::vector<nb::object> keep;  // every array the loop reads or writes during a run
  long rows = 0, law_rows = 0;

  const double* in(const Array& a, const char* name, std::vector<long> shape) {
    const double* p = data_of<double>(a, name, std::move(shape));
    keep.push_back(nb::cast(a));
    return p;
  }
  double* out(const Out& a, const char* name, std::vector<long> shape) {
    double* p = data_of<double>(a, name, std::move(shape));
    keep.push_back(nb::cast(a));
    return p;
  }
};

long ceil_div(long a, long b) { return (a + b - 1) / b; }

std::unique_ptr<LoopHandle> make_loop(PlantHandle plant, Kinematics kin, const LoopConfig& c,
                                      const Array& rows, const Array& reference_rotation,
                                      const Array& kv, const Array& z0, const Array& u_m,
                                      const Array& x_m, const Array& y_m, const Out& z_log,
                                      const Out& tau_log, const Out& x_log,
                                      const Out& xdot_log, const Out& ee_log) {
  const int n = c.n, m = c.m;
  if (n != plant.n) throw ShapeError("config.n", std::to_string(plant.n), std::to_string(n));
  if (m <= 0 || c.samples < 0 || c.hold < 1 || c.log_every < 1 || c.law_log_every < 1 ||
      c.blocks < 1 || c.law < 0 || c.law > 6 || !(c.dt > 0.0))
    throw std::invalid_argument(
        "LoopConfig: m > 0, samples >= 0, hold, log_every, law_log_every, blocks >= 1, "
        "law 0..6 and dt > 0");
  auto h = std::make_unique<LoopHandle>();
  h->plant = plant;
  h->kin = kin;
  auto L = std::make_unique<Loop>();
  L->plant = plant.stepper.get();
  L->kin = kin.kin.get();
  L->floating = plant.floating;
  L->fixed_plant = dynamic_cast<Plant*>(plant.stepper.get());
  L->ns = plant.stepper->state_size();
  if (plant.floating != nullptr) {
    if (kin.tree->model.nv != plant.floating->nv)
      throw std::invalid_argument("on a free base the output's kinematics is the plant's tree");
    if (c.law >= 2 || c.gravity)
      throw std::invalid_argument("the nominal-model baselines and gravity compensation need a fixed base");
    L->qf_out.setZero(plant.floating->nq);
    L->Jf.setZero(6, plant.floating->nv);
    L->Mbq.setZero(6, n);
    const auto& fm = kin.tree->model;
    L->oIc.assign(fm.njoints, pinocchio::Inertia::Zero());
    L->link_joint.assign(n, 0);
    for (int j = 1; j < static_cast<int>(fm.njoints); ++j)
      for (int i = 0; i < n; ++i)
        if (fm.joints[j].nv() == 1 && fm.joints[j].idx_v() == plant.floating->link_v[i])
          L->link_joint[i] = j;
  }
  L->n = n, L->m = m, L->nm = c.n_m, L->pm = c.p_m, L->N = c.samples;
  L->hold = c.hold, L->every = c.log_every, L->ctrl_every = c.law_log_every;
  L->out_kind = c.task_space ? 1 : 0, L->motor_side = c.motor_side ? 1 : 0, L->law = c.law;
  L->blocks = c.blocks, L->gravity = c.gravity ? 1 : 0, L->has_rot = c.has_rotation;
  L->dt = c.dt, L->alpha = c.alpha, L->limit = c.divergence_limit;
  L->limit2 = L->limit * L->limit;
  const int* r = data_of<int>(rows, "rows", {m});
  for (int i = 0; c.task_space && i < m; ++i)
    if (r[i] < 0 || r[i] > 5) throw std::invalid_argument("task-space output rows are 0..5");
  L->rows.assign(r, r + m);
  L->Rref = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
      data_of<double>(reference_rotation, "reference_rotation", {3, 3}));
  L->kv = copy_vec(data_of<double>(kv, "kv", {n}), n);
  L->z = copy_vec(data_of<double>(z0, "z0", {L->ns}), L->ns);
  const long N = c.samples;
  L->U = h->in(u_m, "u_m", {N, c.p_m});
  L->XM = h->in(x_m, "x_m", {N, c.n_m});
  L->YM = h->in(y_m, "y_m", {N, m});
  h->rows = ceil_div(N, c.log_every);
  h->law_rows = ceil_div(ceil_div(N, c.hold), c.law_log_every);
  L->Z = h->out(z_log, "z_log", {h->rows, L->ns});
  L->TAU = h->out(tau_log, "tau_log", {h->rows, n});
  L->X = h->out(x_log, "x_log", {h->rows, m});
  L->XD = h->out(xdot_log, "xdot_log", {h->rows, m});
  L->EE = h->out(ee_log, "ee_log", {h->rows, 3});
  const int b = c.blocks;
  L->KI.setZero(m, b), L->er.setZero(m, b), L->er_prev.setZero(m, b);
  L->Kc.setZero(m, b), L->Rc.setZero(m, b);
  L->znext.setZero(L->ns), L->tau.setZero(n), L->x.setZero(m), L->xdot.setZero(m);
  L->y.setZero(m), L->e.setZero(m), L->u.setZero(m), L->r.setZero(m * b), L->ee.setZero(3);
  L->qv.setZero(n), L->qmv.setZero(n), L->dqv.setZero(n), L->dqmv.setZero(n);
  L->J.setZero(m, n), L->J6.setZero(6, n), L->Jrot.setZero(3, n);
  h->loop = std::move(L);
  return h;
}

// Law 0: the adaptive composite (41)-(44), (52): Gamma_P, the Tustin lead and gain (m x
// blocks) and the logs it writes (K_e: rows x m, K_x: rows x m x n_m, K_u: rows x m x p_m,
// u: rows x m, rows = the law's logged calls).
void set_adaptive(LoopHandle& h, const Array& gamma_p, const Array& lead, const Array& gain,
                  const Out& K_e_log, nb::object K_x_log, nb::object K_u_log,
                  const Out& u_log) {
  Loop& L = *h.loop;
  if (L.law != 0) throw std::invalid_argument("set_adaptive needs config.law = 0");
  const int m = L.m, b = L.blocks;
  L.gp = Eigen::Map<const RowMat>(data_of<double>(gamma_p, "gamma_p", {m, b}), m, b);
  L.lead = Eigen::Map<const RowMat>(data_of<double>(lead, "lead", {m, b}), m, b);
  L.gain = Eigen::Map<const RowMat>(data_of<double>(gain, "gain", {m, b}), m, b);
  if (K_e_log.ndim() != 2 || static_cast<long>(K_e_log.shape(0)) < h.law_rows)
    throw ShapeError("K_e_log", "(at least " + std::to_string(h.law_rows) + ", " +
                     std::to_string(m) + ") float64", shape_text(dims(K_e_log)));
  const long R = static_cast<long>(K_e_log.shape(0));
  L.KELOG = h.out(K_e_log, "K_e_log", {R, m});
  L.ULOG = h.out(u_log, "u_log", {R, m});
  if (b > 1) {
    if (K_x_log.is_none() || K_u_log.is_none())
      throw std::invalid_argument("the feedforward law (blocks > 1) needs K_x_log and K_u_log");
    L.KXLOG = h.out(nb::cast<Out>(K_x_log), "K_x_log", {R, m, L.nm});
    L.KULOG = h.out(nb::cast<Out>(K_u_log), "K_u_log", {R, m, L.pm});
  }
}

// Law 1: constant gains K_e (m x m), K_x (m x n_m) and K_u (m x p_m), each optional but K_e.
void set_fixed(LoopHandle& h, const Array& K_e, nb::object K_x, nb::object K_u) {
  Loop& L = *h.loop;
  if (L.law != 1) throw std::invalid_argument("set_fixed needs config.law = 1");
  const int m = L.m;
  L.Ke = Eigen::Map<const RowMat>(data_of<double>(K_e, "K_e", {m, m}), m, m);
  L.has_kx = !K_x.is_none(), L.has_ku = !K_u.is_none();
  if (L.has_kx)
    L.Kx = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(K_x), "K_x", {m, L.nm}), m,
                                    L.nm);
  if (L.has_ku)
    L.Ku = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(K_u), "K_u", {m, L.pm}), m,
                                    L.pm);
}

void set_nominal(LoopHandle& h, Kinematics nom) {
  Loop& L = *h.loop;
  if (nom.tree->model.nv != L.n) throw ShapeError("nominal", std::to_string(L.n) + " joints",
                                                  std::to_string(nom.tree->model.nv) + " joints");
  h.nom = nom;
  L.nom = nom.kin.get();
  const int n = L.n, m = L.m;
  L.xb.setZero(m), L.xdb.setZero(m), L.eeb.setZero(3), L.Jb.setZero(m, n);
  L.qd.setZero(n), L.dqd.setZero(n), L.gq.setZero(n);
}

// Law 2: the model-based composite on the nominal model: kp, kd (1/s², 1/s), the rotor
// inertias J_m (n), rows m..2m-1 of the ideal model's A (m x n_m) and B (m x p_m), and the
// forward-difference step of J_y-dot q-dot.
void set_model_based(LoopHandle& h, Kinematics nom, double kp, double kd, const Array& jm,
                     const Array& A, const Array& B, double jdot_step) {
  Loop& L = *h.loop;
  if (L.law != 2) throw std::invalid_argument("set_model_based needs config.law = 2");
  if (!(jdot_step > 0.0)) throw std::invalid_argument("jdot_step > 0");
  set_nominal(h, nom);
  L.mb_kp = kp, L.mb_kd = kd, L.jdot_step = jdot_step;
  L.jm = copy_vec(data_of<double>(jm, "rotor_inertia", {L.n}), L.n);
  L.Am = Eigen::Map<const RowMat>(data_of<double>(A, "A", {L.m, L.nm}), L.m, L.nm);
  L.Bm = Eigen::Map<const RowMat>(data_of<double>(B, "B", {L.m, L.pm}), L.m, L.pm);
}

// Law 3: the motor PD with gravity: its gains and the nominal stiffness (n each), and the
// inverse kinematics' tolerance, damping and iterations.
void set_motor_pd(LoopHandle& h, Kinematics nom, const Array& kp, const Array& kd,
                  const Array& stiffness, double ik_tol, double ik_damping, int ik_iter) {
  Loop& L = *h.loop;
  if (L.law != 3) throw std::invalid_argument("set_motor_pd needs config.law = 3");
  if (!(ik_tol > 0.0) || !(ik_damping > 0.0) || ik_iter < 1)
    throw std::invalid_argument("ik_tol > 0, ik_damping > 0 and ik_iter >= 1");
  set_nominal(h, nom);
  const int n = L.n;
  L.pd_kp = copy_vec(data_of<double>(kp, "kp", {n}), n);
  L.pd_kd = copy_vec(data_of<double>(kd, "kd", {n}), n);
  L.pd_k = copy_vec(data_of<double>(stiffness, "stiffness", {n}), n);
  L.ik_tol = ik_tol, L.ik_damping = ik_damping, L.ik_iter = ik_iter;
}

// Law 4: exact feedback linearisation of the reduced model: the error gains k0..k3, the
// nominal stiffness and rotor inertias (n each), the ideal model's A (n_m x n_m) and B
// (n_m x p_m), the five-point difference step of h2 and the control period.
void set_feedback_linearization(LoopHandle& h, Kinematics nom, const Array& gains,
                                const Array& stiffness, const Array& jm, const Array& A,
                                const Array& B, double step, double period) {
  Loop& L = *h.loop;
  if (L.law != 4) throw std::invalid_argument("set_feedback_linearization needs config.law = 4");
  if (!(step > 0.0) || !(period > 0.0)) throw std::invalid_argument("step, period > 0");
  if (L.m != L.n || L.nm != 2 * L.n || L.pm != 2 * L.n)
    throw std::invalid_argument("feedback linearisation needs m = n, n_m = p_m = 2n");
  set_nominal(h, nom);
  const int n = L.n;
  L.fl_gain = copy_vec(data_of<double>(gains, "gains", {4}), 4);
  L.fl_k = copy_vec(data_of<double>(stiffness, "stiffness", {n}), n);
  L.jm = copy_vec(data_of<double>(jm, "rotor_inertia", {n}), n);
  L.FA = Eigen::Map<const RowMat>(data_of<double>(A, "A", {L.nm, L.nm}), L.nm, L.nm);
  L.FB = Eigen::Map<const RowMat>(data_of<double>(B, "B", {L.nm, L.pm}), L.nm, L.pm);
  L.fl_step = step;
  L.fl_rate.reset(n, period);
}

// Law 6: dynamic feedback linearisation of the coupled model (dynamic_feedback.hpp): the
// nominal links, the 2n-body tree (coupling 2, else None) with the links' and rotors'
// coordinates in it, S and S J_m^-1 S^T (coupling 1), J_m and K (n), the error gains k0..k(N-1),
// the chain depth d (N = 2d + 4), the ideal model's A and B, the control period, the
// compensator's start ((N - 4) n, row by row), Newton's tolerance, iteration limit and chord
// length (iterations with a kept Jacobian), whether tau is the flat map's half a period
// ahead (the hold's mean), and for a task-space
// output the frame's joint and placement on the nominal links and beta's series.
void set_dynamic_feedback(LoopHandle& h, Kinematics nom, nb::object coupled, int coupling,
                          const Array& links, const Array& rotors, const Array& S,
                          const Array& Mr, const Array& jm, const Array& stiffness,
                          const Array& gains, int depth, const Array& A, const Array& B,
                          double period, const Array& initial, double tolerance,
                          int max_newton, int chord, bool predict_hold, int frame_joint,
                          const Array& frame_placement,
                          const Array& beta) {
  Loop& L = *h.loop;
  if (L.law != 6) throw std::invalid_argument("set_dynamic_feedback needs config.law = 6");
  if (L.m != L.n || L.nm != 2 * L.n || L.pm != 2 * L.n)
    throw std::invalid_argument("dynamic feedback needs m = n, n_m = p_m = 2n");
  if (coupling < 0 || coupling > 2 || depth < 0 || !(period > 0.0) || !(tolerance > 0.0) ||
      max_newton < 1 || chord < 1)
    throw std::invalid_argument(
        "coupling 0..2, depth >= 0, period, tolerance > 0, max_newton, chord >= 1");
  set_nominal(h, nom);
  const int n = L.n, N = 2 * depth + 4;
  DynamicFeedback& D = L.df;
  D = DynamicFeedback();
  D.n = n, D.depth = depth, D.N = N, D.coupling = coupling;
  D.link = TaylorTree(nom.tree->model, nom.tree->types, nom.tree->axes.data());
  if (coupling == 2) {
    if (coupled.is_none()) throw std::invalid_argument("rotor bodies need their tree");
    auto tree = nb::cast<std::shared_ptr<Tree>>(coupled);
    if (tree->model.nv != 2 * n)
      throw ShapeError("coupled", std::to_string(2 * n) + " coordinates",
                       std::to_string(tree->model.nv));
    D.coupled = TaylorTree(tree->model, tree->types, tree->axes.data());
    const int* li = data_of<int>(links, "links", {n});
    const int* ri = data_of<int>(rotors, "rotors", {n});
    D.li.assign(li, li + n), D.ri.assign(ri, ri + n);
    for (int i = 0; i < n; ++i)
      if (li[i] < 0 || li[i] >= 2 * n || ri[i] < 0 || ri[i] >= 2 * n)
        throw std::invalid_argument("links and rotors index the 2n coordinates");
  }
  D.S = Eigen::Map<const RowMat>(data_of<double>(S, "S", {n, n}), n, n);
  D.Mr = Eigen::Map<const RowMat>(data_of<double>(Mr, "Mr", {n, n}), n, n);
  D.jm = copy_vec(data_of<double>(jm, "rotor_inertia", {n}), n);
  D.K = copy_vec(data_of<double>(stiffness, "stiffness", {n}), n);
  D.gains = copy_vec(data_of<double>(gains, "gains", {N}), N);
  D.A = Eigen::Map<const RowMat>(data_of<double>(A, "A", {L.nm, L.nm}), L.nm, L.nm);
  D.B = Eigen::Map<const RowMat>(data_of<double>(B, "B", {L.nm, L.pm}), L.nm, L.pm);
  D.period = period, D.tol = tolerance, D.max_newton = max_newton, D.chord = chord;
  D.predict_hold = predict_hold;
  D.xi = Eigen::Map<const RowMat>(data_of<double>(initial, "initial", {(N - 4) * n}), N - 4, n);
  D.u.setZero(2 * n), D.have_u = false, D.have_J = false, D.newton = 0;
  D.fact.assign(N + 1, 1.0);
  for (int k = 1; k <= N; ++k) D.fact[k] = D.fact[k - 1] * k;
  D.task = L.out_kind != 0, D.has_rot = L.has_rot, D.rows = L.rows, D.Rref = L.Rref;
  if (D.task) {
    if (frame_joint < 0 || frame_joint >= static_cast<int>(nom.tree->model.njoints))
      throw std::invalid_argument("frame_joint is not a joint of the nominal links");
    const double* P = data_of<double>(frame_placement, "frame_placement", {12});
    Eigen::Matrix3d R;
    R << P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8];
    D.frame_joint = frame_joint, D.frame_offset = pinocchio::SE3(R, Eigen::Vector3d(P[9], P[10], P[11]));
    if (beta.ndim() != 1) throw ShapeError("beta", "(terms,) float64", shape_text(dims(beta)));
    const long nb_ = static_cast<long>(beta.shape(0));
    const double* b = data_of<double>(beta, "beta", {nb_});
    D.beta.assign(b, b + nb_);
    if (D.has_rot && D.beta.empty()) throw std::invalid_argument("a rotation output needs beta");
  }
  L.df_rate.reset(n, period);
}

// Law 5: joint-torque feedback with the passive PD: K_theta, D_theta, the nominal K, beta
// and D_J (n each), the control period, the fixed-point iterations of q-bar and the
// inverse kinematics' tolerance, damping and iterations.
void set_torque_feedback(LoopHandle& h, Kinematics nom, const Array& kp, const Array& kd,
                         const Array& stiffness, const Array& beta, const Array& dj,
                         double period, int iterations, double ik_tol, double ik_damping,
                         int ik_iter, nb::object Kx, nb::object Dx) {
  Loop& L = *h.loop;
  if (L.law != 5) throw std::invalid_argument("set_torque_feedback needs config.law = 5");
  if (L.fixed_plant == nullptr)
    throw std::invalid_argument("joint-torque feedback needs a fixed-base plant");
  if (!(period > 0.0) || iterations < 0 || !(ik_tol > 0.0) || !(ik_damping > 0.0) || ik_iter < 1)
    throw std::invalid_argument("period > 0, iterations >= 0, ik_tol, ik_damping > 0, ik_iter >= 1");
  set_nominal(h, nom);
  const int n = L.n;
  L.tp_kp = copy_vec(data_of<double>(kp, "kp", {n}), n);
  L.tp_kd = copy_vec(data_of<double>(kd, "kd", {n}), n);
  L.tp_k = copy_vec(data_of<double>(stiffness, "stiffness", {n}), n);
  L.tp_beta = copy_vec(data_of<double>(beta, "inertia_scale", {n}), n);
  L.tp_dj = copy_vec(data_of<double>(dj, "torque_damping", {n}), n);
  L.tp_period = period, L.tp_iter = iterations;
  L.tp_prev.setZero(n), L.tp_tj.setZero(n), L.tp_qb.setZero(n);
  L.have_tp_prev = false;
  L.ik_tol = ik_tol, L.ik_damping = ik_damping, L.ik_iter = ik_iter;
  L.tp_impedance = !Kx.is_none();
  if (L.tp_impedance != !Dx.is_none())
    throw std::invalid_argument("the impedance needs both stiffness_x and damping_x");
  if (L.tp_impedance) {
    const int m = L.m;
    if (m != n) throw std::invalid_argument("the impedance needs a square output (m = n)");
    L.tp_Kx = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(Kx), "stiffness_x", {m, m}), m, m);
    L.tp_Dx = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(Dx), "damping_x", {m, m}), m, m);
    L.tp_G.setZero(n, n), L.tp_P.setZero(n, n), L.tp_Jb.setZero(m, n);
  }
}

// The integral-manifold correction of law 0 or 1 (CorrectedComposite): the nominal
// stiffness k and rotor inertias J_m (n each), the ideal model's A (n_m x n_m), B
// (n_m x p_m) and C (m x n_m), the differences' step, the control period and the
// correction's log (at least calls x n), filled in place; with law 0 its Gamma_I and sigma
// (m x blocks, compact), by which K_I moves along the differences.
void set_manifold_correction(LoopHandle& h, Kinematics nom, const Array& stiffness,
                             const Array& jm, const Array& A, const Array& B, const Array& C,
                             double step, double period, const Out& log, nb::object gamma_i,
                             nb::object sigma) {
  Loop& L = *h.loop;
  if (L.law != 0 && L.law != 1)
    throw std::invalid_argument("the manifold correction is the composite laws' (law 0 or 1)");
  if (!(step > 0.0) || !(period > 0.0)) throw std::invalid_argument("step, period > 0");
  if (L.pm % 2 != 0) throw std::invalid_argument("the command [x_rd; x_rd'] needs an even p_m");
  set_nominal(h, nom);
  const int n = L.n, m = L.m;
  L.mc_k = copy_vec(data_of<double>(stiffness, "stiffness", {n}), n);
  L.mc_jm = copy_vec(data_of<double>(jm, "rotor_inertia", {n}), n);
  L.mc_A = Eigen::Map<const RowMat>(data_of<double>(A, "A", {L.nm, L.nm}), L.nm, L.nm);
  L.mc_B = Eigen::Map<const RowMat>(data_of<double>(B, "B", {L.nm, L.pm}), L.nm, L.pm);
  L.mc_C = Eigen::Map<const RowMat>(data_of<double>(C, "C", {m, L.nm}), m, L.nm);
  if (log.ndim() != 2 || static_cast<long>(log.shape(1)) != n)
    throw ShapeError("log", "(rows, " + std::to_string(n) + ") float64", shape_text(dims(log)));
  L.mc_rows = static_cast<long>(log.shape(0));
  L.MCLOG = h.out(log, "log", {L.mc_rows, n});
  L.mc_step = step;
  L.mc_rate.reset(L.pm / 2, period);
  L.mc_x.setZero(m), L.mc_xd.setZero(m), L.mc_ee.setZero(3), L.mc_e.setZero(m);
  L.mc_u.setZero(m), L.mc_ut.setZero(m), L.mc_tau.setZero(n), L.mc_J.setZero(m, n);
  L.mc_r.setZero(m + L.nm + L.pm);
  if (L.law == 0) {  // the integral gain moves by its own law along the differences
    if (gamma_i.is_none() || sigma.is_none())
      throw std::invalid_argument("the adaptive law's correction needs gamma_i and sigma");
    const int b = L.blocks;
    L.mc_gi = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(gamma_i), "gamma_i", {m, b}), m, b);
    L.mc_sg = Eigen::Map<const RowMat>(data_of<double>(nb::cast<Array>(sigma), "sigma", {m, b}), m, b);
  }
  L.mc_on = true;
}

// An observer in front of the law (loop.hpp observe): kind 1 (the linearised predictor,
// with Ad and Bd), 2 (the model's flow: `flow`, its plant over one control period) or 3
// (backward differences, of the link and/or the motor side); the sensors read (codes 0
// motor, 1 link, 2 torque, in order) with C (rows x 4n), the gain L (4n x rows), z0 and
// tau0 of the linearisation, the first prediction, the control period, whether it hands its
// estimates on, whether the law gets the model's tau_J of them, and the logs it fills in
// place (estimates: calls x 4n, or x 2n for the differences; the model torque: calls x n).
void set_observer(LoopHandle& h, int kind, const Array& codes, const Array& C, const Array& gain,
                  const Array& Ad, const Array& Bd, const Array& z0, const Array& tau0,
                  const Array& prior, double period, bool hand_on, bool diff_link,
                  bool diff_motor, bool model_torque, nb::object flow, const Out& log,
                  nb::object torque_log) {
  Loop& L = *h.loop;
  const int n = L.n, n4 = 4 * n;
  if (kind < 1 || kind > 3) throw std::invalid_argument("observer kind 1..3");
  if (L.fixed_plant == nullptr || L.ns != n4)
    throw std::invalid_argument("observers run compiled on a fixed base without internal states");
  if (!(period > 0.0)) throw std::invalid_argument("period > 0");
  L.obs_kind = kind, L.obs_period = period, L.obs_hand = hand_on;
  L.diff_link = diff_link, L.diff_motor = diff_motor, L.obs_model_torque = model_torque;
  if (codes.ndim() != 1) throw ShapeError("codes", "(sensors,) int32", shape_text(dims(codes)));
  const long ns = static_cast<long>(codes.shape(0));
  const int* cp = data_of<int>(codes, "codes", {ns});
  L.obs_codes.assign(cp, cp + ns);
  L.obs_link = L.obs_motor = false;
  for (int c : L.obs_codes) {
    if (c < 0 || c > 2) throw std::invalid_argument("sensor codes are 0 (motor), 1 (link), 2 (torque)");
    L.obs_link = L.obs_link || c == 1, L.obs_motor = L.obs_motor || c == 0;
  }
  const long rows = ns * n, width = kind == 3 ? 2 * n : n4;
  if (kind != 3) {
    if (ns < 1) throw std::invalid_argument("a state observer reads at least one sensor");
    L.obs_C = Eigen::Map<const RowMat>(data_of<double>(C, "C", {rows, n4}), rows, n4);
    L.obs_L = Eigen::Map<const RowMat>(data_of<double>(gain, "gain", {n4, rows}), n4, rows);
    L.obs_Ad = Eigen::Map<const RowMat>(data_of<double>(Ad, "Ad", {n4, n4}), n4, n4);
    L.obs_Bd = Eigen::Map<const RowMat>(data_of<double>(Bd, "Bd", {n4, n}), n4, n);
    L.obs_z0 = copy_vec(data_of<double>(z0, "z0", {n4}), n4);
    L.obs_tau0 = copy_vec(data_of<double>(tau0, "tau0", {n}), n);
    L.obs_prior = copy_vec(data_of<double>(prior, "prior", {n4}), n4);
    L.obs_est = L.obs_prior, L.obs_y.setZero(rows);
  }
  if (kind == 2) {
    if (flow.is_none()) throw std::invalid_argument("the model's flow needs its plant");
    PlantHandle& ph = nb::cast<PlantHandle&>(flow);
    if (ph.n != n || ph.stepper->state_size() != n4)
      throw std::invalid_argument("the flow's plant has the loop's n and no internal states");
    h.keep.push_back(flow);
    L.obs_flow = ph.stepper.get();
  }
  if (log.ndim() != 2 || static_cast<long>(log.shape(1)) != width)
    throw ShapeError("log", "(rows, " + std::to_string(width) + ") float64", shape_text(dims(log)));
  L.obs_rows = static_cast<long>(log.shape(0));
  L.OBSLOG = h.out(log, "log", {L.obs_rows, width});
  L.mt_rows = 0, L.MTLOG = nullptr;
  if (model_torque) {
    if (torque_log.is_none()) throw std::invalid_argument("the model torque needs its log");
    const Out tl = nb::cast<Out>(torque_log);
    if (tl.ndim() != 2 || static_cast<long>(tl.shape(1)) != n)
      throw ShapeError("torque_log", "(rows, " + std::to_string(n) + ") float64", shape_text(dims(tl)));
    L.mt_rows = static_cast<long>(tl.shape(0));
    L.MTLOG = h.out(tl, "torque_log", {L.mt_rows, n});
  }
  L.obs_last_q.setZero(n), L.obs_last_qm.setZero(n), L.obs_have_last = false;
  L.obs_tj.setZero(n), L.obs_hz.setZero(n4);
  L.hq.setZero(n), L.hqm.setZero(n), L.hdq.setZero(n), L.hdqm.setZero(n);
  L.x_true.setZero(L.m), L.xdot_true.setZero(L.m), L.ee_true.setZero(3);
  L.obs_calls = 0;
}

// The momentum residual (MomentumObserver) on `model`'s M, C and g: K_O (n), the control
// period, whether it runs before the state observer (on the sensors) or after it (on the
// estimates), and its log (calls x n), filled in place.
void set_momentum(LoopHandle& h, Kinematics model, const Array& gain, double period, bool first,
                  const Out& log) {
  Loop& L = *h.loop;
  const int n = L.n;
  if (L.fixed_plant == nullptr || L.ns != 4 * n)
    throw std::invalid_argument("observers run compiled on a fixed base without internal states");
  if (model.tree->model.nv != n)
    throw ShapeError("model", std::to_string(n) + " joints",
                     std::to_string(model.tree->model.nv) + " joints");
  if (!(period > 0.0)) throw std::invalid_argument("period > 0");
  h.momentum = model;
  L.mo_kin = model.kin.get();
  L.mo_gain = copy_vec(data_of<double>(gain, "gain", {n}), n);
  L.mo_period = period, L.mo_first = first;
  if (log.ndim() != 2 || static_cast<long>(log.shape(1)) != n)
    throw ShapeError("log", "(rows, " + std::to_string(n) + ") float64", shape_text(dims(log)));
  L.mo_rows = static_cast<long>(log.shape(0));
  L.MOLOG = h.out(log, "log", {L.mo_rows, n});
  L.mo_p0.setZero(n), L.mo_int.setZero(n), L.mo_beta.setZero(n), L.mo_r.setZero(n);
  L.mo_tj.setZero(n);
  L.hq.setZero(n), L.hqm.setZero(n), L.hdq.setZero(n), L.hdqm.setZero(n);
  L.x_true.setZero(L.m), L.xdot_true.setZero(L.m), L.ee_true.setZero(3);
  L.mo_calls = 0, L.mo_on = true;
}

// The off-nominal events on the measurement and the actuator (events.hpp), on a fixed base:
// the noise rows (rows x 4n, drawn in Python) with each MeasurementNoise's first control
// call and first row (int32, events), the EncoderQuantization times and resolutions, the
// gear ratio (n), the MeasurementDelay and ComputationDelay times and delays (calls, int32)
// and the TorqueSaturation times with their limits (events x n).
void set_events(LoopHandle& h, const Array& noise, const Array& noise_start,
                const Array& noise_row, const Array& quant_time, const Array& quant_resolution,
                const Array& gear_ratio, const Array& reading_delay_time,
                const Array& reading_delay, const Array& torque_delay_time,
                const Array& torque_delay, const Array& saturation_time,
                const Array& saturation_limit) {
  Loop& L = *h.loop;
  const int n = L.n;
  if (L.floating != nullptr) throw std::invalid_argument("events run compiled on a fixed base");
  if (noise.ndim() != 2 || noise_start.ndim() != 1 || quant_time.ndim() != 1 ||
      reading_delay_time.ndim() != 1 || torque_delay_time.ndim() != 1 ||
      saturation_time.ndim() != 1)
    throw std::invalid_argument("set_events: noise is (rows, 4n), the times are 1-D");
  const long rows = static_cast<long>(noise.shape(0)), ne = static_cast<long>(noise_start.shape(0));
  const long nq = static_cast<long>(quant_time.shape(0));
  const long nr = static_cast<long>(reading_delay_time.shape(0));
  const long nt = static_cast<long>(torque_delay_time.shape(0));
  const long ns = static_cast<long>(saturation_time.shape(0));
  LoopEvents& E = L.ev;
  E = LoopEvents();
  E.n = n;
  E.rows_ = h.in(noise, "noise", {rows, 4 * n});
  const int* start = data_of<int>(noise_start, "noise_start", {ne});
  const int* row = data_of<int>(noise_row, "noise_row", {ne});
  const long calls = (L.N + L.hold - 1) / L.hold;
  for (long i = 0; i < ne; ++i) {
    if (start[i] < 0 || row[i] < 0 || row[i] + std::max(0L, calls - start[i]) > rows)
      throw std::invalid_argument("noise event " + std::to_string(i) +
                                  ": its rows run past the noise array");
    E.noise.push_back({start[i], row[i]});
  }
  const double* qt = data_of<double>(quant_time, "quant_time", {nq});
  const double* qr = data_of<double>(quant_resolution, "quant_resolution", {nq});
  for (long i = 0; i < nq; ++i) {
    if (!(qr[i] > 0.0)) throw std::invalid_argument("quant_resolution > 0");
    E.quant.push_back({qt[i], qr[i]});
  }
  E.ratio = copy_vec(data_of<double>(gear_ratio, "gear_ratio", {n}), n);
  const double* rt = data_of<double>(reading_delay_time, "reading_delay_time", {nr});
  const int* rd = data_of<int>(reading_delay, "reading_delay", {nr});
  for (long i = 0; i < nr; ++i) {
    if (rd[i] < 1) throw std::invalid_argument("reading_delay >= 1");
    E.reading_delay.push_back({rt[i], static_cast<double>(rd[i])});
  }
  const double* tt = data_of<double>(torque_delay_time, "torque_delay_time", {nt});
  const int* td = data_of<int>(torque_delay, "torque_delay", {nt});
  for (long i = 0; i < nt; ++i) {
    if (td[i] < 1) throw std::invalid_argument("torque_delay >= 1");
    E.torque_delay.push_back({tt[i], static_cast<double>(td[i])});
  }
  const double* st = data_of<double>(saturation_time, "saturation_time", {ns});
  const double* sl = data_of<double>(saturation_limit, "saturation_limit", {ns, n});
  for (long i = 0; i < ns; ++i) {
    E.sat_time.push_back(st[i]);
    E.sat_limit.push_back(copy_vec(sl + i * n, n));
  }
  E.measures = ne > 0 || nq > 0 || nr > 0;
  L.zm.setZero(4 * n);
  L.ev_on = true;
}

// The plant from the next sample on (a plant event: a payload, a stiffness change): the
// same arm's joints and state, on a fixed base. The output's kinematics and the gravity
// compensation stay the loop's (a payload changes neither the frames nor the law's model).
void set_plant(LoopHandle& h, PlantHandle plant) {
  Loop& L = *h.loop;
  if (L.floating != nullptr || plant.fixed == nullptr)
    throw std::invalid_argument("plant events run compiled on a fixed base");
  if (plant.n != L.n || plant.stepper->state_size() != L.ns)
    throw ShapeError("plant", std::to_string(L.n) + " joints, state " + std::to_string(L.ns),
                     std::to_string(plant.n) + " joints, state " +
                         std::to_string(plant.stepper->state_size()));
  h.plant = plant;
  L.plant = plant.stepper.get();
  L.fixed_plant = plant.fixed;
}

void set_transform(LoopHandle& h, const Array& T) {
  Loop& L = *h.loop;
  if (L.law != 0) throw std::invalid_argument("the output transform is the adaptive law's");
  L.T = Eigen::Map<const RowMat>(data_of<double>(T, "T", {L.m, L.m}), L.m, L.m);
  L.et.setZero(L.m), L.ut.setZero(L.m);
  L.has_T = true;
}

// 0: reached k_end; 1: diverged; 2: the law failed (error says why).
int advance(LoopHandle& h, int k_end) {
  Loop& L = *h.loop;
  if (k_end < L.k || k_end > L.N)
    throw std::invalid_argument("advance to a sample between the current one and samples");
  if (L.law == 0 && L.KELOG == nullptr) throw std::invalid_argument("set_adaptive first");
  if (L.law >= 2 && L.nom == nullptr)
    throw std::invalid_argument("set_model_based / set_motor_pd / set_feedback_linearization first");
  nb::gil_scoped_release release;
  return L.advance(k_end);
}

// J_y at logged states Z (K x state size): the link angles of each row, and on a free base
// its base pose and rotor angles (J*); the loop's own state is left as it was.
Out state_jacobians(LoopHandle& h, const Array& Z) {
  Loop& L = *h.loop;
  if (Z.ndim() != 2)
    throw ShapeError("Z", "(K, " + std::to_string(L.ns) + ")", shape_text(dims(Z)));
  const long K = static_cast<long>(Z.shape(0));
  const double* z0 = data_of<double>(Z, "Z", {K, L.ns});
  Out J = new_array({static_cast<size_t>(K), static_cast<size_t>(L.m), static_cast<size_t>(L.n)});
  double* Jp = static_cast<double*>(J.data());
  const Vec keep = L.z;
  Vec q(L.n), zero = Vec::Zero(L.n);
  for (long k = 0; k < K; ++k) {
    L.z = Eigen::Map<const Vec>(z0 + k * L.ns, L.ns);
    q = L.z.head(L.n);
    L.output(q, zero, false);
    Eigen::Map<RowMat>(Jp + k * L.m * L.n, L.m, L.n) = L.J;
  }
  L.z = keep;
  return J;
}

nb::dict state(LoopHandle& h) {
  Loop& L = *h.loop;
  nb::dict d;
  d["k"] = L.k, d["calls"] = L.calls, d["div_samples"] = L.div_samples;
  d["div_kind"] = L.div_kind, d["div_index"] = L.div_index;
  d["div_time"] = L.div_time, d["div_value"] = L.div_value;
  if (L.law == 0) {
    Out KI = new_array({static_cast<size_t>(L.m), static_cast<size_t>(L.blocks)});
    Out er = new_array({static_cast<size_t>(L.m), static_cast<size_t>(L.blocks)});
    Eigen::Map<RowMat>(static_cast<double*>(KI.data()), L.m, L.blocks) = L.KI;
    Eigen::Map<RowMat>(static_cast<double*>(er.data()), L.m, L.blocks) = L.er_prev;
    d["K_I"] = KI;
    d["er_prev"] = L.have_prev ? nb::cast(er) : nb::none();
  } else if (L.law == 3) {  // the inverse kinematics' warm start, for the controller
    Out qd = new_array({static_cast<size_t>(L.n)});
    Eigen::Map<Vec>(static_cast<double*>(qd.data()), L.n) = L.qd;
    d["q_d"] = L.have_qd ? nb::cast(qd) : nb::none();
  } else if (L.law == 5) {  // the inverse kinematics' warm start and the last reading
    Out qd = new_array({static_cast<size_t>(L.n)});
    Out tj = new_array({static_cast<size_t>(L.n)});
    Eigen::Map<Vec>(static_cast<double*>(qd.data()), L.n) = L.qd;
    Eigen::Map<Vec>(static_cast<double*>(tj.data()), L.n) = L.tp_prev;
    d["q_d"] = L.have_qd ? nb::cast(qd) : nb::none();
    d["torque_reading"] = L.have_tp_prev ? nb::cast(tj) : nb::none();
  } else if (L.law == 6) {  // the command rate, the compensator, the next guess, Newton's count
    Out last = new_array({static_cast<size_t>(L.n)});
    Eigen::Map<Vec>(static_cast<double*>(last.data()), L.n) = L.df_rate.last;
    d["command_rate"] = L.df_rate.have ? nb::cast(last) : nb::none();
    const DynamicFeedback& D = L.df;
    Out xi = new_array({static_cast<size_t>(D.N - 4), static_cast<size_t>(L.n)});
    Eigen::Map<RowMat>(static_cast<double*>(xi.data()), D.N - 4, L.n) = D.xi;
    Out u = new_array({static_cast<size_t>(2 * L.n)});
    Eigen::Map<Vec>(static_cast<double*>(u.data()), 2 * L.n) = D.u;
    d["compensator"] = xi;
    d["guess"] = D.have_u ? nb::cast(u) : nb::none();
    Out jac = new_array({static_cast<size_t>(2 * L.n), static_cast<size_t>(2 * L.n)});
    if (D.have_J) Eigen::Map<RowMat>(static_cast<double*>(jac.data()), 2 * L.n, 2 * L.n) = D.Jac;
    d["jacobian"] = D.have_J ? nb::cast(jac) : nb::none();
    d["newton_iterations"] = D.newton;
  } else if (L.law == 4) {  // the last commanded rate, for the command's acceleration
    Out last = new_array({static_cast<size_t>(L.n)});
    Eigen::Map<Vec>(static_cast<double*>(last.data()), L.n) = L.fl_rate.last;
    d["command_rate"] = L.fl_rate.have ? nb::cast(last) : nb::none();
  }
  if (L.obs_kind != 0) {  // the observer's counters and last estimate, prediction, angles
    d["observer_calls"] = L.obs_calls;
    if (L.obs_kind == 3) {
      Out lq = new_array({static_cast<size_t>(L.n)}), lqm = new_array({static_cast<size_t>(L.n)});
      Eigen::Map<Vec>(static_cast<double*>(lq.data()), L.n) = L.obs_last_q;
      Eigen::Map<Vec>(static_cast<double*>(lqm.data()), L.n) = L.obs_last_qm;
      d["observer_last"] = L.obs_have_last ? nb::cast(nb::make_tuple(lq, lqm)) : nb::none();
    } else {
      Out est = new_array({static_cast<size_t>(4 * L.n)});
      Out prior = new_array({static_cast<size_t>(4 * L.n)});
      Eigen::Map<Vec>(static_cast<double*>(est.data()), 4 * L.n) = L.obs_est;
      Eigen::Map<Vec>(static_cast<double*>(prior.data()), 4 * L.n) = L.obs_prior;
      d["observer_estimate"] = est, d["observer_prior"] = prior;
    }
  }
  if (L.mo_on) {  // the momentum residual's counter, p(0), integral, last beta and r
    d["momentum_calls"] = L.mo_calls;
    const Vec* parts[4] = {&L.mo_p0, &L.mo_int, &L.mo_beta, &L.mo_r};
    const char* names[4] = {"momentum_p0", "momentum_integral", "momentum_beta", "momentum_r"};
    for (int i = 0; i < 4; ++i) {
      Out v = new_array({static_cast<size_t>(L.n)});
      Eigen::Map<Vec>(static_cast<double*>(v.data()), L.n) = *parts[i];
      d[names[i]] = v;
    }
  }
  if (L.mc_on) {  // the correction's last commanded rate
    Out last = new_array({static_cast<size_t>(L.pm / 2)});
    Eigen::Map<Vec>(static_cast<double*>(last.data()), L.pm / 2) = L.mc_rate.last;
    d["manifold_rate"] = L.mc_rate.have ? nb::cast(last) : nb::none();
  }
  return d;
}

std::tuple<Out, Out> ideal_states(const Array& Phi, const Array& Gamma, const Array& C,
                                      const Array& x0, const Array& U) {
  if (Phi.ndim() != 2 || Gamma.ndim() != 2 || C.ndim() != 2 || U.ndim() != 2)
    throw ShapeError("Phi, Gamma, C, U", "2-D arrays", "another rank");
  const long nm = static_cast<long>(Phi.shape(0)), pm = static_cast<long>(Gamma.shape(1));
  const long m = static_cast<long>(C.shape(0)), N = static_cast<long>(U.shape(0));
  const Eigen::Map<const RowMat> P(data_of<double>(Phi, "Phi", {nm, nm}), nm, nm);
  const Eigen::Map<const RowMat> G(data_of<double>(Gamma, "Gamma", {nm, pm}), nm, pm);
  const Eigen::Map<const RowMat> Cm(data_of<double>(C, "C", {m, nm}), m, nm);
  const double* Up = data_of<double>(U, "U", {N, pm});
  Vec x = Eigen::Map<const Vec>(data_of<double>(x0, "x0", {nm}), nm), nx(nm);
  Out XM = new_array({static_cast<size_t>(N), static_cast<size_t>(nm)});
  Out YM = new_array({static_cast<size_t>(N), static_cast<size_t>(m)});
  double *X = static_cast<double*>(XM.data()), *Y = static_cast<double*>(YM.data());
  for (long k = 0; k < N; ++k) {
    Eigen::Map<Vec>(X + k * nm, nm) = x;
    matvec(Cm, x.data(), Y + k * m);
    const double* uk = Up + k * pm;
    for (long i = 0; i < nm; ++i) {
      double s = 0.0;
      for (long j = 0; j < nm; ++j) s += P(i, j) * x[j];
      for (long j = 0; j < pm; ++j) s += G(i, j) * uk[j];
      nx[i] = s;
    }
    x.swap(nx);
  }
  return {XM, YM};
}

Out plant_vector(PlantHandle& p, const Array& z, const Array& tau, int count, bool accel) {
  const int n = p.n, ns = p.stepper->state_size();
  const double* zp = data_of<double>(z, "z", {ns});
  const double* tp = data_of<double>(tau, "tau", {n});
  if (accel) {
    if (p.fixed == nullptr) throw std::invalid_argument("accelerations of a fixed-base plant only");
    Out out = new_array({static_cast<size_t>(ns - 2 * n)});  // [q''; q_m''; w']
    p.fixed->acc(zp, tp, static_cast<double*>(out.data()));
    return out;
  }
  Out out = new_array({static_cast<size_t>(ns)});
  std::vector<double> a(zp, zp + ns), b(ns);
  {
    nb::gil_scoped_release release;
    for (int i = 0; i < count; ++i) {
      p.stepper->step(a.data(), tp, b.data());
      a.swap(b);
    }
  }
  std::copy(a.begin(), a.end(), static_cast<double*>(out.data()));
  return out;
}

}  // namespace

NB_MODULE(_core, mod) {
  mod.doc() = "fjmanip's compiled core: the plant stepper and the closed loop (typed bindings)";
  mod.attr("ABI") = kAbi;
  mod.def("stiffness_forms", [] { return forms_list(kSpringForms); },
          "(name, parameter rows) of each compiled stiffness model, in the order of its code");
  mod.def("friction_forms", [] { return forms_list(kFrictionForms); },
          "(name, parameter rows) of each compiled friction model, in the order of its code");
  mod.def("stateful_forms", [] { return forms_list(kStatefulForms); },
          "(name, parameter rows) of each compiled stateful element, in the order of its code");

  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const ShapeError& e) {
      nb::object cls = nb::module_::import_("fjmanip.errors").attr("DimensionError");
      nb::object exc = cls(e.name, e.expected, e.actual);
      PyErr_SetObject(cls.ptr(), exc.ptr());
    }
  });

  nb::class_<Tree>(mod, "Tree", "A Pinocchio model rebuilt from the arm's arrays.")
      .def_prop_ro("nv", [](const Tree& t) { return t.model.nv; });
  mod.def("tree", &make_tree, nb::arg("parents"), nb::arg("types"), nb::arg("axes"),
          nb::arg("placements"), nb::arg("inertias"), nb::arg("gravity"),
          "Joints 1..nj: parent index and type code (int32, nj), axis (nj x 3), placement "
          "(rotation row-major 9, translation 3: nj x 12), inertia (mass, lever 3, rotational "
          "inertia row-major 9: nj x 13), gravity (3).");

  nb::class_<Kinematics>(mod, "Kinematics", "A tree with the output's frame.");
  mod.def("kinematics", &make_kinematics, nb::arg("tree"), nb::arg("frame_parent"),
          nb::arg("frame_placement"));

  nb::class_<PlantHandle>(mod, "Plant", "The flexible-joint plant and its RK4 step (plant.hpp).")
      .def_prop_ro("n", [](const PlantHandle& p) { return p.n; })
      .def_prop_ro("state_size", [](const PlantHandle& p) { return p.stepper->state_size(); })
      .def("step", [](PlantHandle& p, const Array& z, const Array& tau) {
             return plant_vector(p, z, tau, 1, false);
           }, nb::arg("z"), nb::arg("tau"), "One period with tau held: new z (4n).")
      .def("step_many", [](PlantHandle& p, const Array& z, const Array& tau, int count) {
             if (count < 0) throw std::invalid_argument("count >= 0");
             return plant_vector(p, z, tau, count, false);
           }, nb::arg("z"), nb::arg("tau"), nb::arg("count"))
      .def("accelerations", [](PlantHandle& p, const Array& z, const Array& tau) {
             return plant_vector(p, z, tau, 0, true);
           }, nb::arg("z"), nb::arg("tau"), "[q''; q_m''] (2n), then the internal rates, at z.");
  mod.def("plant", &make_plant, nb::arg("tree"), nb::arg("n"), nb::arg("coupling"),
          nb::arg("link_index"), nb::arg("rotor_index"), nb::arg("S"), nb::arg("inv_jm"),
          nb::arg("stiffness_kind"), nb::arg("stiffness"), nb::arg("friction_kind"),
          nb::arg("friction"), nb::arg("damping"), nb::arg("backlash"),
          nb::arg("motor_friction_kind"), nb::arg("motor_friction"), nb::arg("internal_codes"),
          nb::arg("internal"), nb::arg("h"), nb::arg("substeps"));
  mod.def("floating_plant", &make_floating_plant, nb::arg("tree"), nb::arg("n"),
          nb::arg("rotor_bodies"), nb::arg("link_q"), nb::arg("link_v"), nb::arg("rotor_q"),
          nb::arg("rotor_v"), nb::arg("inv_jm"), nb::arg("stiffness_kind"), nb::arg("stiffness"),
          nb::arg("friction_kind"), nb::arg("friction"), nb::arg("damping"),
          nb::arg("backlash"), nb::arg("motor_friction_kind"), nb::arg("motor_friction"),
          nb::arg("internal_codes"), nb::arg("internal"), nb::arg("h"), nb::arg("substeps"),
          "The free-floating plant (floating.hpp), stepped by RKMK4 on the free-flyer tree.");

  nb::class_<LoopConfig>(mod, "LoopConfig", "The closed loop's sizes and switches, by name.")
      .def(nb::init<>())
      .def_rw("n", &LoopConfig::n)
      .def_rw("m", &LoopConfig::m)
      .def_rw("n_m", &LoopConfig::n_m)
      .def_rw("p_m", &LoopConfig::p_m)
      .def_rw("samples", &LoopConfig::samples)
      .def_rw("hold", &LoopConfig::hold)
      .def_rw("log_every", &LoopConfig::log_every)
      .def_rw("law_log_every", &LoopConfig::law_log_every)
      .def_rw("task_space", &LoopConfig::task_space)
      .def_rw("motor_side", &LoopConfig::motor_side)
      .def_rw("gravity", &LoopConfig::gravity)
      .def_rw("has_rotation", &LoopConfig::has_rotation)
      .def_rw("law", &LoopConfig::law)
      .def_rw("blocks", &LoopConfig::blocks)
      .def_rw("dt", &LoopConfig::dt)
      .def_rw("alpha", &LoopConfig::alpha)
      .def_rw("divergence_limit", &LoopConfig::divergence_limit);

  nb::class_<LoopHandle>(mod, "Loop", "The closed loop (loop.hpp), advanced in chunks.")
      .def("set_adaptive", &set_adaptive, nb::arg("gamma_p"), nb::arg("lead"), nb::arg("gain"),
           nb::arg("K_e_log"), nb::arg("K_x_log").none(), nb::arg("K_u_log").none(),
           nb::arg("u_log"))
      .def("set_fixed", &set_fixed, nb::arg("K_e"), nb::arg("K_x").none(), nb::arg("K_u").none())
      .def("set_model_based", &set_model_based, nb::arg("nominal"), nb::arg("kp"), nb::arg("kd"),
           nb::arg("rotor_inertia"), nb::arg("A"), nb::arg("B"), nb::arg("jdot_step"))
      .def("set_motor_pd", &set_motor_pd, nb::arg("nominal"), nb::arg("kp"), nb::arg("kd"),
           nb::arg("stiffness"), nb::arg("ik_tol"), nb::arg("ik_damping"), nb::arg("ik_iter"))
      .def("set_feedback_linearization", &set_feedback_linearization, nb::arg("nominal"),
           nb::arg("gains"), nb::arg("stiffness"), nb::arg("rotor_inertia"), nb::arg("A"),
           nb::arg("B"), nb::arg("step"), nb::arg("period"))
      .def("set_dynamic_feedback", &set_dynamic_feedback, nb::arg("nominal"),
           nb::arg("coupled").none(), nb::arg("coupling"), nb::arg("links"), nb::arg("rotors"),
           nb::arg("S"), nb::arg("Mr"), nb::arg("rotor_inertia"), nb::arg("stiffness"),
           nb::arg("gains"), nb::arg("depth"), nb::arg("A"), nb::arg("B"), nb::arg("period"),
           nb::arg("initial"), nb::arg("tolerance"), nb::arg("max_newton"), nb::arg("chord"),
           nb::arg("predict_hold"),
           nb::arg("frame_joint"), nb::arg("frame_placement"), nb::arg("beta"))
      .def("set_torque_feedback", &set_torque_feedback, nb::arg("nominal"), nb::arg("kp"),
           nb::arg("kd"), nb::arg("stiffness"), nb::arg("inertia_scale"),
           nb::arg("torque_damping"), nb::arg("period"), nb::arg("iterations"),
           nb::arg("ik_tol"), nb::arg("ik_damping"), nb::arg("ik_iter"),
           nb::arg("stiffness_x").none(), nb::arg("damping_x").none())
      .def("set_manifold_correction", &set_manifold_correction, nb::arg("nominal"),
           nb::arg("stiffness"), nb::arg("rotor_inertia"), nb::arg("A"), nb::arg("B"),
           nb::arg("C"), nb::arg("step"), nb::arg("period"), nb::arg("log"),
           nb::arg("gamma_i").none(), nb::arg("sigma").none())
      .def("set_transform", &set_transform, nb::arg("T"))
      .def("set_momentum", &set_momentum, nb::arg("model"), nb::arg("gain"), nb::arg("period"),
           nb::arg("first"), nb::arg("log"))
      .def("set_observer", &set_observer, nb::arg("kind"), nb::arg("codes"), nb::arg("C"),
           nb::arg("gain"), nb::arg("Ad"), nb::arg("Bd"), nb::arg("z0"), nb::arg("tau0"),
           nb::arg("prior"), nb::arg("period"), nb::arg("hand_on"), nb::arg("diff_link"),
           nb::arg("diff_motor"), nb::arg("model_torque"), nb::arg("flow").none(),
           nb::arg("log"), nb::arg("torque_log").none())
      .def("set_events", &set_events, nb::arg("noise"), nb::arg("noise_start"),
           nb::arg("noise_row"), nb::arg("quant_time"), nb::arg("quant_resolution"),
           nb::arg("gear_ratio"), nb::arg("reading_delay_time"), nb::arg("reading_delay"),
           nb::arg("torque_delay_time"), nb::arg("torque_delay"), nb::arg("saturation_time"),
           nb::arg("saturation_limit"))
      .def("set_plant", &set_plant, nb::arg("plant"),
           "The plant from the next sample on (a plant event), same joints and state size.")
      .def("advance", &advance, nb::arg("k_end"),
           "Run to sample k_end (exclusive), the GIL released: 0 reached, 1 diverged, 2 the "
           "law failed (see error).")
      .def("state_jacobians", &state_jacobians, nb::arg("Z"),
           "J_y (K x m x n) at states Z (K x state size): J* at each row's base pose.")
      .def("state", &state, "Counters, the divergence's time, kind and value, the law's state.")
      .def_prop_ro("error", [](const LoopHandle& h) { return h.loop->ctrl_error; });
  mod.def("loop", &make_loop, nb::arg("plant"), nb::arg("kinematics"), nb::arg("config"),
          nb::arg("rows"), nb::arg("reference_rotation"), nb::arg("kv"), nb::arg("z0"),
          nb::arg("u_m"), nb::arg("x_m"), nb::arg("y_m"), nb::arg("z_log"), nb::arg("tau_log"),
          nb::arg("x_log"), nb::arg("xdot_log"), nb::arg("ee_log"));

  mod.def("ideal_states", &ideal_states, nb::arg("Phi"), nb::arg("Gamma"), nb::arg("C"),
          nb::arg("x0"), nb::arg("U"),
          "x_m[k+1] = Phi x_m[k] + Gamma u_m[k] from x0 over the rows of U, and y_m = C x_m.");
}
