// The cost of a trot rollout, as Pontón et al. 2014 (§III) define it, and the parameter vector
// PI2 explores.
//
// Terms (raw, per rollout, over the steady part of the episode, i.e. after TrotRunOptions::
// settle_time; each integral is divided by the steady duration so that the episode length does
// not change the scale):
//   J_speed   = |1 - v / v_d|          v = mean forward speed, v_d = the target speed (for v_d = 0:
//                                      |v| / 0.1 m/s).  The seed's integrand is 1 - v/v_d; its time
//                                      average is 1 - mean(v)/v_d, and the absolute value keeps
//                                      running faster than asked from being rewarded.
//   J_energy  = sum_i |w_i tau_i| dt / (m g distance)   (the seed's energy per distance, divided
//                                      by the weight: the cost of transport)
//   J_joint   = mean over time of sum_i exp(-d_i^2 / (2 s_i^2)), d_i = distance of joint i to its
//                                      nearer limit, s_i = 5% of its range (the seed's Gaussian
//                                      N(limit - joint_i, s^2) without its constant factor)
//   J_torques = mean over time of sum_i tau_i^2                          (Nm^2)
//   Var       = var(pitch) + var(roll)                                   (rad^2)
//   J_fall    = 1 + the fraction of the episode lost, if the robot fell or the simulation
//               diverged; else 0
//   control   = 1/2 theta_g^T R theta_g over the GAIN set, R = diag(1 / theta_0^2): the seed's
//               control cost, here in units of the initial gains (penalises high impedance)
//
//   phi_wcpg  = c_s J_speed + c_e J_energy + c_j J_joint
//   phi_gain  = c_t J_torques + phi_wcpg
//   Phi_wcpg  = c_cpg0 + c_fall J_fall
//   Phi_gain  = c_pr Var + Phi_wcpg
//   cost for the WCPG update: phi_wcpg + Phi_wcpg (+ control);  for the GAIN update and the
//   total: phi_gain + Phi_gain + c_u control.
//
// Weights (TrotCostWeights::Normalised): every c_x = 1 / (its term in the initial policy's
// noiseless rollout), floored so that a term that happens to start near zero does not get an
// enormous weight; so every objective starts at 1, as the seed chooses them ("the same order of
// magnitude").  c_fall = fall_penalty x the initial total; c_cpg0 = 0 (a constant, it changes no
// PI2 weight; kept for the seed's form).  The weights are then frozen for the whole run.
//
// A fall early in the episode leaves little or no steady part to measure; its terms are then the
// initial policy's (weighted 1 each) so that a fall is never cheaper than the initial policy.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gait/trot_sim.h"
#include "lib/config.h"

namespace gaitlab {

/// The raw terms of one rollout (see the header comment).
struct TrotCostTerms {
  double speed = 0;        ///< J_speed, dimensionless
  double energy = 0;       ///< J_energy, cost of transport
  double joint_limits = 0; ///< J_joint, mean over time of the summed Gaussians
  double torques = 0;      ///< J_torques, Nm^2
  double pitch_roll = 0;   ///< Var(pitch) + Var(roll), rad^2
  double fall = 0;         ///< J_fall
  double control = 0;      ///< 1/2 theta_g^T R theta_g
  bool fell = false;
};

/// Every field, in order (lib/archive.h: what crosses between MPI ranks).
template <class A>
void Archive(A& a, TrotCostTerms& t) {
  a(t.speed, t.energy, t.joint_limits, t.torques, t.pitch_roll, t.fall, t.control, t.fell);
}

/// Floors of the normalisation (the weight of a term is 1 / max(initial term, floor)).  The RCF
/// default misses its speed by 8% or more at every learned speed of the shipped tables, well above
/// the speed error's floor.  With trot.speed_loop it holds its speed to a fraction of a per cent,
/// the weight becomes 1 / 0.02 = 50, and the ~1% by which a 6 s episode's residual varies between
/// neighbouring policies outweighs the other terms (README, "Speed loop").
struct TrotCostFloors {
  double speed = 0.02, energy = 0.05, joint_limits = 0.01, torques = 100.0, pitch_roll = 1e-5, control = 1e-3;
};

/// The c_x of the seed's cost.
struct TrotCostWeights {
  double speed = 1, energy = 1, joint_limits = 1, torques = 1, pitch_roll = 1, fall = 60, cpg0 = 0, control = 1;

  template <class V>
  void VisitFields(V& v) {
    v("speed", speed, "c_s, weight of the speed-tracking term");
    v("energy", energy, "c_e, weight of the energy-per-distance term (CoT)");
    v("joint_limits", joint_limits, "c_j, weight of the joint-limit proximity term");
    v("torques", torques, "c_t, weight of the squared-torque term (1/Nm^2)");
    v("pitch_roll", pitch_roll, "c_pr, weight of the pitch/roll variance (1/rad^2)");
    v("fall", fall, "weight of J_fall");
    v("cpg0", cpg0, "c_cpg0, constant terminal cost of the WCPG set");
    v("control", control, "weight of the control cost 1/2 theta^T R theta");
  }
  bool IsValid(std::string* why) const;

  /// Each weight = 1 / max(initial term, floor); fall = fall_penalty x the initial total (the six
  /// weighted terms, i.e. 6 when no term hit its floor).
  static TrotCostWeights Normalised(const TrotCostTerms& initial, double fall_penalty,
                                    const TrotCostFloors& floors = {});
};

/// The weighted cost of one rollout, term by term.
struct TrotCost {
  TrotCostTerms raw;
  double speed = 0, energy = 0, joint_limits = 0, torques = 0, pitch_roll = 0, fall = 0, cpg0 = 0, control = 0;
  double wcpg = 0;   ///< phi_wcpg + Phi_wcpg + control: the cost of the WCPG update
  double total = 0;  ///< phi_gain + Phi_gain + control: the cost of the GAIN update and the total
};

/// Raw terms from a run's summary.  `episode` is the requested duration (s) and `fallback` the
/// terms used for a fall with less than 0.5 s of steady part (normally the initial rollout's).
TrotCostTerms TermsFromSummary(const TrotSummary& s, double target_speed, double episode, double settle_time,
                               const TrotCostTerms* fallback = nullptr);

/// False for a failed run whose steady part is too short (< 0.5 s) or yields no cost of transport:
/// its terms are then taken from the fallback.
bool TermsMeasurable(const TrotSummary& s, double settle_time);

/// Copies the five measured terms (speed ... pitch_roll) of `from` into *t, leaving fall, control
/// and fell: how an unmeasurable rollout takes the initial policy's terms.
void CopyMeasuredTerms(const TrotCostTerms& from, TrotCostTerms* t);

/// The control cost 1/2 sum_j (g_j / g0_j)^2 of gains g against reference gains g0 (the initial
/// policy's for the learner, the RCF default's for an evaluation).  Throws Error if the sizes differ.
double GainControlCost(const std::vector<double>& gains, const std::vector<double>& reference);

/// Weighted terms and totals.
TrotCost WeighCost(const TrotCostTerms& terms, const TrotCostWeights& w);

Json ToJson(const TrotCostTerms& t);
Json ToJson(const TrotCost& c);

}  // namespace gaitlab
