// The off-nominal events of a run on the measurement and the actuator, in compiled code
// (fjmanip/loop/events.py, EventRunner.measure and EventRunner.actuate, step for step).
//
// Measurement: the noise of each MeasurementNoise (drawn in Python from the event's own
// seeded generator, in the order the Python engine draws it: the rows of one event from its
// first control call on), EncoderQuantization (the link angle rounded to the resolution,
// the motor's in motor-side radians through the gear ratio; round half to even, as NumPy)
// and MeasurementDelay (the readings a number of control calls old, one queue shared by the
// delays in force, as in Python). Actuator: ComputationDelay (the torque computed that
// many calls ago, zero until then) and TorqueSaturation (|tau_i| <= limit_i). Plant events
// (a payload, a stiffness change) are handled by the engine, which hands the loop a new
// plant between chunks (Loop::set_plant in module.cpp).

#pragma once

#include <Eigen/Core>

#include <cmath>
#include <deque>
#include <vector>

namespace fjm {

struct LoopEvents {
  using Vec = Eigen::VectorXd;
  struct Noise {
    long start = 0;  // the first control call it acts on
    long row = 0;    // its first row in rows_
  };
  struct Timed {
    double time = 0.0;
    double value = 0.0;  // the quantum (rad), or the delay in calls
  };
  int n = 0;
  bool measures = false;  // any measurement event (the law then sees the measured state)
  std::vector<Noise> noise;
  const double* rows_ = nullptr;  // noise rows, 4n each: [q, q_m, q', q_m']
  std::vector<Timed> quant, reading_delay, torque_delay;
  Vec ratio;                          // gear ratio (n)
  std::vector<double> sat_time;       // saturation starts
  std::vector<Vec> sat_limit;         // and limits (n each)
  std::deque<Vec> past, queue;

  static bool on(double time, double t) { return time <= t + 1e-12; }

  // The state the sensors report at time t, control call `call`: a copy of the joint part
  // of z (4n) with the noise, the encoders' counts and the delay.
  void measure(double t, long call, const double* z, Vec& zm) {
    const int n4 = 4 * n;
    zm = Eigen::Map<const Vec>(z, n4);
    for (const Noise& e : noise)
      if (call >= e.start) zm += Eigen::Map<const Vec>(rows_ + (e.row + call - e.start) * n4, n4);
    for (const Timed& e : quant) {
      if (!on(e.time, t)) continue;
      const double r = e.value;
      for (int i = 0; i < n; ++i) zm[i] = std::nearbyint(zm[i] / r) * r;
      for (int i = 0; i < n; ++i) zm[n + i] = std::nearbyint(zm[n + i] * ratio[i] / r) * r / ratio[i];
    }
    for (const Timed& e : reading_delay) {
      if (!on(e.time, t)) continue;
      past.push_back(zm);
      if (static_cast<double>(past.size()) > e.value) {
        zm = past.front();
        past.pop_front();
      } else {
        zm = past.front();
      }
    }
  }

  // The torque the motors apply at time t, given the one the law just computed (in place).
  void actuate(double t, Vec& tau) {
    Vec out = tau;
    for (const Timed& e : torque_delay) {
      if (!on(e.time, t)) continue;
      queue.push_back(tau);
      if (static_cast<double>(queue.size()) > e.value) {
        out = queue.front();
        queue.pop_front();
      } else {
        out.setZero(n);
      }
    }
    for (size_t i = 0; i < sat_time.size(); ++i) {
      if (!on(sat_time[i], t)) continue;
      for (int j = 0; j < n; ++j) out[j] = std::min(std::max(out[j], -sat_limit[i][j]), sat_limit[i][j]);
    }
    tau = out;
  }
};

}  // namespace fjm
