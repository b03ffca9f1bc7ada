// Speed model: loading learned policies, the four group GPs, clamped predictions, fit summary, JSON.
#include "learn/speed_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "lib/format.h"
#include "lib/io.h"
#include "lib/json.h"
#include "learn/trot_cost.h"

namespace gaitlab {
namespace {

constexpr const char* kFormat = "gaitlab-speed-model";
constexpr int kVersion = 2;  // 2: replicates, a model per group, sd of a new policy
constexpr const char* kLearnedWcpg[] = {"H", "L", "d", "f", "V"};
constexpr int kNumLearnedWcpg = 5;
constexpr double kSameSpeed = 1e-9;  // m/s: two learned speeds closer than this are the same speed

// First parameter index of each group for N bases (size kNumSpeedGroups + 1).
std::vector<int> GroupBegin(int n_bases) {
  return {0, kNumLearnedWcpg, kNumLearnedWcpg + 3 * n_bases, kNumLearnedWcpg + 6 * n_bases,
          kNumLearnedWcpg + 6 * n_bases + 4};
}

// The regressed values of a policy, SpeedParameterNames() order.
std::vector<double> Values(const TrotPolicy& p) {
  std::vector<double> v = {p.wcpg.H, p.wcpg.L, p.wcpg.d, p.wcpg.f, p.wcpg.V};
  const std::vector<double> g = p.gains.Flatten();
  v.insert(v.end(), g.begin(), g.end());
  return v;
}

// Every WcpgParams field but the learned five.
Json FixedWcpg(const WcpgParams& w) {
  Json j = ToJson(w);
  for (const char* name : kLearnedWcpg) j.erase(name);
  return j;
}

// Pooled within-speed variance of column d over the replicate blocks (0 when there are none).
double ReplicateVariance(const Eigen::MatrixXd& targets, Eigen::Index d,
                         const std::vector<std::vector<Eigen::Index>>& blocks) {
  double ss = 0.0;
  Eigen::Index dof = 0;
  for (const auto& b : blocks) {
    if (b.size() < 2) continue;
    double mean = 0.0;
    for (Eigen::Index i : b) mean += targets(i, d);
    mean /= static_cast<double>(b.size());
    for (Eigen::Index i : b) ss += (targets(i, d) - mean) * (targets(i, d) - mean);
    dof += static_cast<Eigen::Index>(b.size()) - 1;
  }
  return dof > 0 ? ss / static_cast<double>(dof) : 0.0;
}

// A candidate's figures from its leave-one-speed-out result: the score (RMS over the fitted
// outputs of LOO RMSE / spread) and the calibration (RMS over outputs and rows of error / sd).
void ScoreLoo(const GaussianProcess& gp, const GpLooResult& loo, double* score, double* calibration) {
  double s2 = 0.0, z2 = 0.0;
  int outputs = 0;
  Eigen::Index rows = 0;
  for (int d = 0; d < gp.num_outputs(); ++d) {
    if (gp.constant_output(d)) continue;
    const double rel = loo.rmse[d] / gp.target_scale()[d];
    s2 += rel * rel;
    ++outputs;
    for (Eigen::Index i = 0; i < loo.residual.rows(); ++i) {
      z2 += loo.residual(i, d) * loo.residual(i, d) / loo.variance(i, d);
      ++rows;
    }
  }
  *score = outputs > 0 ? std::sqrt(s2 / outputs) : 0.0;
  *calibration = rows > 0 ? std::sqrt(z2 / static_cast<double>(rows)) : 0.0;
}

}  // namespace

const char* SpeedModelKindName(SpeedModelKind kind) {
  switch (kind) {
    case SpeedModelKind::kConstant: return "constant";
    case SpeedModelKind::kLinear: return "linear";
    case SpeedModelKind::kGp: return "gp";
  }
  throw Error("no speed-model kind " + std::to_string(static_cast<int>(kind)));
}

SpeedModelKind SpeedModelKindFromName(const std::string& name, const std::string& where) {
  for (int k = 0; k < kNumSpeedModelKinds; ++k) {
    if (name == SpeedModelKindName(static_cast<SpeedModelKind>(k))) return static_cast<SpeedModelKind>(k);
  }
  throw Error(where + ": unknown model '" + name + "' (constant, linear or gp)");
}

const char* SpeedGroupName(int group) {
  static const char* const kNames[kNumSpeedGroups] = {"wcpg", "kp", "kd", "trunk"};
  Require(group >= 0 && group < kNumSpeedGroups, "no speed-model group " + std::to_string(group));
  return kNames[group];
}

std::vector<std::string> SpeedParameterNames(int n_bases) {
  std::vector<std::string> names(std::begin(kLearnedWcpg), std::end(kLearnedWcpg));
  const std::vector<std::string> gains = GainPolicy::RcfDefaults(0.4, n_bases).FlatNames();
  names.insert(names.end(), gains.begin(), gains.end());
  return names;
}

TrotPolicy PolicyFromValues(const std::vector<double>& values, const Json& fixed_wcpg, int n_bases,
                            double intersection, const std::string& source) {
  Require(n_bases >= 2, source + ": n_bases must be >= 2 (got " + std::to_string(n_bases) + ")");
  const int expected = GroupBegin(n_bases).back();
  Require(static_cast<int>(values.size()) == expected,
          source + ": " + std::to_string(values.size()) + " parameter values for " + std::to_string(n_bases) +
              " bases (expected " + std::to_string(expected) + ")");
  TrotPolicy p;
  try {
    FromJson(fixed_wcpg, "wcpg", &p.wcpg);
    p.wcpg.H = values[0];
    p.wcpg.L = values[1];
    p.wcpg.d = values[2];
    p.wcpg.f = values[3];
    p.wcpg.V = values[4];
    p.wcpg.Validate();
    p.gains = GainPolicy::RcfDefaults(0.4, n_bases, intersection);
    p.gains.Unflatten(std::vector<double>(values.begin() + kNumLearnedWcpg, values.end()));
    RequireValid(p.gains, "gains");
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  return p;
}

// ---- loading and validating the learned policies ----

void ValidateLearnedPolicies(const std::vector<LearnedPolicy>& policies) {
  Require(policies.size() >= 2, "the speed model needs policies learned at >= 2 speeds, got " +
                                    std::to_string(policies.size()) + " polic" + (policies.size() == 1 ? "y" : "ies") +
                                    (policies.empty() ? "" : " (" + policies[0].source + ")"));
  const LearnedPolicy& first = policies[0];
  const Json first_fixed = FixedWcpg(first.policy.wcpg);
  const std::vector<std::string> first_names = first.policy.gains.FlatNames();
  for (const LearnedPolicy& lp : policies) {
    const std::string& src = lp.source;
    Require(std::isfinite(lp.speed) && lp.speed >= 0,
            src + ": speed must be a finite number >= 0 m/s (got " + FormatNumber(lp.speed) + ")");
    const std::vector<double> values = Values(lp.policy);
    const std::vector<std::string> names = SpeedParameterNames(lp.policy.gains.n_bases());
    for (size_t k = 0; k < values.size(); ++k) {
      Require(std::isfinite(values[k]), src + ": parameter '" + names[k] + "' is not finite (" + FormatNumber(values[k]) + ")");
    }
    RequireValid(lp.policy.wcpg, src + ": invalid wcpg");
    RequireValid(lp.policy.gains, src + ": invalid gains");
    if (&lp == &first) continue;
    const std::string pair = first.source + " and " + src;
    Require(lp.policy.gains.n_bases() == first.policy.gains.n_bases() && lp.policy.gains.FlatNames() == first_names,
            "mismatched parameter sets: " + first.source + " has " + std::to_string(first.policy.gains.n_bases()) +
                " Von Mises bases per gain, " + src + " has " + std::to_string(lp.policy.gains.n_bases()));
    Require(lp.policy.gains.kp[0].intersection() == first.policy.gains.kp[0].intersection(),
            "mismatched parameter sets: " + pair + " use different Von Mises basis widths");
    const Json fixed = FixedWcpg(lp.policy.wcpg);
    for (auto it = first_fixed.begin(); it != first_fixed.end(); ++it) {
      Require(fixed.contains(it.key()) && fixed.at(it.key()) == it.value(),
              "mismatched parameter sets: " + pair + " differ in wcpg." + it.key() + " (" + it.value().dump() +
                  " vs " + (fixed.contains(it.key()) ? fixed.at(it.key()).dump() : "missing") +
                  "); only H, L, d, f, V may change with speed");
    }
  }
  std::vector<const LearnedPolicy*> sorted;
  for (const LearnedPolicy& lp : policies) sorted.push_back(&lp);
  std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->speed < b->speed; });
  // Policies at one speed are replicates (their scatter measures the learning noise); a trend over
  // speed needs two speeds.
  bool distinct = false;
  for (size_t i = 1; i < sorted.size(); ++i) distinct = distinct || sorted[i]->speed - sorted[0]->speed > kSameSpeed;
  Require(distinct, "the speed model needs policies learned at >= 2 distinct speeds: every policy is for " +
                        FormatNumber(sorted[0]->speed) + " m/s (" + sorted[0]->source + " ... " + sorted.back()->source + ")");
}

std::vector<LearnedPolicy> LoadLearnedPolicies(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  Require(fs::is_directory(dir, ec), dir + ": not a directory of learned policies");
  // (path, required): DIR/*/policy.json must be policies; DIR/*.json may be something else.
  std::vector<std::pair<std::string, bool>> candidates;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const fs::path nested = e.path() / "policy.json";
    if (e.is_directory() && fs::is_regular_file(nested)) candidates.emplace_back(nested.string(), true);
    if (e.is_regular_file() && e.path().extension() == ".json") candidates.emplace_back(e.path().string(), false);
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<LearnedPolicy> out;
  for (const auto& [path, required] : candidates) {
    const Json j = ReadJsonFile(path);
    const bool is_policy = j.is_object() && j.contains("wcpg") && j.contains("gains");
    if (!is_policy) {
      Require(!required, path + ": not a policy (an object with 'wcpg' and 'gains')");
      continue;
    }
    Require(j.contains("speed"), path + ": no top-level 'speed' (m/s, the speed the policy was learned for)");
    Require(j["speed"].is_number(), path + ": 'speed' must be a number (m/s), got " + j["speed"].dump());
    LearnedPolicy lp;
    lp.speed = j["speed"].get<double>();
    lp.source = path;
    try {
      lp.policy.FromJsonValue(j, path);
    } catch (const Error& e) {
      const std::string what = e.what();
      throw Error(what.rfind(path, 0) == 0 ? what : path + ": " + what);
    }
    out.push_back(std::move(lp));
  }
  Require(out.size() >= 2, dir + ": the speed model needs policies learned at >= 2 speeds, found " +
                               std::to_string(out.size()) + " (DIR/*/policy.json or DIR/*.json with a 'speed')");
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.speed < b.speed; });
  ValidateLearnedPolicies(out);
  return out;
}

Json PolicyScreen::ToJson() const {
  return Json{{"source", source}, {"speed", speed}, {"kept", kept}, {"reason", reason}};
}

namespace {
// The verdict on one policy from the learn.json beside its file (kept when there is none, or no
// validation in it).
PolicyScreen Verdict(const LearnedPolicy& lp) {
  PolicyScreen s;
  s.source = lp.source;
  s.speed = lp.speed;
  const std::filesystem::path learn = std::filesystem::path(lp.source).parent_path() / "learn.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(learn, ec)) return s;
  const std::string where = learn.string();
  const Json j = ReadJsonFile(where);
  if (!j.is_object() || !j.contains("validation") || !j["validation"].is_object()) return s;
  const Json& v = j["validation"];
  auto field = [&](const char* run, const char* name) -> const Json& {
    Require(v.contains(run) && v[run].is_object() && v[run].contains(name),
            where + ": validation." + run + "." + name + " missing");
    return v[run][name];
  };
  Require(field("learned", "fell").is_boolean() && field("learned", "speed_error").is_number() &&
              field("initial", "speed_error").is_number(),
          where + ": validation.learned.fell must be a boolean and validation.*.speed_error numbers");
  const double duration = v.contains("duration") && v["duration"].is_number() ? v["duration"].get<double>() : 0;
  const std::string run = "its " + FormatNumber(duration) + " s validation";
  const double learned = field("learned", "speed_error").get<double>();
  const double initial = field("initial", "speed_error").get<double>();
  if (field("learned", "fell").get<bool>()) {
    s.kept = false;
    s.reason = run + " fell";
  } else if (learned > std::max(initial, TrotCostFloors{}.speed)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " missed the speed by %.1f%%, the initial policy's by %.1f%% (tolerated: %.0f%%)",
                  100 * learned, 100 * initial, 100 * TrotCostFloors{}.speed);
    s.kept = false;
    s.reason = run + buf;
  }
  return s;
}
}  // namespace

std::vector<PolicyScreen> ScreenLearnedPolicies(std::vector<LearnedPolicy>* policies) {
  std::vector<PolicyScreen> out;
  std::vector<LearnedPolicy> kept;
  for (LearnedPolicy& lp : *policies) {
    out.push_back(Verdict(lp));
    if (out.back().kept) kept.push_back(std::move(lp));
  }
  *policies = std::move(kept);
  return out;
}

Json ToJson(const std::vector<PolicyScreen>& verdicts) {
  Json j = Json::array();
  for (const PolicyScreen& v : verdicts) j.push_back(v.ToJson());
  return j;
}

std::string ScreenReport(const std::vector<PolicyScreen>& verdicts) {
  std::string out;
  size_t kept = 0;
  for (const PolicyScreen& v : verdicts) {
    if (v.kept) ++kept;
    else out += "  left out: " + v.source + " (" + FormatNumber(v.speed) + " m/s): " + v.reason + "\n";
  }
  return "screened (learn.json validation): " + std::to_string(kept) + " of " + std::to_string(verdicts.size()) +
         " policies fitted\n" + out;
}

std::vector<PolicyScreen> ScreenAndCheck(std::vector<LearnedPolicy>* policies, const std::string& where) {
  std::vector<PolicyScreen> verdicts = ScreenLearnedPolicies(policies);
  const auto [lo, hi] = std::minmax_element(policies->begin(), policies->end(),
                                            [](const auto& a, const auto& b) { return a.speed < b.speed; });
  if (policies->empty() || hi->speed - lo->speed <= kSameSpeed) {
    std::string dropped;
    for (const PolicyScreen& v : verdicts)
      if (!v.kept) dropped += (dropped.empty() ? "" : "; ") + v.source + ": " + v.reason;
    throw Error(where + ": fewer than 2 learned speeds are left after screening (speed_model.screen=false keeps them): " +
                dropped);
  }
  ValidateLearnedPolicies(*policies);
  return verdicts;
}

// ---- options ----

const GpOptions& SpeedModelOptions::gp(int group) const {
  return const_cast<SpeedModelOptions*>(this)->gp(group);
}

GpOptions& SpeedModelOptions::gp(int group) {
  switch (group) {
    case kGroupWcpg: return wcpg_gp;
    case kGroupKp: return kp_gp;
    case kGroupKd: return kd_gp;
    case kGroupTrunk: return trunk_gp;
  }
  throw Error("no speed-model group " + std::to_string(group));
}

bool SpeedModelOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    std::string gp_why;
    if (!gp(g).IsValid(&gp_why)) return fail(std::string("gp_") + SpeedGroupName(g) + ": " + gp_why);
  }
  if (!std::isfinite(grid_min) || grid_min < 0) return fail("grid_min must be >= 0 m/s (got " + FormatNumber(grid_min) + ")");
  if (!std::isfinite(grid_max) || grid_max < grid_min) {
    return fail("grid_max must be >= grid_min (got " + FormatNumber(grid_max) + ")");
  }
  if (!std::isfinite(grid_step) || grid_step <= 0) return fail("grid_step must be > 0 m/s (got " + FormatNumber(grid_step) + ")");
  if ((grid_max - grid_min) / grid_step > 1e5) return fail("grid_step gives more than 1e5 grid speeds");
  if (phase_samples < 2 || phase_samples > 100000) {
    return fail("phase_samples must be in [2, 100000] (got " + std::to_string(phase_samples) + ")");
  }
  if (!(min_duty > 0 && min_duty < 1)) return fail("min_duty must be in (0, 1) (got " + FormatNumber(min_duty) + ")");
  if (!(max_duty > min_duty && max_duty < 1)) {
    return fail("max_duty must be in (min_duty, 1) (got " + FormatNumber(max_duty) + ")");
  }
  if (!(std::isfinite(min_step_height) && min_step_height > 0)) {
    return fail("min_step_height must be > 0 m (got " + FormatNumber(min_step_height) + ")");
  }
  if (!(std::isfinite(min_frequency) && min_frequency > 0)) {
    return fail("min_frequency must be > 0 Hz (got " + FormatNumber(min_frequency) + ")");
  }
  if (model != "auto" && model != "constant" && model != "linear" && model != "gp") {
    return fail("model must be auto, constant, linear or gp (got '" + model + "')");
  }
  if (!(std::isfinite(simpler_within) && simpler_within >= 0 && simpler_within <= 10)) {
    return fail("simpler_within must be in [0, 10] (got " + FormatNumber(simpler_within) + ")");
  }
  return true;
}

// ---- the model ----

SpeedModel SpeedModel::Fit(const std::vector<LearnedPolicy>& policies, const SpeedModelOptions& options) {
  RequireValid(options, "invalid SpeedModelOptions");
  ValidateLearnedPolicies(policies);
  std::vector<const LearnedPolicy*> sorted;
  for (const LearnedPolicy& lp : policies) sorted.push_back(&lp);
  std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->speed < b->speed; });

  SpeedModel m;
  m.options_ = options;
  m.n_bases_ = sorted[0]->policy.gains.n_bases();
  m.intersection_ = sorted[0]->policy.gains.kp[0].intersection();
  m.fixed_wcpg_ = FixedWcpg(sorted[0]->policy.wcpg);
  m.names_ = SpeedParameterNames(m.n_bases_);
  m.group_begin_ = GroupBegin(m.n_bases_);
  for (const LearnedPolicy* lp : sorted) {
    m.speeds_.push_back(lp->speed);
    m.sources_.push_back(lp->source);
    m.values_.push_back(Values(lp->policy));
  }
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    GpData data;
    data.inputs = m.speeds_;
    const int b = m.group_begin_[g], e = m.group_begin_[g + 1];
    data.output_names.assign(m.names_.begin() + b, m.names_.begin() + e);
    for (const auto& row : m.values_) data.targets.emplace_back(row.begin() + b, row.begin() + e);
    m.gps_.push_back(GaussianProcess::Fit(data, options.gp(g)));
    m.constant_.push_back(PolynomialSpeedModel::Fit(m.gps_.back(), 0));
    m.linear_.push_back(PolynomialSpeedModel::Fit(m.gps_.back(), 1));
  }
  m.ChooseModels();
  return m;
}

GpPrediction SpeedModel::PredictKind(int g, SpeedModelKind kind, double speed, bool include_noise) const {
  switch (kind) {
    case SpeedModelKind::kConstant: return constant_[static_cast<size_t>(g)].Predict(speed, include_noise);
    case SpeedModelKind::kLinear: return linear_[static_cast<size_t>(g)].Predict(speed, include_noise);
    case SpeedModelKind::kGp: break;
  }
  return gps_[static_cast<size_t>(g)].Predict(speed, include_noise);
}

GpPrediction SpeedModel::PredictGroup(int g, double speed, bool include_noise) const {
  const std::vector<SpeedModelKind>& kinds = kinds_[static_cast<size_t>(g)];
  GpPrediction by_kind[kNumSpeedModelKinds];
  GpPrediction out;
  out.mean.resize(static_cast<Eigen::Index>(kinds.size()));
  out.variance.resize(static_cast<Eigen::Index>(kinds.size()));
  for (size_t d = 0; d < kinds.size(); ++d) {
    GpPrediction& p = by_kind[static_cast<int>(kinds[d])];
    if (p.mean.size() == 0) p = PredictKind(g, kinds[d], speed, include_noise);
    out.mean[static_cast<Eigen::Index>(d)] = p.mean[static_cast<Eigen::Index>(d)];
    out.variance[static_cast<Eigen::Index>(d)] = p.variance[static_cast<Eigen::Index>(d)];
  }
  return out;
}

GpLooResult SpeedModel::LeaveOneOutChosen(int g) const {
  const std::vector<SpeedModelKind>& kinds = kinds_[static_cast<size_t>(g)];
  GpLooResult by_kind[kNumSpeedModelKinds];
  GpLooResult out = LeaveOneOutGroup(g, kinds[0]);
  for (size_t d = 1; d < kinds.size(); ++d) {
    GpLooResult& r = by_kind[static_cast<int>(kinds[d])];
    if (r.mean.size() == 0) r = LeaveOneOutGroup(g, kinds[d]);
    const Eigen::Index c = static_cast<Eigen::Index>(d);
    out.mean.col(c) = r.mean.col(c);
    out.variance.col(c) = r.variance.col(c);
    out.residual.col(c) = r.residual.col(c);
    out.rmse[c] = r.rmse[c];
    out.mean_squared_z[c] = r.mean_squared_z[c];
  }
  return out;
}

SpeedModelKind SpeedModel::group_model(int g) const {
  const std::vector<SpeedModelKind>& kinds = kinds_.at(static_cast<size_t>(g));
  for (SpeedModelKind k : kinds) {
    Require(k == kinds[0], std::string("speed model: group ") + SpeedGroupName(g) + " has a model per parameter");
  }
  return kinds[0];
}

SpeedModelKind SpeedModel::parameter_model(int parameter) const {
  const int g = GroupOf(parameter);
  return kinds_[static_cast<size_t>(g)][static_cast<size_t>(parameter - group_begin_[g])];
}

GpLooResult SpeedModel::LeaveOneOutGroup(int g, SpeedModelKind kind) const {
  switch (kind) {
    case SpeedModelKind::kConstant: return constant_[static_cast<size_t>(g)].LeaveOneOut();
    case SpeedModelKind::kLinear: return linear_[static_cast<size_t>(g)].LeaveOneOut();
    case SpeedModelKind::kGp: break;
  }
  return gps_[static_cast<size_t>(g)].LeaveOneOut(/*reestimate_mean=*/true);
}

void SpeedModel::ChooseModels() {
  kinds_.clear();
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    const size_t D = static_cast<size_t>(gps_[static_cast<size_t>(g)].num_outputs());
    if (options_.model != "auto") {
      kinds_.emplace_back(D, SpeedModelKindFromName(options_.model, "model"));
    } else {
      kinds_.push_back(AutoModels(g));
    }
  }
}

std::vector<SpeedModelKind> SpeedModel::AutoModels(int g) const {
  const GaussianProcess& gp = gps_[static_cast<size_t>(g)];
  const size_t D = static_cast<size_t>(gp.num_outputs());
  // The simplest model within simpler_within of the best score (constant before linear before
  // gp): over the whole group when it shares its GP hyperparameters, else output by output.
  auto simplest = [this](const double* score) {
    const double best = *std::min_element(score, score + kNumSpeedModelKinds);
    for (int k = 0; k < kNumSpeedModelKinds; ++k) {
      if (score[k] <= best * (1.0 + options_.simpler_within)) return static_cast<SpeedModelKind>(k);
    }
    return SpeedModelKind::kGp;
  };
  GpLooResult loo[kNumSpeedModelKinds];
  double score[kNumSpeedModelKinds], calibration = 0.0;
  for (int k = 0; k < kNumSpeedModelKinds; ++k) {
    loo[k] = LeaveOneOutGroup(g, static_cast<SpeedModelKind>(k));
    ScoreLoo(gp, loo[k], &score[k], &calibration);
  }
  if (gp.options().shared_hyperparameters) return std::vector<SpeedModelKind>(D, simplest(score));
  std::vector<SpeedModelKind> kinds(D, SpeedModelKind::kGp);
  for (size_t d = 0; d < D; ++d) {
    if (gp.constant_output(static_cast<int>(d))) continue;
    double own[kNumSpeedModelKinds];
    for (int k = 0; k < kNumSpeedModelKinds; ++k) own[k] = loo[k].rmse[static_cast<Eigen::Index>(d)];
    kinds[d] = simplest(own);
  }
  return kinds;
}

SpeedGroup SpeedModel::GroupOf(int parameter) const {
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    if (parameter < group_begin_[g + 1]) return static_cast<SpeedGroup>(g);
  }
  throw Error("no regressed parameter " + std::to_string(parameter));
}

TrotPolicy SpeedModel::MakePolicy(const std::vector<double>& values) const {
  return PolicyFromValues(values, fixed_wcpg_, n_bases_, intersection_, "speed model");
}

SpeedPrediction SpeedModel::PredictDetail(double speed) const {
  Require(!gps_.empty(), "SpeedModel::Predict on an empty model");
  Require(std::isfinite(speed), "speed model: cannot predict at speed " + FormatNumber(speed));
  SpeedPrediction p;
  p.speed = speed;
  p.extrapolated = Extrapolates(speed);
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    const GpPrediction mean = PredictGroup(g, speed, false);
    const GpPrediction fresh = PredictGroup(g, speed, true);
    for (Eigen::Index d = 0; d < mean.mean.size(); ++d) {
      p.raw_mean.push_back(mean.mean[d]);
      p.sd_mean.push_back(std::sqrt(std::max(0.0, mean.variance[d])));
      p.sd.push_back(std::sqrt(std::max(0.0, fresh.variance[d])));
    }
  }
  p.mean = p.raw_mean;
  auto clamp = [&p, this](int k, double lo, double hi) {
    const double c = std::min(std::max(p.mean[k], lo), hi);
    if (c != p.mean[k]) p.clamped.push_back(names_[k]);
    p.mean[k] = c;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  clamp(0, options_.min_step_height, kInf);             // H
  clamp(2, options_.min_duty, options_.max_duty);       // d
  clamp(3, options_.min_frequency, kInf);               // f
  for (int k = kNumLearnedWcpg; k < static_cast<int>(p.mean.size()); ++k) clamp(k, 0.0, kInf);  // gains
  p.policy = MakePolicy(p.mean);
  return p;
}

TrotPolicy SpeedModel::Predict(double speed, SpeedPrediction* detail) const {
  SpeedPrediction p = PredictDetail(speed);
  TrotPolicy policy = p.policy;
  if (detail) *detail = std::move(p);
  return policy;
}

SpeedModelSummary SpeedModel::Summary() const {
  Require(!gps_.empty(), "SpeedModel::Summary on an empty model");
  SpeedModelSummary s;
  s.speeds = speeds_;
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    const GaussianProcess& gp = gps_[g];
    SpeedGroupSummary gs;
    gs.group = SpeedGroupName(g);
    gs.outputs = gp.num_outputs();
    gs.shared = gp.options().shared_hyperparameters;
    bool first = true;
    for (const GpFitSummary& o : gp.summaries()) {
      if (o.constant_target) {
        ++gs.constant_outputs;
        continue;
      }
      if (!gs.shared) gs.per_output.push_back({o.output_name, o.hyperparameters, o.log_marginal_likelihood});
      if (first) {
        gs.hyperparameters = o.hyperparameters;
        gs.termination_type = o.termination_type;
        gs.iterations = o.iterations;
        first = false;
      }
      gs.log_marginal_likelihood += o.log_marginal_likelihood;
      gs.gradient_check_error = std::max(gs.gradient_check_error, o.gradient_check_error);
    }
    const std::vector<std::vector<Eigen::Index>> blocks = InputBlocks(speeds_);
    for (const auto& b : blocks) gs.replicate_speeds += b.size() > 1 ? 1 : 0;
    gs.output_models = kinds_[static_cast<size_t>(g)];
    gs.model = gs.output_models[0];
    gs.per_output_models = !gp.options().shared_hyperparameters && options_.model == "auto";
    gs.auto_models = AutoModels(g);
    ScoreLoo(gp, LeaveOneOutChosen(g), &gs.loso_score, &gs.calibration);
    for (int k = 0; k < kNumSpeedModelKinds; ++k) {
      SpeedGroupSummary::Candidate c;
      c.kind = static_cast<SpeedModelKind>(k);
      ScoreLoo(gp, LeaveOneOutGroup(g, c.kind), &c.loso_score, &c.calibration);
      if (c.kind == SpeedModelKind::kGp) {
        c.log_marginal_likelihood = gs.log_marginal_likelihood;
      } else {
        const PolynomialSpeedModel& pm = c.kind == SpeedModelKind::kConstant ? constant_[g] : linear_[g];
        for (double l : pm.log_marginal_likelihood()) c.log_marginal_likelihood += l;
      }
      gs.candidates.push_back(c);
    }
    {
      char why[512];
      const auto& c = gs.candidates;
      if (options_.model != "auto") {
        std::string would;
        for (size_t d = 0; d < gs.auto_models.size(); ++d) {
          const std::string k = SpeedModelKindName(gs.auto_models[d]);
          if (gp.options().shared_hyperparameters) {
            would = k;
            break;
          }
          would += (d ? ", " : "") + gp.output_names()[d] + " " + k;
        }
        std::snprintf(why, sizeof why, "speed_model.model = %s (auto would choose %s; scores: constant %.3g, linear %.3g, gp %.3g)",
                      options_.model.c_str(), would.c_str(), gs.candidates[0].loso_score, gs.candidates[1].loso_score, gs.candidates[2].loso_score);
      } else if (gs.per_output_models) {
        std::snprintf(why, sizeof why, "each parameter (own GP hyperparameters) the simplest within %.0f%% of its best leave-one-speed-out RMSE",
                      100 * options_.simpler_within);
      } else {
        std::snprintf(why, sizeof why, "simplest within %.0f%% of the best leave-one-speed-out score (constant %.3g, linear %.3g, gp %.3g)",
                      100 * options_.simpler_within, c[0].loso_score, c[1].loso_score, c[2].loso_score);
      }
      gs.reason = why;
    }
    s.groups.push_back(gs);

    const GpLooResult loo = LeaveOneOutChosen(g);
    const double floor = gp.options().noise_variance_floor;
    for (int d = 0; d < gp.num_outputs(); ++d) {
      SpeedParameterLoo p;
      p.name = gp.output_names()[d];
      p.group = gs.group;
      p.min = gp.targets().col(d).minCoeff();
      p.max = gp.targets().col(d).maxCoeff();
      p.rmse = loo.rmse[d];
      p.max_abs = loo.residual.col(d).cwiseAbs().maxCoeff();
      p.relative = p.max > p.min ? p.rmse / (p.max - p.min) : 0.0;
      p.mean_squared_z = loo.mean_squared_z[d];
      p.replicate_sd = std::sqrt(ReplicateVariance(gp.targets(), d, blocks));
      if (!gp.constant_output(d)) {
        const SpeedModelKind kind = kinds_[static_cast<size_t>(g)][static_cast<size_t>(d)];
        double sn2 = gp.hyperparameters(d).noise_variance;
        if (kind == SpeedModelKind::kConstant) sn2 = constant_[g].noise_variance()[static_cast<size_t>(d)];
        if (kind == SpeedModelKind::kLinear) sn2 = linear_[g].noise_variance()[static_cast<size_t>(d)];
        p.model = kind;
        p.model_noise_sd = gp.target_scale()[d] * std::sqrt(sn2 + floor);
      }
      s.parameters.push_back(p);
    }
  }
  return s;
}

std::string SpeedModelSummary::Report() const {
  std::string out;
  char line[512];
  const size_t distinct = InputBlocks(speeds).size();
  std::snprintf(line, sizeof line, "speed model over %zu learned policies at %zu speeds (%.3g to %.3g m/s)\n",
                speeds.size(), distinct, speeds.front(), speeds.back());
  out += line;
  out += "\nmodel of each group, chosen on leave-one-speed-out error (score: RMS of LOSO RMSE / spread, 1 = the mean's;\n"
         "calibration: RMS of LOSO error / predicted sd of a newly learned policy, ~1 when honest)\n";
  out += "group  model     calibration  score: constant  linear   gp       LML: constant  linear     gp         replicates\n";
  for (const SpeedGroupSummary& g : groups) {
    const auto& c = g.candidates;
    std::snprintf(line, sizeof line, "%-6s %-9s %11.3g  %15.3g  %-7.3g  %-7.3g  %14.4g  %-9.4g  %-9.4g  %d speeds\n",
                  g.group.c_str(), g.per_output_models ? "per param" : SpeedModelKindName(g.model), g.calibration, c[0].loso_score, c[1].loso_score,
                  c[2].loso_score, c[0].log_marginal_likelihood, c[1].log_marginal_likelihood,
                  c[2].log_marginal_likelihood, g.replicate_speeds);
    out += line;
  }
  for (const SpeedGroupSummary& g : groups) {
    out += "  " + g.group + ": " + (g.per_output_models ? "per parameter" : SpeedModelKindName(g.model)) + ", " + g.reason;
    if (g.per_output_models) {
      std::string list;
      for (const SpeedParameterLoo& p : parameters)
        if (p.group == g.group) list += (list.empty() ? "" : ", ") + p.name + " " + SpeedModelKindName(p.model);
      out += ": " + list;
    }
    out += "\n";
  }
  out += "\nGP fits";
  out += "\ngroup  outputs  constant  length scale (m/s)  sf2       sn2       LML        grad err  Ceres\n";
  for (const SpeedGroupSummary& g : groups) {
    if (g.shared) {
      std::snprintf(line, sizeof line, "%-6s %7d  %8d  %18.4g  %-8.3g  %-8.3g  %-9.4g  %-8.1e  %s (%d it)\n",
                    g.group.c_str(), g.outputs, g.constant_outputs, g.hyperparameters.length_scale,
                    g.hyperparameters.signal_variance, g.hyperparameters.noise_variance, g.log_marginal_likelihood,
                    g.gradient_check_error, g.termination_type.empty() ? "-" : g.termination_type.c_str(),
                    g.iterations);
      out += line;
      continue;
    }
    // Each output its own hyperparameters: a row per output, the group's totals on its own row.
    std::snprintf(line, sizeof line, "%-6s %7d  %8d  %18s  %-8s  %-8s  %-9.4g  %-8.1e  per output, below\n",
                  g.group.c_str(), g.outputs, g.constant_outputs, "-", "-", "-", g.log_marginal_likelihood,
                  g.gradient_check_error);
    out += line;
    for (const SpeedGroupSummary::Output& o : g.per_output) {
      std::snprintf(line, sizeof line, "  %-14s %10s  %18.4g  %-8.3g  %-8.3g  %-9.4g\n", o.name.c_str(), "",
                    o.hyperparameters.length_scale, o.hyperparameters.signal_variance,
                    o.hyperparameters.noise_variance, o.log_marginal_likelihood);
      out += line;
    }
  }
  out += "\nleave-one-speed-out error of the chosen models (each learned speed, with its replicates, predicted from the\n"
         "others); replicate sd: pooled within-speed sd of the policies (learning noise); model noise sd: what the model takes it for\n";
  out += "parameter      group  model     learned min   learned max   LOO RMSE     RMSE/range  max |err|    mean z^2  replicate sd  model noise sd\n";
  for (const SpeedParameterLoo& p : parameters) {
    std::snprintf(line, sizeof line, "%-14s %-6s %-9s %-12.5g  %-12.5g  %-11.4g  %9.2f%%  %-11.4g  %-8.3g  %-12.4g  %.4g\n",
                  p.name.c_str(), p.group.c_str(), SpeedModelKindName(p.model), p.min, p.max, p.rmse, 100 * p.relative, p.max_abs,
                  p.mean_squared_z, p.replicate_sd, p.model_noise_sd);
    out += line;
  }
  return out;
}

Json SpeedModelSummary::ToJson() const {
  Json groups_j = Json::array();
  for (const SpeedGroupSummary& g : groups) {
    Json j{{"group", g.group},
           {"outputs", g.outputs},
           {"constant_outputs", g.constant_outputs},
           {"shared_hyperparameters", g.shared},
           {"log_marginal_likelihood", g.log_marginal_likelihood},
           {"gradient_check_error", g.gradient_check_error},
           {"termination_type", g.termination_type},
           {"iterations", g.iterations},
           {"model", g.per_output_models ? "per_parameter" : SpeedModelKindName(g.model)},
           {"loso_score", g.loso_score},
           {"calibration", g.calibration},
           {"reason", g.reason},
           {"auto_models", [&] {
              std::vector<std::string> k;
              for (SpeedModelKind m : g.auto_models) k.push_back(SpeedModelKindName(m));
              return k;
            }()},
           {"replicate_speeds", g.replicate_speeds}};
    Json cands = Json::object();
    for (const SpeedGroupSummary::Candidate& c : g.candidates)
      cands[SpeedModelKindName(c.kind)] = Json{{"loso_score", c.loso_score},
                                               {"calibration", c.calibration},
                                               {"log_marginal_likelihood", c.log_marginal_likelihood}};
    j["candidates"] = cands;
    if (g.shared) {  // one set for the group; otherwise each output's, and none for the group
      j["length_scale"] = g.hyperparameters.length_scale;
      j["signal_variance"] = g.hyperparameters.signal_variance;
      j["noise_variance"] = g.hyperparameters.noise_variance;
    } else {
      Json outs = Json::array();
      for (const SpeedGroupSummary::Output& o : g.per_output)
        outs.push_back(Json{{"name", o.name},
                            {"length_scale", o.hyperparameters.length_scale},
                            {"signal_variance", o.hyperparameters.signal_variance},
                            {"noise_variance", o.hyperparameters.noise_variance},
                            {"log_marginal_likelihood", o.log_marginal_likelihood}});
      j["per_output"] = outs;
    }
    groups_j.push_back(j);
  }
  Json params_j = Json::array();
  for (const SpeedParameterLoo& p : parameters) {
    params_j.push_back(Json{{"name", p.name},
                            {"group", p.group},
                            {"min", p.min},
                            {"max", p.max},
                            {"loo_rmse", p.rmse},
                            {"loo_max_abs", p.max_abs},
                            {"loo_relative", p.relative},
                            {"loo_mean_squared_z", p.mean_squared_z},
                            {"model", SpeedModelKindName(p.model)},
                            {"replicate_sd", p.replicate_sd},
                            {"model_noise_sd", p.model_noise_sd}});
  }
  return Json{{"learned_speeds", speeds}, {"groups", groups_j}, {"parameters", params_j}};
}

// ---- JSON ----

Json SpeedModel::ToJson() const {
  Require(!gps_.empty(), "SpeedModel::ToJson on an empty model");
  Json learned = Json::array();
  for (size_t i = 0; i < speeds_.size(); ++i) {
    learned.push_back(Json{{"speed", speeds_[i]}, {"source", sources_[i]}, {"values", values_[i]}});
  }
  Json groups = Json::object();
  Json models = Json::object();
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    groups[SpeedGroupName(g)] = gps_[g].ToJson();
    std::vector<std::string> kinds;
    for (SpeedModelKind k : kinds_[static_cast<size_t>(g)]) kinds.push_back(SpeedModelKindName(k));
    models[SpeedGroupName(g)] = Json{{"models", kinds},
                                     {"constant_noise_variance", constant_[static_cast<size_t>(g)].noise_variance()},
                                     {"linear_noise_variance", linear_[static_cast<size_t>(g)].noise_variance()}};
  }
  return Json{{"format", kFormat},
              {"version", kVersion},
              {"options", gaitlab::ToJson(options_)},
              {"parameters", names_},
              {"fixed", Json{{"wcpg", fixed_wcpg_}, {"n_bases", n_bases_}, {"intersection", intersection_}}},
              {"learned", learned},
              {"groups", groups},
              {"models", models}};
}

SpeedModel SpeedModel::FromJson(const Json& j, const std::string& source) {
  const std::string where = source + ": model";
  try {
    Require(j.is_object() && j.value("format", "") == std::string(kFormat),
            source + ": not a speed model (format '" + kFormat + "')");
    Require(JsonField(j, "version", where) == kVersion, source + ": speed model version " +
                                                         JsonField(j, "version", where).dump() +
                                                         " is not supported (expected " + std::to_string(kVersion) + ")");
    SpeedModel m;
    gaitlab::FromJson(JsonField(j, "options", where), "options", &m.options_);
    const Json& fixed = JsonField(j, "fixed", where);
    m.n_bases_ = JsonInt(fixed, "n_bases", where + ".fixed", 2, kMaxSpeedModelBases);
    m.intersection_ = JsonNumber(fixed, "intersection", where + ".fixed");
    m.fixed_wcpg_ = JsonField(fixed, "wcpg", where + ".fixed");
    m.names_ = SpeedParameterNames(m.n_bases_);
    m.group_begin_ = GroupBegin(m.n_bases_);
    Require(JsonField(j, "parameters", where) == Json(m.names_),
            source + ": 'parameters' do not match the regressed parameters of " + std::to_string(m.n_bases_) + " bases");
    const Json& learned = JsonField(j, "learned", where);
    Require(learned.is_array() && learned.size() >= 2, source + ": 'learned' must list >= 2 learned speeds");
    Require(learned.size() <= kMaxLearnedSpeeds, source + ": 'learned' lists " + std::to_string(learned.size()) +
                                                     " speeds, at most " + std::to_string(kMaxLearnedSpeeds) +
                                                     " allowed");
    for (size_t i = 0; i < learned.size(); ++i) {
      const Json& l = learned[i];
      const std::string at = where + ".learned[" + std::to_string(i) + "]";
      m.speeds_.push_back(JsonNumber(l, "speed", at));
      m.sources_.push_back(JsonString(l, "source", at));
      m.values_.push_back(JsonNumbers(l, "values", at, m.names_.size()));
      Require(m.values_.back().size() == m.names_.size(), source + ": learned values have the wrong length");
      Require(m.speeds_.size() < 2 || m.speeds_[m.speeds_.size() - 2] <= m.speeds_.back(),
              source + ": learned speeds must be ascending");
    }
    const Json& groups = JsonField(j, "groups", where);
    for (int g = 0; g < kNumSpeedGroups; ++g) {
      const std::string name = SpeedGroupName(g);
      m.gps_.push_back(GaussianProcess::FromJson(JsonField(groups, name, where + ".groups"), source + ": groups." + name));
      const GaussianProcess& gp = m.gps_.back();
      const std::vector<std::string> expected(m.names_.begin() + m.group_begin_[g],
                                              m.names_.begin() + m.group_begin_[g + 1]);
      Require(gp.output_names() == expected, source + ": groups." + name + " has the wrong outputs");
      Require(gp.num_inputs() == static_cast<int>(m.speeds_.size()),
              source + ": groups." + name + " was fitted on other speeds than 'learned'");
      for (int i = 0; i < gp.num_inputs(); ++i) {
        Require(gp.inputs()[i] == m.speeds_[i], source + ": groups." + name + " was fitted on other speeds");
      }
      m.options_.gp(g) = gp.options();
      const std::string at = where + ".models." + name;
      const Json& mj = JsonField(JsonField(j, "models", where), name, where + ".models");
      const Json& kinds = JsonField(mj, "models", at);
      Require(kinds.is_array() && kinds.size() == static_cast<size_t>(gp.num_outputs()),
              at + ".models must list one model per parameter of the group (" + std::to_string(gp.num_outputs()) + ")");
      m.kinds_.emplace_back();
      for (size_t d = 0; d < kinds.size(); ++d) {
        Require(kinds[d].is_string(), at + ".models[" + std::to_string(d) + "] must be a model name");
        m.kinds_.back().push_back(SpeedModelKindFromName(kinds[d].get<std::string>(), at + ".models[" + std::to_string(d) + "]"));
      }
      m.constant_.push_back(PolynomialSpeedModel::WithNoise(
          gp, 0, JsonNumbers(mj, "constant_noise_variance", at, static_cast<size_t>(gp.num_outputs()))));
      m.linear_.push_back(PolynomialSpeedModel::WithNoise(
          gp, 1, JsonNumbers(mj, "linear_noise_variance", at, static_cast<size_t>(gp.num_outputs()))));
    }
    m.MakePolicy(m.values_[0]);  // the fixed fields and basis make a valid policy
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": " + e.what());
  } catch (const Error& e) {
    const std::string what = e.what();
    throw Error(what.rfind(source, 0) == 0 ? what : source + ": " + what);
  }
}

Json SpeedModel::RuntimeJson() const {
  Require(!gps_.empty(), "SpeedModel::RuntimeJson on an empty model");
  Json outputs = Json::array();
  std::vector<std::vector<double>> matrices;  // shared factors (one per hyperparameter set) stored once
  auto share = [&matrices](Json* o, const char* key) {
    if (!o->contains(key)) return;
    const std::vector<double> m = o->at(key).get<std::vector<double>>();
    size_t i = 0;
    while (i < matrices.size() && matrices[i] != m) ++i;
    if (i == matrices.size()) matrices.push_back(m);
    o->erase(key);
    (*o)[std::string(key) + "_index"] = i;
  };
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    const std::vector<SpeedModelKind>& kinds = kinds_[static_cast<size_t>(g)];
    for (size_t d = 0; d < kinds.size(); ++d) {
      const int di = static_cast<int>(d);
      Json o = kinds[d] == SpeedModelKind::kGp         ? gps_[static_cast<size_t>(g)].RuntimeOutput(di)
               : kinds[d] == SpeedModelKind::kConstant ? constant_[static_cast<size_t>(g)].RuntimeOutput(di)
                                                       : linear_[static_cast<size_t>(g)].RuntimeOutput(di);
      o["name"] = names_[static_cast<size_t>(group_begin_[static_cast<size_t>(g)]) + d];
      share(&o, "chol");
      share(&o, "k_inv");
      share(&o, "design");
      outputs.push_back(o);
    }
  }
  return Json{{"format", "gaitlab-gait-runtime"},
              {"version", 1},
              {"inputs", std::vector<double>(gps_[0].inputs().data(), gps_[0].inputs().data() + gps_[0].inputs().size())},
              {"learned_min", speeds_.front()},
              {"learned_max", speeds_.back()},
              {"n_bases", n_bases_},
              {"intersection", intersection_},
              {"clamps", Json{{"min_step_height", options_.min_step_height},
                              {"min_duty", options_.min_duty},
                              {"max_duty", options_.max_duty},
                              {"min_frequency", options_.min_frequency}}},
              {"fixed_wcpg", fixed_wcpg_},
              {"matrices", matrices},
              {"outputs", outputs}};
}

void SpeedModel::Save(const std::string& path) const { WriteFileAtomic(path, ToJson().dump(1) + "\n"); }

SpeedModel SpeedModel::Load(const std::string& path) {
  const Json j = ReadJsonFile(path);
  return FromJson(j, path);
}

}  // namespace gaitlab
