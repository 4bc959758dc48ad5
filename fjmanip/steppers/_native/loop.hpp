// The whole closed loop of fjmanip in compiled code (optional; see fjmanip/loop/compiled.py).
// Header of the module: the bindings (module.cpp) construct a Loop from typed, shape-checked
// arrays and call advance() with the GIL released.
//
// Sample by sample, as fjmanip.loop.engine.PythonEngine: the output (joint space, or task
// space x, y, z and the SO(3) log rx, ry, rz with its exact rate, through Pinocchio's frame
// kinematics on the link model), the composite law (19)-(24) with the decentralised
// adaptive gain (41)-(44), (52) integrated by Tustin's rule (or constant gains), optional
// gravity compensation g(q), the precomputed ideal-model sequence, the RK4 plant step of
// plant.hpp, logging into the caller's preallocated arrays and the divergence check. It
// runs in chunks (advance to a sample index) so Python can report progress between them;
// the bindings release the GIL during each chunk, so loops run in parallel on threads.

#pragma once

#include "algorithms.hpp"
#include "dynamic_feedback.hpp"
#include "events.hpp"
#include "floating.hpp"
#include "plant.hpp"

#include <pinocchio/spatial.hpp>

#include <algorithm>
#include <limits>

namespace fjm {

using Mat = Eigen::MatrixXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Kin {
  pinocchio::Model model;
  pinocchio::Data data;
  pinocchio::FrameIndex fid = 0;
};

// The five-point central-difference weights of the first to the third derivative at
// s = -2h .. 2h (fjmanip/controllers/differences.py FIVE_POINT).
constexpr double kD1[5] = {1.0 / 12.0, -8.0 / 12.0, 0.0 / 12.0, 8.0 / 12.0, -1.0 / 12.0};
constexpr double kD2[5] = {-1.0 / 12.0, 16.0 / 12.0, -30.0 / 12.0, 16.0 / 12.0, -1.0 / 12.0};
constexpr double kD3[5] = {-0.5, 1.0, 0.0, -1.0, 0.5};

// The command's acceleration x_rd'' as the difference of the last two commanded rates over
// the control period, zero at the first call (fjmanip/controllers/differences.py CommandRate).
struct CommandRate {
  Vec last;
  double period = 0.0;
  bool have = false;

  void reset(int m, double dt) { last.setZero(m), period = dt, have = false; }

  // u_m-dot = [x_rd'; x_rd''] and u_m-ddot = [x_rd''; 0] of u_m = [x_rd; x_rd'] (2m).
  void derivatives(const Eigen::Ref<const Vec>& um, Vec& du, Vec& ddu) {
    const long m = um.size() / 2;
    du.setZero(2 * m), ddu.setZero(2 * m);
    du.head(m) = um.tail(m);
    if (have) du.tail(m) = (um.tail(m) - last) / period;
    ddu.head(m) = du.tail(m);
    last = um.tail(m);
    have = true;
  }
};

// The CRBA's upper triangle (data.M) made the full symmetric mass matrix.
inline Mat symmetric_mass(const pinocchio::Data& dd) {
  Mat M = dd.M.triangularView<Eigen::Upper>();
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  return M;
}

struct Loop {
  Stepper* plant = nullptr;
  Kin* kin = nullptr;
  // a free-floating base: the output is evaluated on the plant's tree at the state's base
  // pose (and rotor angles), with the generalised Jacobian J* of zero momentum
  FloatPlant* floating = nullptr;
  int ns = 0;  // state size: 4n, or 4n + 13 on a free base
  Vec qf_out;
  Mat Mb;
  std::vector<pinocchio::Inertia> oIc;  // composite inertias (world frame), per joint
  std::vector<int> link_joint;          // the tree's joint of each link
  int n = 0, m = 0, nm = 0, pm = 0, N = 0, hold = 1, every = 1, ctrl_every = 1;
  double dt = 1e-3, alpha = 1.0, limit = 1e6, limit2 = 1e12;
  int out_kind = 0;  // 0 joint space, 1 task space
  std::vector<int> rows;
  bool has_rot = false;
  Eigen::Matrix3d Rref = Eigen::Matrix3d::Identity();
  int motor_side = 0;
  int law = 0;  // 0 adaptive composite, 1 constant gains, 2 model-based, 3 motor PD,
                // 4 feedback linearisation, 5 joint-torque feedback with the passive PD,
                // 6 dynamic feedback linearisation of the coupled model
  Plant* fixed_plant = nullptr;  // the fixed-base plant (law 5 reads its transmissions)
  // laws 2 and 3: the controller's nominal link model and parameters
  Kin* nom = nullptr;
  double mb_kp = 0.0, mb_kd = 0.0, ik_tol = 0.0, ik_damping = 0.0, jdot_step = 0.0;
  int ik_iter = 0;  // these three and jdot_step come from Python (one definition)
  Vec pd_kp, pd_kd, pd_k, jm, qd, xb, xdb, eeb, dqd, gq;
  Mat Am, Bm, Jb;
  bool have_qd = false;
  std::string ctrl_error;
  int blocks = 1;
  Mat gp, lead, gain, KI, er, er_prev, Kc, Rc;  // m x blocks
  bool has_T = false;  // law 0 on y' = T y: e' = T e, x_m and u_m block by block, u = T^T u'
  Mat T;
  Vec et, ut;
  bool have_prev = false;
  Vec fl_gain, fl_k;  // law 4: k0..k3, the nominal K (J_m in jm)
  Mat FA, FB;
  double fl_step = 0.0;
  CommandRate fl_rate;
  DynamicFeedback df;  // law 6 (dynamic_feedback.hpp), on `nom`
  CommandRate df_rate;
  Vec tp_kp, tp_kd, tp_k, tp_beta, tp_dj, tp_prev, tp_tj, tp_qb;  // law 5
  double tp_period = 0.0;
  int tp_iter = 0;
  bool have_tp_prev = false;
  bool tp_impedance = false;  // law 5 as a Cartesian impedance on x(q-bar)
  Mat tp_Kx, tp_Dx, tp_G, tp_P, tp_Jb;
  Mat Ke, Kx, Ku;  // law 1
  // the integral-manifold correction of laws 0 and 1 (CorrectedComposite), on `nom`
  bool mc_on = false;
  CommandRate mc_rate;
  Vec mc_k, mc_jm, mc_x, mc_xd, mc_ee, mc_e, mc_u, mc_r, mc_ut, mc_tau;
  Mat mc_A, mc_B, mc_C, mc_J, mc_gi, mc_sg;  // law 0: Gamma_I and sigma, compact (m x blocks)
  double mc_step = 0.0;
  double* MCLOG = nullptr;
  long mc_rows = 0;
  bool has_kx = false, has_ku = false;
  // an observer in front of the law (fjmanip/observers; set_observer): 0 none, 1 the
  // linearised predictor (KalmanObserver), 2 the model's flow (NicosiaTomeiObserver), 3 the
  // encoders' backward differences (DifferencedRates)
  int obs_kind = 0;
  std::vector<int> obs_codes;  // the sensors read, in order: 0 motor, 1 link, 2 torque
  bool obs_link = false, obs_motor = false, obs_hand = true, obs_have_last = false;
  bool diff_link = true, diff_motor = true;
  bool obs_model_torque = false;  // tau_J of the estimate (no torque sensors), ModelJointTorque
  Mat obs_C, obs_L, obs_Ad, obs_Bd;
  Vec obs_z0, obs_tau0, obs_prior, obs_est, obs_y, obs_last_q, obs_last_qm, obs_tj, obs_hz;
  Vec hq, hqm, hdq, hdqm, x_true, xdot_true, ee_true;
  Stepper* obs_flow = nullptr;  // kind 2: the model's RK4 over one control period
  double obs_period = 0.0;
  double *OBSLOG = nullptr, *MTLOG = nullptr;
  long obs_rows = 0, mt_rows = 0;
  int obs_calls = 0;
  // the momentum residual (MomentumObserver) on its own model, before or after that stage
  bool mo_on = false, mo_first = false;
  Kin* mo_kin = nullptr;
  Vec mo_gain, mo_p0, mo_int, mo_beta, mo_r, mo_tj;
  double mo_period = 0.0;
  double* MOLOG = nullptr;
  long mo_rows = 0;
  int mo_calls = 0;
  // off-nominal events on the measurement and the actuator (events.hpp; set_events)
  bool ev_on = false;
  LoopEvents ev;
  Vec zm;
  Vec kv;
  int gravity = 0;
  const double *U = nullptr, *XM = nullptr, *YM = nullptr;
  double *Z = nullptr, *TAU = nullptr, *X = nullptr, *XD = nullptr, *EE = nullptr;
  double *KELOG = nullptr, *KXLOG = nullptr, *KULOG = nullptr, *ULOG = nullptr;
  Vec z, znext, tau, x, xdot, y, e, u, r, ee, qv, qmv, dqv, dqmv;
  Mat J, J6, Jrot, Jf, Mbq;
  int k = 0, calls = 0;
  // divergence: kind 0 none, 1 tau NaN, 2 tau beyond the limit, 3 state entry
  double div_time = 0.0, div_value = 0.0;
  int div_samples = 0, div_kind = 0, div_index = -1;

  // x, xdot, J (task space) and, when `logged`, the frame position ee, on kinematics `k`.
  void eval(Kin* kk_, const Vec& q, const Vec& dq, bool logged, Vec& xo, Vec& xdo, Mat& Jo,
            Vec& eeo) {
    if (out_kind == 0) {
      if (logged) {  // the frame position is only logged in joint space
        pin::forward_kinematics(kk_->model, kk_->data, q);
        eeo = pin::frame_placement(kk_->model, kk_->data, kk_->fid).translation();
      }
      xo = q;
      xdo = dq;
      Jo.setIdentity();  // J_y = I (the baselines' inverse kinematics iterate with it)
      return;
    }
    pin::joint_jacobians(kk_->model, kk_->data, q);
    const pinocchio::SE3& oMf = pin::frame_placement(kk_->model, kk_->data, kk_->fid);
    J6.setZero();
    pin::frame_jacobian(kk_->model, kk_->data, kk_->fid, pinocchio::LOCAL_WORLD_ALIGNED,
                                J6);
    eeo = oMf.translation();
    select(oMf, dq, xo, xdo, Jo);
  }

  // The output's components from the frame's placement and its world-aligned 6 x n
  // Jacobian in J6 (position rows, then the SO(3) log relative to Rref with its exact
  // rate), selected by `rows`: x, its rate and J_y. J6's rotation rows are overwritten.
  void select(const pinocchio::SE3& oMf, const Vec& dq, Vec& xo, Vec& xdo, Mat& Jo) {
    Eigen::Matrix<double, 6, 1> full_x;
    full_x.head<3>() = oMf.translation();
    if (has_rot) {
      const Eigen::Matrix3d Re = Rref.transpose() * oMf.rotation();
      full_x.tail<3>() = pinocchio::log3(Re);
      Eigen::Matrix3d Jl;
      pinocchio::Jlog3(Re, Jl);
      const Eigen::Matrix3d A = Jl * oMf.rotation().transpose();
      Jrot.noalias() = A * J6.bottomRows(3);
      J6.bottomRows(3) = Jrot;
    } else {
      full_x.tail<3>().setZero();
    }
    for (int i = 0; i < m; ++i) {
      xo[i] = full_x[rows[i]];
      Jo.row(i) = J6.row(rows[i]);
    }
    matvec(Jo, dq.data(), xdo.data());
  }

  void output(const Vec& q, const Vec& dq, bool logged) {
    if (floating != nullptr)
      eval_floating(q, dq, logged);
    else
      eval(kin, q, dq, logged, x, xdot, J, ee);
  }

  // On a free base (kin holds the plant's tree with the output's frame): x, xdot, J* and
  // the frame position, at the base pose and rotor angles of the current state z. In
  // joint space the frame is placed only at the logged samples (its only use there).
  void eval_floating(const Vec& q, const Vec& dq, bool logged) {
    const FloatPlant& F = *floating;
    F.full_configuration(q.data(), z.data() + n, z.data() + 4 * n, qf_out);
    auto& md = kin->model;
    auto& dd = kin->data;
    if (out_kind == 0) {
      if (logged) {
        pin::forward_kinematics(md, dd, qf_out);
        ee = pin::frame_placement(md, dd, kin->fid).translation();
      }
      x = q, xdot = dq;
      J.setIdentity();
      return;
    }
    pin::joint_jacobians(md, dd, qf_out);
    const pinocchio::SE3& oMf = pin::frame_placement(md, dd, kin->fid);
    ee = oMf.translation();
    Jf.setZero();
    pin::frame_jacobian(md, dd, kin->fid, pinocchio::LOCAL_WORLD_ALIGNED, Jf);
    // H_b and H_bq, the base rows of the generalised inertia in the base frame (as
    // Pinocchio's free flyer has them): the subtrees' composite inertias in the world
    // frame, moved to the base frame; the rows of a CRBA, without its other n x n block.
    const int nj = static_cast<int>(md.njoints);
    for (int j = 1; j < nj; ++j) oIc[j] = dd.oMi[j].act(md.inertias[j]);
    for (int j = nj - 1; j > 1; --j) oIc[md.parents[j]] += oIc[j];
    const pinocchio::SE3& oMb = dd.oMi[1];
    Mb = oMb.actInv(oIc[1]).matrix();
    for (int i = 0; i < n; ++i) {
      const int j = link_joint[i];
      const pinocchio::Motion oS(dd.J.col(F.link_v[i]));
      Mbq.col(i) = oMb.actInv(oIc[j] * oS).toVector();
    }
    for (int i = 0; i < n; ++i) J6.col(i) = Jf.col(F.link_v[i]);
    J6.noalias() -= Jf.leftCols<6>() * Mb.llt().solve(Mbq);  // J* = J_q - J_b H_b^-1 H_bq
    select(oMf, dq, x, xdot, J);
  }

  // false: the law failed (ctrl_error says why)
  bool control(double t, int kk, const Vec& q, const Vec& dq, const Vec& qm, const Vec& dqm) {
    (void)t;
    for (int i = 0; i < m; ++i) {
      y[i] = alpha * x[i] + xdot[i];
      e[i] = YM[static_cast<long>(kk) * m + i] - y[i];
    }
    if (law == 0) {
      // regressor r = [e; x_m; u_m] (or e alone), compact by axis: R_c(a, j) = r[j m + a]
      regressor(e.data(), XM + static_cast<long>(kk) * nm, U + static_cast<long>(kk) * pm, r, et);
      for (int i = 0; i < m; ++i) e[i] = r[i];
      for (int a = 0; a < m; ++a)
        for (int j = 0; j < blocks; ++j) {
          Rc(a, j) = r[j * m + a];
          er(a, j) = e[a] * Rc(a, j);
        }
      if (have_prev)
        for (int a = 0; a < m; ++a)
          for (int j = 0; j < blocks; ++j)
            KI(a, j) = lead(a, j) * KI(a, j) + gain(a, j) * (er(a, j) + er_prev(a, j));
      er_prev = er;
      have_prev = true;
      for (int a = 0; a < m; ++a) {
        double s = 0.0;
        for (int j = 0; j < blocks; ++j) {
          Kc(a, j) = er(a, j) * gp(a, j) + KI(a, j);
          s = j == 0 ? Kc(a, j) * Rc(a, j) : s + Kc(a, j) * Rc(a, j);
        }
        u[a] = s;
      }
      untransform(u, ut);
      if (calls % ctrl_every == 0) {
        const long row = calls / ctrl_every;
        // straight into the result's layout: diag K_e (m), and K_x (m x nm), K_u (m x pm)
        // whose only non-zero entries are (a, a + j m), eq. (40)
        const int nb = blocks > 1 ? nm / m : 0, pb = blocks > 1 ? pm / m : 0;
        for (int a = 0; a < m; ++a) {
          ULOG[row * m + a] = u[a];
          KELOG[row * m + a] = Kc(a, 0);
          for (int j = 0; j < nb; ++j) KXLOG[(row * m + a) * nm + a + j * m] = Kc(a, 1 + j);
          for (int j = 0; j < pb; ++j) KULOG[(row * m + a) * pm + a + j * m] = Kc(a, 1 + nb + j);
        }
      }
    } else if (law == 5) {
      if (!torque_feedback(kk, q, qm, dqm)) return false;
      add_gravity(q);
      ++calls;
      return true;
    } else if (law == 4) {
      feedback_linearization(kk, q, dq, qm, dqm);
      add_gravity(q);
      ++calls;
      return true;
    } else if (law == 6) {
      const Eigen::Map<const Vec> xm(XM + static_cast<long>(kk) * nm, nm);
      const Eigen::Map<const Vec> um(U + static_cast<long>(kk) * pm, pm);
      Vec du, ddu;
      df_rate.derivatives(um, du, ddu);
      if (df.task) eval(nom, q, dq, false, xb, xdb, Jb, eeb);
      if (!df.torque(t, q, dq, qm, dqm, xm, um, du, ddu, nom->model, nom->data, Jb, tau,
                     ctrl_error))
        return false;
      add_gravity(q);
      ++calls;
      return true;
    } else if (law == 2 || law == 3) {
      if (!baseline(kk, q, dq, qm, dqm)) return false;
      add_gravity(q);
      ++calls;
      return true;
    } else {
      u.noalias() = Ke * e;
      if (has_kx) u.noalias() += Kx * Eigen::Map<const Vec>(XM + static_cast<long>(kk) * nm, nm);
      if (has_ku) u.noalias() += Ku * Eigen::Map<const Vec>(U + static_cast<long>(kk) * pm, pm);
    }
    if (out_kind == 0)
      tau = u;
    else
      matTvec(J, u.data(), tau.data());
    for (int i = 0; i < n; ++i) tau[i] = tau[i] + kv[i] * (dq[i] - dqm[i]);
    add_gravity(q);
    (void)qm;
    if (mc_on) manifold_correction(kk, q, dq);
    ++calls;
    return true;
  }

  // u of law 0 (K_I held, K_P at this e_y and regressor) or law 1 at an error e_y and
  // reference (x_m, u_m): fjmanip.controllers DSAC.frozen_force / FixedGainComposite's.
  // With law 0, K is the integral gain (m x blocks) to use and, when `rate` is given, K_I-dot
  // = diag{e r^T} Gamma_I - sigma K_I at this point goes there.
  void frozen_u(const Vec& ey, const double* xm, const double* um, const Mat& K, Vec& uo,
                Mat* rate) {
    if (law == 1) {
      uo.noalias() = Ke * ey;
      if (has_kx) uo.noalias() += Kx * Eigen::Map<const Vec>(xm, nm);
      if (has_ku) uo.noalias() += Ku * Eigen::Map<const Vec>(um, pm);
      return;
    }
    regressor(ey.data(), xm, um, mc_r, mc_ut);
    for (int a = 0; a < m; ++a) {
      double s = 0.0;
      for (int j = 0; j < blocks; ++j) {
        const double R = mc_r[j * m + a];
        s += (mc_r[a] * R * gp(a, j) + K(a, j)) * R;
        if (rate != nullptr) (*rate)(a, j) = mc_r[a] * R * mc_gi(a, j) - mc_sg(a, j) * K(a, j);
      }
      uo[a] = s;
    }
    untransform(uo, mc_ut);
  }

  // Law 0's regressor [e; x_m; u_m] (e alone with one block) into `out`, on the law's axes:
  // with y' = T y every block of m entries (e, then x_m and u_m axis by axis) times T.
  // `tmp` is m entries of scratch.
  void regressor(const double* ey, const double* xm, const double* um, Vec& out,
                 Vec& tmp) const {
    for (int i = 0; i < m; ++i) out[i] = ey[i];
    if (blocks > 1) {
      for (int i = 0; i < nm; ++i) out[m + i] = xm[i];
      for (int i = 0; i < pm; ++i) out[m + nm + i] = um[i];
    }
    if (!has_T) return;
    for (int j = 0; j < blocks; ++j) {
      for (int a = 0; a < m; ++a) {
        double s = 0.0;
        for (int c = 0; c < m; ++c) s += T(a, c) * out[j * m + c];
        tmp[a] = s;
      }
      for (int a = 0; a < m; ++a) out[j * m + a] = tmp[a];
    }
  }

  // u = T^T u' in place (nothing without a transform); `tmp` is m entries of scratch.
  void untransform(Vec& u, Vec& tmp) const {
    if (!has_T) return;
    for (int a = 0; a < m; ++a) {
      double s = 0.0;
      for (int c = 0; c < m; ++c) s += T(c, a) * u[c];
      tmp[a] = s;
    }
    u = tmp;
  }

  // The quasi-steady state (13) at one point: q-ddot_s = H^-1 (tau_s - n), H = M + J_m,
  // and the spring torque L_s = tau_s - J_m q-ddot_s.
  void mc_slow(const Vec& q, const Vec& dq, const Vec& xm, const Vec& um, const Mat& K, Vec& a,
               Vec& Ls, Mat* rate) {
    eval(nom, q, dq, false, mc_x, mc_xd, mc_J, mc_ee);
    for (int i = 0; i < m; ++i) {
      double s = 0.0;
      for (int c = 0; c < nm; ++c) s += mc_C(i, c) * xm[c];
      mc_e[i] = s - (alpha * mc_x[i] + mc_xd[i]);
    }
    frozen_u(mc_e, xm.data(), um.data(), K, mc_u, rate);
    if (out_kind == 0)
      mc_tau = mc_u;
    else
      matTvec(mc_J, mc_u.data(), mc_tau.data());
    if (gravity) mc_tau += pin::gravity(kin->model, kin->data, q);
    auto& md = nom->model;
    auto& dd = nom->data;
    pin::crba(md, dd, q);
    Mat H = symmetric_mass(dd);
    H.diagonal() += mc_jm;
    const Vec rhs = mc_tau - pin::rnea(md, dd, q, dq, Vec::Zero(n));
    a = H.partialPivLu().solve(rhs);
    Ls = mc_tau - mc_jm.cwiseProduct(a);
  }

  // CorrectedComposite (fjmanip/controllers/manifold_correction.py): tau +=
  // k^-1 (J_m L_s'' + K_v L_s'), the derivatives by five-point differences along the
  // quasi-steady-state flow.
  void manifold_correction(int kk, const Vec& q, const Vec& dq) {
    const Eigen::Map<const Vec> xm(XM + static_cast<long>(kk) * nm, nm);
    const Eigen::Map<const Vec> um(U + static_cast<long>(kk) * pm, pm);
    Vec du, ddu;
    mc_rate.derivatives(um, du, ddu);
    Vec dx = mc_A * xm;
    dx.noalias() += mc_B * um;
    Vec ddx = mc_A * dx;
    ddx.noalias() += mc_B * du;
    const double h = mc_step;
    Vec a0(n), L0(n), aj(n), Lj(n), path(nom->model.nq), vel(n), xs(nm), us(pm), dv(n);
    const Vec xm0 = xm, um0 = um;
    const bool adaptive = law == 0;
    const Mat K0 = adaptive ? KI : Mat();
    Mat dK = Mat::Zero(K0.rows(), K0.cols()), ddK = dK, rj = dK, Ks = K0;
    mc_slow(q, dq, xm0, um0, K0, a0, L0, adaptive ? &dK : nullptr);
    Vec jerk = Vec::Zero(n);
    for (int j = -2; j <= 2; ++j) {
      if (j == 0) {
        jerk += kD1[2] * a0;
        if (adaptive) ddK += kD1[2] * dK;
        continue;
      }
      const double s = j * h;
      dv = s * dq;
      pin::integrate(nom->model, q, dv, path);
      vel = dq + s * a0;
      xs = xm0 + s * dx;
      us = um0 + s * du;
      if (adaptive) Ks = K0 + s * dK;
      mc_slow(path, vel, xs, us, Ks, aj, Lj, adaptive ? &rj : nullptr);
      jerk += kD1[j + 2] * aj;
      if (adaptive) ddK += kD1[j + 2] * rj;
    }
    jerk /= h;
    if (adaptive) ddK /= h;
    Vec dL = Vec::Zero(n), ddL = Vec::Zero(n);
    for (int j = -2; j <= 2; ++j) {
      if (j == 0) {
        dL += kD1[2] * L0;
        ddL += kD2[2] * L0;
        continue;
      }
      const double s = j * h;
      dv = s * (dq + (0.5 * s) * a0);
      pin::integrate(nom->model, q, dv, path);
      vel = dq + s * (a0 + (0.5 * s) * jerk);
      xs = xm0 + s * (dx + (0.5 * s) * ddx);
      us = um0 + s * (du + (0.5 * s) * ddu);
      if (adaptive) Ks = K0 + s * (dK + (0.5 * s) * ddK);
      mc_slow(path, vel, xs, us, Ks, aj, Lj, nullptr);
      dL += kD1[j + 2] * Lj;
      ddL += kD2[j + 2] * Lj;
    }
    dL /= h;
    ddL /= h * h;
    for (int i = 0; i < n; ++i) {
      const double c = (mc_jm[i] * ddL[i] + kv[i] * dL[i]) / mc_k[i];
      tau[i] = tau[i] + c;
      if (calls < mc_rows) MCLOG[static_cast<long>(calls) * n + i] = c;
    }
  }

  // GravityCompensation: tau += g(q) of the loop's link model (checked equal on the Python side).
  void add_gravity(const Vec& q) {
    if (!gravity) return;
    const Vec& g = pin::gravity(kin->model, kin->data, q);
    for (int i = 0; i < n; ++i) tau[i] = tau[i] + g[i];
  }

  // Inverse kinematics of x_t from qd (damped least squares, fjmanip.outputs.inverse_kinematics).
  bool ik(const double* x_t) {
    const Eigen::Map<const Vec> xt(x_t, m);
    double lam = ik_damping, err = 0.0;
    Vec zero = Vec::Zero(n), r(m), dqv(n), qn(n);
    Mat A(m, m);
    for (int it = 0; it < ik_iter; ++it) {
      eval(nom, qd, zero, false, xb, xdb, Jb, eeb);
      r = xt - xb;
      err = r.norm();
      if (err < ik_tol) return true;
      A.noalias() = Jb * Jb.transpose();
      A.diagonal().array() += lam;
      dqv.noalias() = Jb.transpose() * A.partialPivLu().solve(r);
      qn = qd + dqv;
      eval(nom, qn, zero, false, xb, xdb, Jb, eeb);
      if ((xt - xb).norm() < err) {
        qd = qn;
        lam = std::max(lam * 0.1, 1e-14);
      } else {
        lam *= 10.0;
      }
    }
    ctrl_error = "WorkspaceError: inverse kinematics did not converge (residual " +
                 std::to_string(err) + " after " + std::to_string(ik_iter) +
                 " iterations); the point is out of reach or at a singularity";
    return false;
  }

  bool baseline(int kk, const Vec& q, const Vec& dq, const Vec& qm, const Vec& dqm) {
    const double* xm = XM + static_cast<long>(kk) * nm;
    const Eigen::Map<const Vec> x_rm(xm, m), v_rm(xm + m, m);
    if (law == 3) {  // MotorPDGravity: tau = Kp (q_d + K^-1 g(q_d) - q_m) + Kd (dq_d - dq_m) + g(q_d)
      if (!have_qd) qd = q;
      if (!ik(xm)) return false;
      have_qd = true;
      Vec zero = Vec::Zero(n);
      eval(nom, qd, zero, false, xb, xdb, Jb, eeb);
      dqd = out_kind == 0 ? Vec(v_rm) : Vec(Jb.partialPivLu().solve(v_rm));
      gq = pin::gravity(nom->model, nom->data, qd);
      for (int i = 0; i < n; ++i) {
        const double qmd = qd[i] + gq[i] / pd_k[i];
        tau[i] = pd_kp[i] * (qmd - qm[i]) + pd_kd[i] * (dqd[i] - dqm[i]) + gq[i];
      }
      return true;
    }
    // ModelBasedComposite: tau = H v + n(q, dq) + K_v (dq - dq_m) on the nominal model
    const Eigen::Map<const Vec> xmv(xm, nm), umv(U + static_cast<long>(kk) * pm, pm);
    Vec a_rm = Am * xmv;
    a_rm.noalias() += Bm * umv;
    Vec bias = Vec::Zero(m);
    if (out_kind != 0) {
      const double h = jdot_step;  // J_y(q) dq-dot on the nominal model: forward difference
      eval(nom, q, dq, false, xb, xdb, Jb, eeb);
      const Mat J0 = Jb;
      Vec q2 = q + h * dq;
      eval(nom, q2, dq, false, xb, xdb, Jb, eeb);
      bias = ((Jb - J0) * dq) / h;
    }
    Vec a_ref(m);
    for (int i = 0; i < m; ++i)
      a_ref[i] = a_rm[i] + mb_kd * (v_rm[i] - xdot[i]) + mb_kp * (x_rm[i] - x[i]);
    const Vec v = out_kind == 0 ? Vec(a_ref - bias) : Vec(J.partialPivLu().solve(a_ref - bias));
    pin::crba(nom->model, nom->data, q);
    Mat H = symmetric_mass(nom->data);
    H.diagonal() += jm;
    const Vec nle = pin::rnea(nom->model, nom->data, q, dq, Vec::Zero(n));
    Vec ts = H * v;
    for (int i = 0; i < n; ++i) tau[i] = (ts[i] + nle[i]) + kv[i] * (dq[i] - dqm[i]);
    return true;
  }

  // TorqueFeedbackPBC (fjmanip/controllers/torque_feedback.py): the transmissions' torque
  // tau_J of the state, the joint reference (inverse kinematics as law 3), q-bar(theta) by
  // fixed-point iteration, u = Kp (theta_d - theta) + Kd (dq_d - dtheta) + g(q-bar) and
  // tau = u / beta + (1 - 1 / beta) (tau_J + D_J K^-1 dtau_J).
  bool torque_feedback(int kk, const Vec& q, const Vec& qm, const Vec& dqm) {
    const double* xm = XM + static_cast<long>(kk) * nm;
    const Eigen::Map<const Vec> x_rm(xm, m), v_rm(xm + m, m);
    if (obs_model_torque)
      tp_tj = obs_tj;  // the model's torque of the estimate: a robot without torque sensors
    else
      fixed_plant->transmission(z.data(), tp_tj.data());
    auto& md = nom->model;
    auto& dd = nom->data;
    tp_qb = qm;
    for (int it = 0; it < tp_iter; ++it) {
      const Vec& g = pin::gravity(md, dd, tp_qb);
      for (int i = 0; i < n; ++i) tp_qb[i] = qm[i] - g[i] / tp_k[i];
    }
    Vec u(n);
    if (tp_impedance) {  // u = Jb^T [Kx (x_d - x(q-bar)) + Dx (v_d - Jb dtheta)] + g(q-bar)
      Vec zero = Vec::Zero(n);
      eval(nom, tp_qb, zero, false, xb, xdb, Jb, eeb);
      tp_G.setZero(n, n);
      pin::gravity_derivatives(md, dd, tp_qb, tp_G);
      Mat A = Mat::Identity(n, n);
      for (int i = 0; i < n; ++i) A.row(i) += tp_G.row(i) / tp_k[i];
      tp_P = A.partialPivLu().inverse();
      tp_Jb.noalias() = Jb * tp_P;
      Vec f = tp_Kx * (x_rm - xb);
      f.noalias() += tp_Dx * (v_rm - tp_Jb * dqm);
      u.noalias() = tp_Jb.transpose() * f;
      u += pin::gravity(md, dd, tp_qb);
    } else {  // u = Kp (theta_d - theta) + Kd (dq_d - dtheta) + g(q-bar)
      if (!have_qd) qd = q;
      if (!ik(xm)) return false;
      have_qd = true;
      Vec zero = Vec::Zero(n);
      eval(nom, qd, zero, false, xb, xdb, Jb, eeb);
      dqd = out_kind == 0 ? Vec(v_rm) : Vec(Jb.partialPivLu().solve(v_rm));
      const Vec gb = pin::gravity(md, dd, tp_qb);
      gq = pin::gravity(md, dd, qd);
      for (int i = 0; i < n; ++i) {
        const double thd = qd[i] + gq[i] / tp_k[i];
        u[i] = tp_kp[i] * (thd - qm[i]) + tp_kd[i] * (dqd[i] - dqm[i]) + gb[i];
      }
    }
    for (int i = 0; i < n; ++i) {
      const double rate = have_tp_prev ? (tp_tj[i] - tp_prev[i]) / tp_period : 0.0;
      const double ratio = 1.0 / tp_beta[i];
      tau[i] = ratio * u[i] + (1.0 - ratio) * (tp_tj[i] + tp_dj[i] * rate / tp_k[i]);
    }
    tp_prev = tp_tj;
    have_tp_prev = true;
    return true;
  }

  // FeedbackLinearization (fjmanip/controllers/feedback_linearization.py): the reference
  // and its derivatives from the ideal model, q-ddot, q-dddot and h2 from the nominal
  // model, tau = J_m (q-ddot + K^-1 (M v + h2)) + K (q_m - q). In task space v is
  // the joint snap J_y^-1 (v_x - d) of the error law written on the output.
  void feedback_linearization(int kk, const Vec& q, const Vec& dq, const Vec& qm,
                              const Vec& dqm) {
    const Eigen::Map<const Vec> xm(XM + static_cast<long>(kk) * nm, nm);
    const Eigen::Map<const Vec> um(U + static_cast<long>(kk) * pm, pm);
    auto& md = nom->model;
    auto& dd = nom->data;
    Vec d1 = FA * xm;
    d1.noalias() += FB * um;
    Vec du, ddu;
    fl_rate.derivatives(um, du, ddu);
    Vec d2 = FA * d1;
    d2.noalias() += FB * du;
    Vec d3 = FA * d2;
    d3.noalias() += FB * ddu;
    const Vec tj = fl_k.cwiseProduct(qm - q);
    const Vec ddq = pin::aba(md, dd, q, dq, tj);
    pin::rnea_derivatives(md, dd, q, dq, ddq);
    const Mat M = symmetric_mass(dd);
    const Vec h1 = dd.dtau_dq * dq + dd.dtau_dv * ddq;
    const Vec dddq = M.partialPivLu().solve(fl_k.cwiseProduct(dqm - dq) - h1);
    Vec h2 = Vec::Zero(n), path(md.nq), vel(n), acc(n);
    for (int j = -2; j <= 2; ++j) {
      const double s = j * fl_step;
      const Vec dv = s * (dq + s * (ddq / 2.0 + s * dddq / 6.0));
      pin::integrate(md, q, dv, path);
      vel = dq + s * (ddq + s * dddq / 2.0);
      acc = ddq + s * dddq;
      h2 += kD2[j + 2] * pin::rnea(md, dd, path, vel, acc);
    }
    h2 /= fl_step * fl_step;
    // the output's x and its first three derivatives: in joint space q and the path's
    // own; in task space from the exact rate J_y(q(s)) q-dot(s) along the same path on the
    // nominal kinematics, differenced (its third derivative, at a zero joint snap, is the
    // drift d of x'''' = J_y q'''' + d)
    Vec x0 = q, x1 = dq, x2 = ddq, x3 = dddq, drift;
    Mat Jo;
    if (out_kind != 0) {
      eval(nom, q, dq, false, xb, xdb, Jb, eeb);
      x0 = xb, x1 = xdb, Jo = Jb;
      x2.setZero(n), x3.setZero(n), drift.setZero(n);
      for (int j = -2; j <= 2; ++j) {
        const double s = j * fl_step;
        const Vec dv = s * (dq + s * (ddq / 2.0 + s * dddq / 6.0));
        pin::integrate(md, q, dv, path);
        vel = dq + s * (ddq + s * dddq / 2.0);
        eval(nom, path, vel, false, xb, xdb, Jb, eeb);
        x2 += kD1[j + 2] * xdb, x3 += kD2[j + 2] * xdb, drift += kD3[j + 2] * xdb;
      }
      const double s2 = fl_step * fl_step;
      x2 /= fl_step, x3 /= s2, drift /= s2 * fl_step;
    }
    const double k0 = fl_gain[0], k1 = fl_gain[1], k2 = fl_gain[2], k3 = fl_gain[3];
    Vec v(n);
    for (int i = 0; i < n; ++i)
      v[i] = d3[n + i] + k3 * (d2[n + i] - x3[i]) + k2 * (d1[n + i] - x2[i]) +
             k1 * (xm[n + i] - x1[i]) + k0 * (xm[i] - x0[i]);
    if (out_kind != 0) {  // the joint snap (the right side first: solve must not alias v)
      const Vec vx = v - drift;
      v = Jo.partialPivLu().solve(vx);
    }
    const Vec Mv = M * v;
    for (int i = 0; i < n; ++i) tau[i] = jm[i] * (ddq[i] + (Mv[i] + h2[i]) / fl_k[i]) + tj[i];
  }

  // The observer's update from what the sensors read of the state (qv, qmv, dqv, dqmv):
  // the measurement it hands on into hq, hqm, hdq, hdqm (fjmanip/observers: StateObserver
  // .update, DifferencedRates.update), and the model's tau_J of it when obs_model_torque.
  void observe() {
    if (obs_kind == 3) {
      hq = qv, hqm = qmv;
      if (obs_have_last) {
        hdq = (qv - obs_last_q) / obs_period, hdqm = (qmv - obs_last_qm) / obs_period;
      } else {
        hdq.setZero(), hdqm.setZero();
      }
      obs_last_q = qv, obs_last_qm = qmv, obs_have_last = true;
      if (!diff_link) hdq = dqv;
      if (!diff_motor) hdqm = dqmv;
      if (obs_calls < obs_rows) {
        Eigen::Map<Vec>(OBSLOG + static_cast<long>(obs_calls) * 2 * n, n) = hdq;
        Eigen::Map<Vec>(OBSLOG + static_cast<long>(obs_calls) * 2 * n + n, n) = hdqm;
      }
    } else {
      long r = 0;
      for (int c : obs_codes) {
        if (c == 0)
          obs_y.segment(r, n) = qmv;
        else if (c == 1)
          obs_y.segment(r, n) = qv;
        else
          fixed_plant->transmission(z.data(), obs_y.data() + r);
        r += n;
      }
      obs_est = obs_prior + obs_L * (obs_y - obs_C * obs_prior);
      if (obs_calls < obs_rows)
        Eigen::Map<Vec>(OBSLOG + static_cast<long>(obs_calls) * 4 * n, 4 * n) = obs_est;
      if (obs_hand) {
        hq = obs_link ? qv : Vec(obs_est.segment(0, n));
        hqm = obs_motor ? qmv : Vec(obs_est.segment(n, n));
        hdq = obs_est.segment(2 * n, n), hdqm = obs_est.segment(3 * n, n);
      } else {
        hq = qv, hqm = qmv, hdq = dqv, hdqm = dqmv;
      }
    }
    if (obs_model_torque) {
      obs_hz << hq, hqm, hdq, hdqm;
      fixed_plant->transmission(obs_hz.data(), obs_tj.data());
      if (obs_calls < mt_rows) Eigen::Map<Vec>(MTLOG + static_cast<long>(obs_calls) * n, n) = obs_tj;
    }
    ++obs_calls;
  }

  // MomentumObserver.update: p = M(q) q-dot, beta = tau_J + C^T(q, q-dot) q-dot - g(q) on
  // the observer's model with the joint-torque reading of the state, and the residual by
  // the trapezoidal rule solved for r at the new sample.
  void momentum(const Vec& q, const Vec& dq) {
    auto& md = mo_kin->model;
    auto& dd = mo_kin->data;
    pin::crba(md, dd, q);
    const Mat M = symmetric_mass(dd);
    const Vec p = M * dq;
    const Mat C = pin::coriolis_matrix(md, dd, q, dq);
    const Vec ctq = C.transpose() * dq;
    const Vec g = pin::gravity(md, dd, q);
    fixed_plant->transmission(z.data(), mo_tj.data());
    const Vec beta = (mo_tj + ctq) - g;
    if (mo_calls == 0) {
      mo_p0 = p, mo_int.setZero(n), mo_r.setZero(n);
    } else {
      const double half = 0.5 * mo_period;
      const Vec base = mo_int + half * ((beta + mo_beta) + mo_r);
      for (int i = 0; i < n; ++i)
        mo_r[i] = mo_gain[i] * ((p[i] - mo_p0[i]) - base[i]) / (1.0 + half * mo_gain[i]);
      mo_int = base + half * mo_r;
    }
    mo_beta = beta;
    if (mo_calls < mo_rows) Eigen::Map<Vec>(MOLOG + static_cast<long>(mo_calls) * n, n) = mo_r;
    ++mo_calls;
  }

  // One control sample behind the observer: update, the output of what it hands on, the
  // law on it, the prediction under the torque applied; the true state's output (logged)
  // is kept.
  bool observed_control(double t, int kk, bool logged) {
    (void)logged;
    x_true = x, xdot_true = xdot, ee_true = ee;
    if (mo_on && (mo_first || obs_kind == 0)) momentum(qv, dqv);
    if (obs_kind != 0) {
      observe();
      if (obs_kind == 3 || obs_hand) eval(kin, hq, hdq, false, x, xdot, J, ee);
    } else {
      hq = qv, hqm = qmv, hdq = dqv, hdqm = dqmv;
    }
    if (mo_on && !mo_first && obs_kind != 0) momentum(hq, hdq);
    const bool ok = control(t, kk, hq, hdq, hqm, hdqm);
    x = x_true, xdot = xdot_true, ee = ee_true;
    if (ok && obs_kind == 1) {
      obs_prior = obs_z0 + obs_Ad * (obs_est - obs_z0) + obs_Bd * (tau - obs_tau0);
    } else if (ok && obs_kind == 2) {
      obs_flow->step(obs_est.data(), tau.data(), obs_prior.data());
    }
    return ok;
  }

  // The law at a control sample on qv, qmv, dqv, dqmv and the output x, xdot, J of them,
  // behind its observer if it has one.
  bool law_sample(double t, int kk, bool logged) {
    return obs_kind == 0 && !mo_on ? control(t, kk, qv, dqv, qmv, dqmv)
                                   : observed_control(t, kk, logged);
  }

  // One control sample. Under measurement events the law gets what the sensors report and
  // the output of it, as PythonEngine does, and the true state's output (logged) is kept.
  bool control_sample(double t, int kk, bool logged) {
    if (!(ev_on && ev.measures)) return law_sample(t, kk, logged);
    const Vec xs = x, xds = xdot, es = ee;  // locals: observed_control uses x_true itself
    ev.measure(t, kk / hold, z.data(), zm);
    qv = zm.segment(0, n), qmv = zm.segment(n, n), dqv = zm.segment(2 * n, n);
    dqmv = zm.segment(3 * n, n);
    if (motor_side)
      eval(kin, qmv, dqmv, false, x, xdot, J, ee);
    else
      eval(kin, qv, dqv, false, x, xdot, J, ee);
    const bool ok = law_sample(t, kk, logged);
    x = xs, xdot = xds, ee = es;
    return ok;
  }

  // 0: reached k_end; 1: diverged (div_* set); 2: the law failed (ctrl_error).
  int advance(int k_end) {
    const int n4 = ns;
    for (; k < k_end; ++k) {
      const double t = k * dt;
      qv = z.segment(0, n), qmv = z.segment(n, n), dqv = z.segment(2 * n, n);
      dqmv = z.segment(3 * n, n);
      const bool logged = k % every == 0;
      if (motor_side)
        output(qmv, dqmv, logged);
      else
        output(qv, dqv, logged);
      if (k % hold == 0) {
        if (!control_sample(t, k, logged)) {
          div_time = t, div_samples = k, div_kind = 4;  // the law failed at sample k
          return 2;
        }
        if (ev_on) ev.actuate(t, tau);
      }
      if (logged) {
        const long row = k / every;
        Eigen::Map<Vec>(Z + row * n4, n4) = z;
        Eigen::Map<Vec>(TAU + row * n, n) = tau;
        Eigen::Map<Vec>(X + row * m, m) = x;
        Eigen::Map<Vec>(XD + row * m, m) = xdot;
        Eigen::Map<Vec>(EE + row * 3, 3) = ee;
      }
      plant->step(z.data(), tau.data(), znext.data());
      const double size2 = tau.squaredNorm() + znext.squaredNorm();
      if (!(size2 < limit2) && check(k, t)) return 1;  // NaN fails the test too
      z = znext;
    }
    return 0;
  }

  bool check(int kk, double t) {
    double peak = 0.0;
    bool nan = false;
    for (int i = 0; i < n; ++i) {
      const double a = std::abs(tau[i]);
      if (a != a) nan = true;
      if (a > peak) peak = a;
    }
    if (nan) {
      div_time = t, div_value = std::numeric_limits<double>::quiet_NaN();
      div_samples = kk, div_kind = 1;
      return true;
    }
    if (peak > limit) {
      div_time = t, div_value = peak, div_samples = kk + 1, div_kind = 2;
      return true;
    }
    for (int i = 0; i < ns; ++i) {
      const double v = znext[i];
      if (!std::isfinite(v) || std::abs(v) >= limit) {
        div_time = t + dt, div_value = v, div_samples = kk + 1, div_kind = 3, div_index = i;
        return true;
      }
    }
    return false;
  }
};

}  // namespace fjm
