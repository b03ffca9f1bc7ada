// Gait phase and frequency estimation from the trunk roll angle and touch-down events
// (Pontón et al. 2014, §III: adaptive frequency oscillator + phase resetting).
//
// In a trot the trunk rolls once per stride (toward each diagonal pair's stance side in turn),
// so the roll angle is a periodic signal at the stride frequency.  An adaptive phase oscillator
// with a learned Fourier model of the signal (Righetti/Buchli/Ijspeert; Petrič, Gams et al.)
// tracks it:
//
//     ŷ  = a_0 + a_1 cos θ + Σ_{c=2..M} (a_c cos cθ + b_c sin cθ)      model of the roll y
//     e  = y − ŷ,   ε = e / A                                            A: running amplitude
//     θ̇  = Ω − K_θ ε sin θ                                              oscillator phase
//     Ω̇  = −K_Ω ε sin θ                                                 frequency adaptation
//     ȧ_0 = η e,   ȧ_c = η e cos cθ,   ḃ_c = η e sin cθ
//
// The model learns the mean (a_0, so no separate high-pass is needed) and the harmonics, which
// are thereby removed from e: only the phase error is left to drive θ and Ω.  b_1 is held at 0,
// which pins θ to the phase of the roll's fundamental (θ = 0 at its positive peak) instead of
// leaving it free to drift.  Dividing e by the roll amplitude A (√2 × running RMS, floored at
// min_amplitude) makes the gains independent of how much the robot rolls (tested 0.003–0.2 rad
// with offsets up to 0.1 rad); a_0 starts at the first sample and ε is bounded to ±2, so a roll
// offset larger than the oscillation cannot drive Ω away before the model has caught up.
//
// Near lock the (θ, Ω) pair is a second-order phase-locked loop with natural frequency
// √(K_Ω/2) and damping K_θ / (4 √(K_Ω/2)); it captures frequency errors up to ≈ K_θ/2 rad/s.
// The defaults (K_θ = 20/s, K_Ω = 50/s², η = 8/s) pull in from ±50% around 1.9 Hz and settle
// to 1–2% in about two seconds from the roll alone; raise K_θ for wider capture, lower all
// three for less noise.
//
// Gait phase and phase resetting.  The output phase φ is a clock at the estimated frequency,
// weakly pulled toward the roll oscillator:
//
//     φ̇ = Ω_c + K_φ wrap(θ + δ − φ)          Ω_c: clock rate, below
//
// where δ is the offset between the roll's fundamental and the reference leg's touch-down (it
// depends on gait and robot).  At a touch-down of the reference leg the true phase is
// touchdown_phase (0): φ is moved by reset_gain × its error (1 = snap), and δ by offset_gain ×
// its error (fully at the first touch-down, so the pull starts from a calibrated offset).  The
// interval T between two accepted touch-downs gives a frequency 2π/T, filtered with
// td_freq_gain into Ω_c (Ω is nudged along too, so the oscillator stays in lock).  With
// touch-downs the phase is thus a reset clock running at the interval frequency, free of the
// oscillator's transients; without them (none for two strides) Ω_c = Ω, δ keeps its last value
// (initially initial_offset) and φ follows the roll alone through K_φ.  Contact edges within
// refractory × period of an accepted touch-down (bounces) and the contact level at the first
// update are not touch-downs; intervals outside 0.6–1.6 periods (a missed touch-down) do not
// change the frequency.
//
// Phase convention: that of gait/wcpg.h for the reference leg — φ ∈ [0, 2π), 0 = touch-down,
// advancing uniformly at 2πf.  LegPhase() adds the gait's pattern offsets for the other legs.
#pragma once

#include <array>
#include <string>

#include "gait/wcpg.h"
#include "lib/error.h"

namespace gaitlab {

/// Settings of the phase estimator. Field docs (units, meaning): VisitFields, which --help and
/// errors print.
struct PhaseEstimatorParams {
  double f0 = 1.9;
  double f_min = 0.3;
  double f_max = 5.0;
  int harmonics = 3;
  double phase_gain = 20.0;
  double freq_gain = 50.0;
  double learn_rate = 8.0;
  double amplitude_time = 0.5;
  double min_amplitude = 1e-3;
  int reference_leg = 0;
  double touchdown_phase = 0.0;
  double reset_gain = 1.0;
  double offset_gain = 0.5;
  double pull_gain = 0.5;
  double td_freq_gain = 0.8;
  double refractory = 0.5;
  double initial_offset = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("f0", f0, "Hz, initial frequency guess");
    v("f_min", f_min, "Hz, lower clamp of the frequency estimate");
    v("f_max", f_max, "Hz, upper clamp of the frequency estimate");
    v("harmonics", harmonics, "Fourier terms of the roll model, 1..8");
    v("phase_gain", phase_gain, "1/s, phase coupling K_theta");
    v("freq_gain", freq_gain, "1/s^2, frequency adaptation K_Omega");
    v("learn_rate", learn_rate, "1/s, learning rate of the Fourier model");
    v("amplitude_time", amplitude_time, "s, time constant of the running RMS of the roll");
    v("min_amplitude", min_amplitude, "rad, floor of the amplitude normaliser");
    v("reference_leg", reference_leg, "leg whose touch-downs reset the phase (0=LF..3=RH)");
    v("touchdown_phase", touchdown_phase, "rad, gait phase at a reference-leg touch-down");
    v("reset_gain", reset_gain, "fraction of the phase error removed at a touch-down");
    v("offset_gain", offset_gain, "fraction of the roll-offset error removed per touch-down");
    v("pull_gain", pull_gain, "1/s, pull of the phase toward the roll oscillator");
    v("td_freq_gain", td_freq_gain, "fraction of (2pi/T - Omega) applied per touch-down interval, [0, 1]");
    v("refractory", refractory, "contact edges closer than this x period are ignored");
    v("initial_offset", initial_offset, "rad, roll-to-gait phase offset before any touch-down");
  }
  /// False (naming the field) for non-finite values, f0 outside [f_min, f_max], f_min ≤ 0,
  /// harmonics ∉ [1, 8], non-positive gains or times, reset_gain or offset_gain ∉ (0, 1],
  /// pull_gain < 0, td_freq_gain or
  /// refractory ∉ [0, 1], reference_leg ∉ [0, 3].
  bool IsValid(std::string* why) const;
};

class PhaseEstimator {
 public:
  /// Throws Error naming the field if the parameters are invalid.
  explicit PhaseEstimator(const PhaseEstimatorParams& params = {});
  const PhaseEstimatorParams& params() const { return params_; }

  /// Back to the initial guess: θ = φ = 0 + δ, Ω = 2π f0, empty model, δ = initial_offset.
  void Reset();

  /// One control tick: `roll` (rad, trunk roll in the horizontal frame) and the measured contact
  /// of the reference leg.  A rising edge of `contact` (outside the refractory window) is a
  /// touch-down.  dt > 0 s.  Does not allocate.
  void Update(double dt, double roll, bool contact);

  /// rad in [0, 2π): gait phase of the reference leg.
  double phase() const { return phase_; }
  /// Hz, stride frequency estimate: from the touch-down intervals while touch-downs arrive
  /// (at least every two strides), from the roll oscillator otherwise.
  double frequency() const;
  /// Gait phase of `leg` for `gait` (the pattern offsets of GaitPhaseOffsets applied).
  double LegPhase(int leg, Gait gait = Gait::kTrot) const;

  double oscillator_phase() const { return theta_; }  ///< θ, rad in [0, 2π)
  double oscillator_frequency() const { return omega_ / 6.283185307179586; }  ///< Ω/2π, Hz
  double offset() const { return delta_; }            ///< δ, rad
  double amplitude() const;                           ///< A, rad
  int touchdowns() const { return touchdowns_; }      ///< accepted touch-downs since Reset()

 private:
  static constexpr int kMaxHarmonics = 8;
  PhaseEstimatorParams params_;
  double t_ = 0;
  double theta_ = 0, omega_ = 0, delta_ = 0, phase_ = 0;
  double a0_ = 0, ms_ = 0;  // model mean; running mean square of (y − a_0)
  std::array<double, kMaxHarmonics + 1> a_{}, b_{};
  double ClockRate() const { return omega_td_ > 0 ? omega_td_ : omega_; }
  double omega_td_ = 0;  // rad/s, from touch-down intervals (0: none recently)
  bool prev_contact_ = false, first_update_ = true;
  double last_td_ = -1;  // s, time of the last accepted touch-down (< 0: none)
  int touchdowns_ = 0;
};

}  // namespace gaitlab
