#include "learn/stress.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "lib/error.h"
#include "lib/cluster.h"
#include "lib/random.h"

namespace gaitlab {

namespace {

constexpr double kPushDuration = 0.1;  // s
constexpr double kStepAt = 1.0;        // m ahead of the start, plus up to a stride per seed

}  // namespace

void ApplyDisturbance(const std::string& n, double level, uint64_t seed, double u, double hip_height,
                      const TrotPolicy& policy, PlantParams* plant_out, TrotRunOptions* run_out) {
  PlantParams& plant = *plant_out;
  TrotRunOptions& run = *run_out;
  const double stride = policy.wcpg.f > 0 ? 1.0 / policy.wcpg.f : 1.0;             // s
  const double stride_length = std::max(policy.wcpg.V, 0.05) * stride;               // m
  const int s = static_cast<int>(seed % 2147483647u);
  if (n == "push_lateral" || n == "push_forward") {
    run.push_time = run.settle_time + u * stride;
    run.push_duration = kPushDuration;
    const double f = level / kPushDuration;
    run.push_force = n == "push_lateral" ? SimTK::Vec3(0, f, 0) : SimTK::Vec3(f, 0, 0);
  } else if (n == "slope_up" || n == "slope_down") {
    plant.ground.slope = (n == "slope_up" ? 1 : -1) * level * kPi / 180;
  } else if (n == "step_up" || n == "step_down") {
    plant.ground.type = "step";
    plant.ground.step_height = n == "step_up" ? level : -level;
    plant.ground.x0 = kStepAt + u * stride_length;
    plant.ground.edge = 0.01 * hip_height / 0.6;  // 1 cm on HyQ
  } else if (n == "roughness") {
    plant.ground.type = "rough";
    plant.ground.amplitude = level;
    plant.ground.wavelength = 4 * hip_height;
    plant.ground.seed = s;
    plant.ground.x0 = 0.5 * hip_height;
  } else if (n == "friction") {
    plant.contact.static_friction = level;
    plant.contact.dynamic_friction = 0.8 * level;
  } else if (n == "ground_stiffness") {
    plant.contact.stiffness *= level;
  } else if (n == "torque_limit") {
    plant.limits.effort_fraction = level;
  } else if (n == "joint_noise") {
    run.joint_noise = level;
    run.noise_seed = static_cast<uint64_t>(s);
  } else if (n == "imu_noise") {
    run.imu_noise = level;
    run.noise_seed = static_cast<uint64_t>(s);
  } else if (n == "latency") {
    run.latency = level / 1000;
  } else if (n == "contact_noise") {
    run.contact_flip = level;
    run.noise_seed = static_cast<uint64_t>(s);
  } else if (n == "payload") {
    run.payload = level / 100;
  } else {
    throw Error("stress: unknown scenario '" + n + "'");
  }
}

void PrepareStressRun(const StressScenario& sc, double level, int s, const StressOptions& o, double hip_height,
                      const TrotPolicy& policy, PlantParams* plant, TrotRunOptions* run) {
  *run = TrotRunOptions();
  run->duration = o.duration;
  run->settle_time = std::min(2.0, 0.5 * o.duration);
  run->target_speed = o.speed;
  run->seed = static_cast<uint64_t>(s);
  RandomStream r(static_cast<uint64_t>(s), 0x73747273u /* "strs" */);
  ApplyDisturbance(sc.name, level, static_cast<uint64_t>(s), r.Uniform(), hip_height, policy, plant, run);
}

namespace {

// One run of `sc` at `level` for seed s (1-based).
bool Survives(const std::shared_ptr<const RobotModel>& model, PlantParams plant, const TrotPolicy& policy,
              const TrotParams& trot, double hip_height, const StressOptions& o, const StressScenario& sc,
              double level, int s) {
  TrotRunOptions run;
  PrepareStressRun(sc, level, s, o, hip_height, policy, &plant, &run);
  const TrotSummary sum = RunTrot(model, plant, policy, trot, run);
  return !sum.fell && sum.status == StepStatus::kOk;
}

StressScore Bisect(const std::shared_ptr<const RobotModel>& model, const PlantParams& plant, const TrotPolicy& policy,
                   const TrotParams& trot, double hip_height, const StressOptions& o, const StressScenario& sc) {
  StressScore out;
  out.scenario = sc;
  out.failed = std::numeric_limits<double>::quiet_NaN();
  auto all_survive = [&](double level) {
    for (int s = 1; s <= o.seeds; ++s) {
      ++out.runs;
      if (!Survives(model, plant, policy, trot, hip_height, o, sc, level, s)) {
        out.failed_seed = s;  // `failed` only ever moves to a level that just failed
        return false;
      }
    }
    return true;
  };
  out.level = sc.easy;
  if (!all_survive(sc.easy)) {
    out.fails_undisturbed = true;
    out.failed = sc.easy;
    return out;
  }
  if (all_survive(sc.hard)) {
    out.level = sc.hard;
    out.survives_range = true;
    return out;
  }
  double pass = sc.easy, fail = sc.hard;
  for (int i = 0; i < o.bisections; ++i) {
    const double mid = sc.log_scale ? std::sqrt(pass * fail) : 0.5 * (pass + fail);
    (all_survive(mid) ? pass : fail) = mid;
  }
  out.level = pass;
  out.failed = fail;
  return out;
}

}  // namespace

bool Randomization::Parse(const std::string& spec, Randomization* out, std::string* why) {
  out->ranges.clear();
  const std::vector<StressScenario> known = StressScenarios(1.0, 1.0);
  size_t pos = 0;
  int ground_kinds = 0;
  while (pos < spec.size()) {
    size_t end = spec.find(',', pos);
    if (end == std::string::npos) end = spec.size();
    const std::string item = spec.substr(pos, end - pos);
    pos = end + 1;
    const size_t eq = item.find('='), colon = item.find(':', eq == std::string::npos ? 0 : eq);
    auto fail = [&](const std::string& m) {
      if (why) *why = "learn.randomize: '" + item + "': " + m;
      return false;
    };
    if (eq == std::string::npos || colon == std::string::npos) return fail("expected name=lo:hi");
    Range r;
    r.name = item.substr(0, eq);
    if (std::none_of(known.begin(), known.end(), [&](const StressScenario& k) { return k.name == r.name; }))
      return fail("unknown disturbance (the names of gaitlab stress --scenarios)");
    char* e1 = nullptr;
    char* e2 = nullptr;
    const std::string lo = item.substr(eq + 1, colon - eq - 1), hi = item.substr(colon + 1);
    r.lo = std::strtod(lo.c_str(), &e1);
    r.hi = std::strtod(hi.c_str(), &e2);
    if (lo.empty() || hi.empty() || *e1 || *e2 || !std::isfinite(r.lo) || !std::isfinite(r.hi) || r.lo > r.hi)
      return fail("lo and hi must be finite numbers with lo <= hi");
    const bool signed_level = r.name.rfind("push_", 0) == 0 || r.name.rfind("slope_", 0) == 0 ||
                              r.name.rfind("step_", 0) == 0 || r.name == "payload";
    if (r.name == "payload" && (r.lo <= -100 || r.hi > 1000)) return fail("payload must lie in (-100, 1000] % of the trunk mass");
    if (r.name == "contact_noise" && r.hi > 1) return fail("a flip probability is at most 1");
    const bool scale = r.name == "friction" || r.name == "ground_stiffness" || r.name == "torque_limit";
    if (!signed_level && (scale ? r.lo <= 0 : r.lo < 0)) return fail(scale ? "lo must be > 0" : "lo must be >= 0");
    if (r.name == "step_up" || r.name == "step_down" || r.name == "roughness") ++ground_kinds;
    if (std::any_of(out->ranges.begin(), out->ranges.end(), [&](const Range& x) { return x.name == r.name; }))
      return fail("given twice");
    out->ranges.push_back(r);
  }
  if (ground_kinds > 1) {
    if (why) *why = "learn.randomize: at most one of step_up, step_down, roughness (one ground kind per rollout)";
    return false;
  }
  return true;
}

void Randomization::Apply(uint64_t seed, double hip_height, const TrotPolicy& policy, PlantParams* plant,
                          TrotRunOptions* run) const {
  RandomStream r(seed, 0x72616e64u /* "rand" */);
  for (const Range& x : ranges) {
    const double level = x.lo + (x.hi - x.lo) * r.Uniform();
    ApplyDisturbance(x.name, level, seed, r.Uniform(), hip_height, policy, plant, run);
  }
}

const StressScenario& FindStressScenario(const std::vector<StressScenario>& all, const std::string& name,
                                         const std::string& who) {
  const auto it = std::find_if(all.begin(), all.end(), [&](const StressScenario& s) { return s.name == name; });
  if (it == all.end()) {
    std::string known;
    for (const StressScenario& s : all) known += (known.empty() ? "" : ", ") + s.name;
    throw Error(who + ": unknown scenario '" + name + "' (known: " + known + ")");
  }
  return *it;
}

std::vector<StressScenario> StressScenarios(double mass, double h) {
  return {{"push_lateral", "N s", 0, 3.0 * mass, false},
          {"push_forward", "N s", 0, 3.0 * mass, false},
          {"slope_up", "deg", 0, 30, false},
          {"slope_down", "deg", 0, 30, false},
          {"step_up", "m", 0, 0.6 * h, false},
          {"step_down", "m", 0, 0.6 * h, false},
          {"roughness", "m RMS", 0, 0.15 * h, false},
          {"friction", "mu_s", 1.0, 0.05, true},
          {"ground_stiffness", "x E*", 1.0, 0.001, true},
          {"torque_limit", "x effort", 1.0, 0.05, true},
          {"joint_noise", "rad", 0, 0.2, false},
          {"imu_noise", "rad", 0, 0.3, false},
          {"latency", "ms", 0, 60, false},
          {"contact_noise", "flip prob.", 0, 1.0, false},
          {"payload", "% trunk mass", 0, 100, false}};
}

StressReport RunStress(std::shared_ptr<const RobotModel> model, const PlantParams& plant, const TrotPolicy& policy,
                       const TrotParams& trot, double mass, double hip_height, const StressOptions& o) {
  Require(o.seeds >= 1 && o.seeds <= 100, "stress: --seeds must be in [1, 100]");
  Require(o.bisections >= 0 && o.bisections <= 20, "stress: --bisections must be in [0, 20]");
  Require(std::isfinite(o.duration) && o.duration > 0, "stress: --duration must be > 0 s");
  std::vector<StressScenario> all = StressScenarios(mass, hip_height), chosen;
  if (o.scenarios.empty()) {
    chosen = all;
  } else {
    for (const std::string& name : o.scenarios) chosen.push_back(FindStressScenario(all, name, "stress"));
  }
  StressReport rep;
  TrotRunOptions nominal;
  nominal.duration = o.duration;
  nominal.settle_time = std::min(2.0, 0.5 * o.duration);
  nominal.target_speed = o.speed;
  rep.nominal = RunTrot(model, plant, policy, trot, nominal);
  // Scenarios spread over threads and MPI ranks (lib/cluster.h); each bisection is sequential.
  rep.scores = DistributedMap<StressScore>(static_cast<int>(chosen.size()), o.threads, [&](int i) {
    return Bisect(model, plant, policy, trot, hip_height, o, chosen[i]);
  });
  return rep;
}

Json StressToJson(const StressReport& r) {
  Json scores = Json::array();
  for (const StressScore& s : r.scores)
    scores.push_back({{"scenario", s.scenario.name},
                      {"unit", s.scenario.unit},
                      {"level", s.level},
                      {"failed_at", JsonFiniteOrNull(s.failed)},
                      {"failed_seed", s.failed_seed},
                      {"range", {s.scenario.easy, s.scenario.hard}},
                      {"fails_undisturbed", s.fails_undisturbed},
                      {"survives_range", s.survives_range},
                      {"runs", s.runs}});
  return {{"nominal", SummaryToJson(r.nominal)}, {"scores", scores}};
}

}  // namespace gaitlab
