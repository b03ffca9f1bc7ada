#include "learn/trot_cost.h"

#include <algorithm>
#include <cmath>

namespace gaitlab {

namespace {
constexpr double kZeroSpeedReference = 0.1;  // m/s, J_speed = |v| / this when the target is 0
constexpr double kMinSteadyTime = 0.5;       // s, below this a fallen run's terms are not measured
}  // namespace

bool TrotCostWeights::IsValid(std::string* why) const {
  const std::pair<const char*, double> fields[] = {{"speed", speed},     {"energy", energy},
                                                   {"joint_limits", joint_limits}, {"torques", torques},
                                                   {"pitch_roll", pitch_roll}, {"fall", fall},
                                                   {"cpg0", cpg0},       {"control", control}};
  for (const auto& [name, value] : fields) {
    if (!std::isfinite(value) || value < 0) {
      if (why) *why = std::string(name) + " must be finite and >= 0";
      return false;
    }
  }
  return true;
}

TrotCostWeights TrotCostWeights::Normalised(const TrotCostTerms& t, double fall_penalty, const TrotCostFloors& f) {
  Require(std::isfinite(fall_penalty) && fall_penalty >= 0, "fall_penalty must be finite and >= 0");
  Require(!t.fell, "the initial policy fell (or its simulation failed): its rollout cannot normalise the cost");
  TrotCostWeights w;
  w.speed = 1 / std::max(t.speed, f.speed);
  w.energy = 1 / std::max(t.energy, f.energy);
  w.joint_limits = 1 / std::max(t.joint_limits, f.joint_limits);
  w.torques = 1 / std::max(t.torques, f.torques);
  w.pitch_roll = 1 / std::max(t.pitch_roll, f.pitch_roll);
  w.control = 1 / std::max(t.control, f.control);
  w.cpg0 = 0;
  const TrotCost c0 = WeighCost(t, w);
  w.fall = fall_penalty * c0.total;
  return w;
}

TrotCostTerms TermsFromSummary(const TrotSummary& s, double target_speed, double episode, double settle_time,
                               const TrotCostTerms* fallback) {
  TrotCostTerms t;
  const double steady = s.sim_time - settle_time;
  const bool failed = s.fell || s.status != StepStatus::kOk;
  t.fell = failed;
  if (failed) t.fall = 1 + std::clamp((episode - s.sim_time) / episode, 0.0, 1.0);
  if (!TermsMeasurable(s, settle_time)) {
    if (fallback) CopyMeasuredTerms(*fallback, &t);
    return t;
  }
  Require(steady > 0, "TermsFromSummary: the run has no steady part (settle_time >= duration)");
  t.speed = target_speed > 1e-9 ? std::abs(1 - s.mean_speed / target_speed)
                                : std::abs(s.mean_speed) / kZeroSpeedReference;
  // A run that stands still (or walks backward) has no finite energy per distance: use the energy
  // per metre it should have covered, which is at least as large.
  const double weight_distance = s.distance > 1e-3 ? s.distance : std::max(1e-3, target_speed * steady);
  t.energy = std::isfinite(s.cot) && s.distance > 1e-3 ? s.cot : s.energy / (s.weight * weight_distance);
  t.joint_limits = s.joint_limit_cost / steady;
  t.torques = s.torque_sq / steady;
  t.pitch_roll = s.pitch_roll_var;
  return t;
}

bool TermsMeasurable(const TrotSummary& s, double settle_time) {
  const bool failed = s.fell || s.status != StepStatus::kOk;
  return !failed || (s.sim_time - settle_time >= kMinSteadyTime && std::isfinite(s.cot));
}

void CopyMeasuredTerms(const TrotCostTerms& from, TrotCostTerms* t) {
  t->speed = from.speed;
  t->energy = from.energy;
  t->joint_limits = from.joint_limits;
  t->torques = from.torques;
  t->pitch_roll = from.pitch_roll;
}

double GainControlCost(const std::vector<double>& gains, const std::vector<double>& reference) {
  Require(gains.size() == reference.size(), "control cost: " + std::to_string(gains.size()) + " gains against " +
                                                std::to_string(reference.size()) + " reference gains");
  double c = 0;
  for (size_t j = 0; j < gains.size(); ++j) c += (gains[j] / reference[j]) * (gains[j] / reference[j]);
  return 0.5 * c;
}

TrotCost WeighCost(const TrotCostTerms& t, const TrotCostWeights& w) {
  TrotCost c;
  c.raw = t;
  c.speed = w.speed * t.speed;
  c.energy = w.energy * t.energy;
  c.joint_limits = w.joint_limits * t.joint_limits;
  c.torques = w.torques * t.torques;
  c.pitch_roll = w.pitch_roll * t.pitch_roll;
  c.fall = w.fall * t.fall;
  c.cpg0 = w.cpg0;
  c.control = w.control * t.control;
  const double phi_wcpg = c.speed + c.energy + c.joint_limits;
  const double phi_gain = c.torques + phi_wcpg;
  const double terminal_wcpg = c.cpg0 + c.fall;
  const double terminal_gain = c.pitch_roll + terminal_wcpg;
  c.wcpg = phi_wcpg + terminal_wcpg + c.control;
  c.total = phi_gain + terminal_gain + c.control;
  return c;
}

Json ToJson(const TrotCostTerms& t) {
  return Json{{"speed", t.speed},           {"energy", t.energy},   {"joint_limits", t.joint_limits},
              {"torques", t.torques},       {"pitch_roll", t.pitch_roll}, {"fall", t.fall},
              {"control", t.control},       {"fell", t.fell}};
}

Json ToJson(const TrotCost& c) {
  return Json{{"speed", c.speed},     {"energy", c.energy},   {"joint_limits", c.joint_limits},
              {"torques", c.torques}, {"pitch_roll", c.pitch_roll}, {"fall", c.fall},
              {"cpg0", c.cpg0},       {"control", c.control}, {"wcpg", c.wcpg},
              {"total", c.total},     {"raw", ToJson(c.raw)}};
}

}  // namespace gaitlab
