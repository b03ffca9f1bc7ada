#include "gait/phase_estimator.h"
#include "lib/config.h"
#include "lib/math.h"

#include <algorithm>
#include <cmath>

namespace gaitlab {

bool PhaseEstimatorParams::IsValid(std::string* why) const {
  const std::pair<const char*, double> all[] = {
      {"f0", f0},
      {"f_min", f_min},
      {"f_max", f_max},
      {"phase_gain", phase_gain},
      {"freq_gain", freq_gain},
      {"learn_rate", learn_rate},
      {"amplitude_time", amplitude_time},
      {"min_amplitude", min_amplitude},
      {"touchdown_phase", touchdown_phase},
      {"reset_gain", reset_gain},
      {"offset_gain", offset_gain},
      {"pull_gain", pull_gain},
      {"td_freq_gain", td_freq_gain},
      {"refractory", refractory},
      {"initial_offset", initial_offset}};
  for (const auto& [name, value] : all)
    if (!std::isfinite(value)) return Fail(why, std::string(name) + " must be finite");
  if (!(f_min > 0)) return Fail(why, "f_min must be > 0 Hz");
  if (!(f_max > f_min)) return Fail(why, "f_max must be > f_min");
  if (!(f0 >= f_min && f0 <= f_max)) return Fail(why, "f0 must lie in [f_min, f_max]");
  if (harmonics < 1 || harmonics > 8) return Fail(why, "harmonics must lie in [1, 8]");
  if (!(phase_gain > 0)) return Fail(why, "phase_gain must be > 0 1/s");
  if (!(freq_gain >= 0)) return Fail(why, "freq_gain must be >= 0 1/s^2");
  if (!(learn_rate >= 0)) return Fail(why, "learn_rate must be >= 0 1/s");
  if (!(amplitude_time > 0)) return Fail(why, "amplitude_time must be > 0 s");
  if (!(min_amplitude > 0)) return Fail(why, "min_amplitude must be > 0 rad");
  if (reference_leg < 0 || reference_leg >= kNumLegs)
    return Fail(why, "reference_leg must lie in [0, 3] (LF, RF, LH, RH)");
  if (!(reset_gain > 0 && reset_gain <= 1)) return Fail(why, "reset_gain must lie in (0, 1]");
  if (!(offset_gain > 0 && offset_gain <= 1)) return Fail(why, "offset_gain must lie in (0, 1]");
  if (!(pull_gain >= 0)) return Fail(why, "pull_gain must be >= 0 1/s");
  if (!(td_freq_gain >= 0 && td_freq_gain <= 1)) return Fail(why, "td_freq_gain must lie in [0, 1]");
  if (!(refractory >= 0 && refractory <= 1)) return Fail(why, "refractory must lie in [0, 1]");
  return true;
}

PhaseEstimator::PhaseEstimator(const PhaseEstimatorParams& params) : params_(params) {
  RequireValid(params_, "invalid phase estimator parameter");
  Reset();
}

void PhaseEstimator::Reset() {
  t_ = 0;
  theta_ = 0;
  omega_ = kTwoPi * params_.f0;
  delta_ = params_.initial_offset;
  phase_ = WrapTwoPi(theta_ + delta_);
  a0_ = 0;
  ms_ = 0;
  a_.fill(0);
  b_.fill(0);
  prev_contact_ = false;
  first_update_ = true;
  omega_td_ = 0;
  last_td_ = -1;
  touchdowns_ = 0;
}

double PhaseEstimator::frequency() const { return ClockRate() / kTwoPi; }

double PhaseEstimator::amplitude() const {
  return std::max(params_.min_amplitude, std::sqrt(2 * ms_));
}

double PhaseEstimator::LegPhase(int leg, Gait gait) const {
  const auto psi = GaitPhaseOffsets(gait);
  const int ref = params_.reference_leg;
  const int l = std::max(0, std::min(kNumLegs - 1, leg));
  return WrapTwoPi(phase_ + psi[l] - psi[ref]);
}

void PhaseEstimator::Update(double dt, double roll, bool contact) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("PhaseEstimator::Update: dt must be > 0 s");
  const PhaseEstimatorParams& p = params_;
  t_ += dt;
  // A non-finite roll sample (sensor glitch) only advances the oscillator.
  const double y = std::isfinite(roll) ? roll : a0_;
  if (first_update_) a0_ = y;  // start the model at the current mean, not at 0

  // Model of the roll at the current phase, and the error.
  double model = a0_ + a_[1] * std::cos(theta_);
  for (int c = 2; c <= p.harmonics; ++c)
    model += a_[c] * std::cos(c * theta_) + b_[c] * std::sin(c * theta_);
  const double e = y - model;
  const double dev = y - a0_;
  // Running mean square: a plain average until amplitude_time has passed, then exponential.
  ms_ += (dev * dev - ms_) * std::min(1.0, dt / std::min(p.amplitude_time, t_));
  // Bounded: while the model is still far off, the drive stays that of a unit signal.
  const double eps = std::max(-2.0, std::min(2.0, e / amplitude()));

  // Oscillator (explicit Euler; dt ≪ 1/K_θ).
  const double s = std::sin(theta_);
  const double omega_min = kTwoPi * p.f_min, omega_max = kTwoPi * p.f_max;
  const double dtheta = omega_ - p.phase_gain * eps * s;
  omega_ = std::min(omega_max, std::max(omega_min, omega_ - dt * p.freq_gain * eps * s));
  a0_ += dt * p.learn_rate * e;
  a_[1] += dt * p.learn_rate * e * std::cos(theta_);
  for (int c = 2; c <= p.harmonics; ++c) {
    a_[c] += dt * p.learn_rate * e * std::cos(c * theta_);
    b_[c] += dt * p.learn_rate * e * std::sin(c * theta_);
  }
  theta_ = WrapTwoPi(theta_ + dt * dtheta);

  // The clock runs at the touch-down frequency while touch-downs keep coming (it is free of the
  // oscillator's transients), at the oscillator's otherwise.
  if (omega_td_ > 0 && t_ - last_td_ > 2 * kTwoPi / omega_td_) omega_td_ = 0;  // stopped
  phase_ = WrapTwoPi(phase_ + dt * (ClockRate() + p.pull_gain * WrapPi(theta_ + delta_ - phase_)));

  // Touch-down of the reference leg: phase reset and interval frequency.  The contact level at
  // the first update is a state, not an event.
  const bool rising = contact && !prev_contact_ && !first_update_;
  prev_contact_ = contact;
  first_update_ = false;
  if (!rising) return;
  const double period = kTwoPi / ClockRate();
  if (last_td_ >= 0 && t_ - last_td_ < p.refractory * period) return;  // contact chatter
  if (last_td_ >= 0) {
    const double interval = t_ - last_td_;
    // Plausible intervals only: a missed touch-down doubles the interval.
    if (interval > 0.6 * period && interval < 1.6 * period) {
      const double omega_td = std::min(omega_max, std::max(omega_min, kTwoPi / interval));
      omega_td_ = omega_td_ > 0 ? omega_td_ + p.td_freq_gain * (omega_td - omega_td_) : omega_td;
      omega_ += p.td_freq_gain * (omega_td - omega_);  // keeps the oscillator in its lock range
    }
  }
  last_td_ = t_;
  const double k_offset = touchdowns_ == 0 ? 1.0 : p.offset_gain;
  ++touchdowns_;
  delta_ = WrapTwoPi(delta_ + k_offset * WrapPi(p.touchdown_phase - theta_ - delta_));
  phase_ = WrapTwoPi(phase_ + p.reset_gain * WrapPi(p.touchdown_phase - phase_));
}

}  // namespace gaitlab
