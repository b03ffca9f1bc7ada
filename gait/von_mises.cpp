#include "gait/von_mises.h"
#include "lib/math.h"

#include <algorithm>
#include <cmath>

namespace gaitlab {
namespace {


// Width without argument checks (N ≥ 2, ι ∈ (0, 1) assumed); 0 for degenerate input so that an
// invalid gain still evaluates (to the mean weight) until IsValid() reports it.
double WidthOrZero(int n, double iota) {
  if (n < 2 || !(iota > 0 && iota < 1)) return 0;
  return std::log(iota) / (std::cos(kPi / n) - 1);
}

}  // namespace

double VonMisesWidth(int n_bases, double intersection) {
  Require(n_bases >= 2, "Von Mises bases: need at least 2 bases, got " + std::to_string(n_bases));
  Require(intersection > 0 && intersection < 1,
          "Von Mises bases: intersection height must lie in (0, 1)");
  return WidthOrZero(n_bases, intersection);
}

PhaseScheduledGain::PhaseScheduledGain(int n_bases, double intersection, double value)
    : weights_(static_cast<size_t>(std::max(0, n_bases)), value),
      intersection_(intersection),
      h_(VonMisesWidth(n_bases, intersection)) {
  Require(std::isfinite(value), "PhaseScheduledGain: value must be finite");
}

PhaseScheduledGain::PhaseScheduledGain(std::vector<double> weights, double intersection)
    : weights_(std::move(weights)),
      intersection_(intersection),
      h_(WidthOrZero(static_cast<int>(weights_.size()), intersection)) {}

double PhaseScheduledGain::centre(int i) const { return kTwoPi * i / size(); }

void PhaseScheduledGain::set_weights(const std::vector<double>& weights) {
  Require(weights.size() == weights_.size(),
          "PhaseScheduledGain: expected " + std::to_string(weights_.size()) + " weights, got " +
              std::to_string(weights.size()));
  weights_ = weights;
}

// Every ψ_i lies in (0, 1] and the nearest centre is within π/N, so Σψ ≥ ι > 0: the division
// is safe for any width.
double PhaseScheduledGain::Evaluate(double phase) const {
  const int n = size();
  if (n == 0) return 0;
  double num = 0, den = 0;
  for (int i = 0; i < n; ++i) {
    const double psi = std::exp(h_ * (std::cos(phase - kTwoPi * i / n) - 1));
    num += weights_[i] * psi;
    den += psi;
  }
  return num / den;
}

void PhaseScheduledGain::Activations(double phase, double* out) const {
  const int n = size();
  double den = 0;
  for (int i = 0; i < n; ++i) {
    out[i] = std::exp(h_ * (std::cos(phase - kTwoPi * i / n) - 1));
    den += out[i];
  }
  for (int i = 0; i < n; ++i) out[i] /= den;
}

PhaseScheduledGain PhaseScheduledGain::SwingStance(double swing, double stance, double duty,
                                                   int n_bases, double intersection) {
  Require(std::isfinite(swing) && std::isfinite(stance),
          "PhaseScheduledGain::SwingStance: gains must be finite");
  Require(duty > 0 && duty < 1, "PhaseScheduledGain::SwingStance: duty must lie in (0, 1)");
  PhaseScheduledGain g(n_bases, intersection, 0.0);
  // Each weight takes the value of the phase its centre lies in; a centre exactly on a switch
  // (c_0 is always on touch-down) takes the mean, which centres that switch on it.
  const double lift_off = kTwoPi * duty, tol = 1e-9;
  for (int i = 0; i < g.size(); ++i) {
    const double c = g.centre(i);
    if (c < tol || std::abs(c - lift_off) < tol)
      g.weights_[i] = 0.5 * (swing + stance);
    else
      g.weights_[i] = c < lift_off ? stance : swing;
  }
  return g;
}

// ---------------------------------------------------------------------------------------------

const char* JointGroupName(int group) {
  static const char* const kNames[kNumJointGroups] = {"HAA", "HFE", "KFE"};
  return (group >= 0 && group < kNumJointGroups) ? kNames[group] : "?";
}

GainPolicy GainPolicy::RcfDefaults(double duty, int n_bases, double intersection) {
  // RCF hyq_sim_options: swing Kp 300/300/300, Kd 12/8/6; stance Kp 200/100/100, Kd 10/8/6.
  constexpr double kKpSwing[kNumJointGroups] = {300, 300, 300};
  constexpr double kKdSwing[kNumJointGroups] = {12, 8, 6};
  constexpr double kKpStance[kNumJointGroups] = {200, 100, 100};
  constexpr double kKdStance[kNumJointGroups] = {10, 8, 6};
  GainPolicy p = GainPolicy(Uninitialised{});
  for (int g = 0; g < kNumJointGroups; ++g) {
    p.kp[g] = PhaseScheduledGain::SwingStance(kKpSwing[g], kKpStance[g], duty, n_bases, intersection);
    p.kd[g] = PhaseScheduledGain::SwingStance(kKdSwing[g], kKdStance[g], duty, n_bases, intersection);
  }
  return p;
}

void GainPolicy::Evaluate(double phase, JointGains* out) const {
  constexpr int kMaxBases = 64;
  const int n = n_bases();
  double act_stack[kMaxBases];
  if (n > kMaxBases || n == 0) {  // unusual sizes: per-gain evaluation (still no allocation)
    for (int g = 0; g < kNumJointGroups; ++g) {
      out->kp[g] = kp[g].Evaluate(phase);
      out->kd[g] = kd[g].Evaluate(phase);
    }
    return;
  }
  kp[0].Activations(phase, act_stack);
  for (int g = 0; g < kNumJointGroups; ++g) {
    const auto& wp = kp[g].weights();
    const auto& wd = kd[g].weights();
    double sp = 0, sd = 0;
    for (int i = 0; i < n; ++i) {
      sp += wp[i] * act_stack[i];
      sd += wd[i] * act_stack[i];
    }
    out->kp[g] = sp;
    out->kd[g] = sd;
  }
}

std::vector<double> GainPolicy::Flatten() const {
  std::vector<double> theta;
  theta.reserve(FlatSize());
  for (const auto* set : {&kp, &kd})
    for (const auto& g : *set) theta.insert(theta.end(), g.weights().begin(), g.weights().end());
  theta.insert(theta.end(), {kp_roll, kd_roll, kp_pitch, kd_pitch});
  return theta;
}

void GainPolicy::Unflatten(const std::vector<double>& theta) {
  Require(static_cast<int>(theta.size()) == FlatSize(),
          "GainPolicy::Unflatten: expected " + std::to_string(FlatSize()) + " values (6 x " +
              std::to_string(n_bases()) + " weights + 4 trunk gains), got " +
              std::to_string(theta.size()));
  const int n = n_bases();
  size_t k = 0;
  std::vector<double> w(n);
  for (auto* set : {&kp, &kd})
    for (auto& g : *set) {
      for (int i = 0; i < n; ++i) w[i] = theta[k++];
      g.set_weights(w);
    }
  kp_roll = theta[k++];
  kd_roll = theta[k++];
  kp_pitch = theta[k++];
  kd_pitch = theta[k++];
}

std::vector<std::string> GainPolicy::FlatNames() const {
  static const char* const kGroups[kNumJointGroups] = {"haa", "hfe", "kfe"};
  std::vector<std::string> names;
  for (const char* kind : {"kp", "kd"})
    for (int g = 0; g < kNumJointGroups; ++g)
      for (int i = 0; i < n_bases(); ++i)
        names.push_back(std::string(kind) + "_" + kGroups[g] + "[" + std::to_string(i) + "]");
  for (const char* s : {"kp_roll", "kd_roll", "kp_pitch", "kd_pitch"}) names.push_back(s);
  return names;
}

bool GainPolicy::IsValid(std::string* why) const {
  static const char* const kGroups[kNumJointGroups] = {"haa", "hfe", "kfe"};
  const int n = kp[0].size();
  const double iota = kp[0].intersection();
  for (int set = 0; set < 2; ++set)
    for (int g = 0; g < kNumJointGroups; ++g) {
      const PhaseScheduledGain& gain = set == 0 ? kp[g] : kd[g];
      const std::string name = std::string(set == 0 ? "kp_" : "kd_") + kGroups[g];
      if (gain.size() < 2) return Fail(why, name + " needs at least 2 weights");
      if (gain.size() != n)
        return Fail(why, name + " has " + std::to_string(gain.size()) + " weights, kp_haa has " +
                             std::to_string(n) + " (all gains share the bases)");
      if (gain.intersection() != iota)
        return Fail(why, name + " uses a different basis width from kp_haa");
      for (double w : gain.weights())
        if (!std::isfinite(w) || w < 0) return Fail(why, name + " weights must be finite and >= 0");
    }
  if (!(iota > 0 && iota < 1)) return Fail(why, "basis intersection height must lie in (0, 1)");
  const std::pair<const char*, double> trunk[] = {
      {"kp_roll", kp_roll}, {"kd_roll", kd_roll}, {"kp_pitch", kp_pitch}, {"kd_pitch", kd_pitch}};
  for (const auto& [name, value] : trunk)
    if (!std::isfinite(value) || value < 0) return Fail(why, std::string(name) + " must be finite and >= 0");
  return true;
}

}  // namespace gaitlab
