// The table job: per-speed learning, the speed-model fit, the gait table and its plots.
#include "learn/table_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>

#include "learn/gait_table.h"
#include "learn/report.h"
#include "learn/speed_list.h"
#include "lib/io.h"
#include "lib/format.h"
#include "lib/json.h"

namespace gaitlab {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// "[i/n] V m/s: " (", seed S" for replicates) -- the head of every log line about one run.
std::string SpeedHead(size_t i, size_t n, double v, int seed, bool replicated) {
  char buf[80];
  if (replicated) {
    std::snprintf(buf, sizeof buf, "[%zu/%zu] %.2f m/s, seed %d: ", i + 1, n, v, seed);
  } else {
    std::snprintf(buf, sizeof buf, "[%zu/%zu] %.2f m/s: ", i + 1, n, v);
  }
  return buf;
}

// Whether the run's validation (learn.json's "validation") has its learned policy falling.
bool ValidationFell(const TableSpeedRecord& r) {
  return r.validation.is_object() && r.validation.contains("learned") && r.validation.at("learned").is_object() &&
         r.validation.at("learned").value("fell", false);
}

// The warm start's initial policy in a speed's folder (table_job.h: initial_policy.json).
std::string WarmStartFile(const std::string& dir) { return dir + "/initial_policy.json"; }

// Learns (or resumes) one speed into `dir`; the record and the learned policy from memory.
// `lower`: the policy learned at the next lower speed with the same seed (null for the first):
// where the RCF default fails at `v`, or `warm` says so, the run starts from it instead
// (WarmStartPolicy).
TableSpeedRecord LearnSpeed(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                            const TrotParams& trot, const TableJobOptions& o, double v, int seed,
                            const std::string& dir, bool resume, const LearnedPolicy* lower, bool warm,
                            const std::function<void(const std::string&)>& log, LearnedPolicy* learned) {
  LearnOptions lo = o.learn;
  lo.speed = v;
  lo.seed = seed;
  const Legs legs(*model);
  TrotPolicy initial = DefaultTrotPolicy(*model, legs, v);
  std::string start = "rcf default";
  const std::string warm_path = WarmStartFile(dir);
  if (FileExists(warm_path)) {
    // A warm start decided by an earlier session of this table: the same policy again.
    initial.FromJsonValue(ReadJsonFile(warm_path), warm_path);
    start = warm_path;
  } else if (lower) {
    // The learner's own first check, made here first: the noiseless rollout of the initial policy
    // (the mean rollout of TrotLearner::RunUpdate's update 0). Deterministic, so a resumed table decides the same.
    TrotSummary s0;
    bool fails = warm;
    if (!fails) {
      const TrotLearner probe(model, plant, trot, initial, lo);
      fails = probe.Rollout(probe.space().ToVector(initial), 0, TrotCostWeights{}, nullptr, &s0).raw.fell;
    }
    if (fails) {
      initial = WarmStartPolicy(lower->policy, lower->speed, v);
      start = warm_path;
      MakeDirectories(dir);
      initial.Save(warm_path);
      const std::string why =
          warm ? "its learned policy fell in the validation"
               : (s0.fell ? "fell at " + FormatNumber(s0.fall_time, 3) + " s" : std::string(StepStatusName(s0.status)));
      log("the RCF default fails at " + FormatNumber(v, 3) + " m/s (" + why + "): starting from " + lower->source +
          " with V and L scaled to it");
    }
  }
  // The one call of the learner (constructor, Run, outputs).
  const TrotLearner learner(model, plant, trot, initial, lo);
  const LearnResult r = learner.Run(dir, resume, o.threads, o.progress);
  WriteLearnRun(dir, learner, r, model->name, model->name + " learning at " + FormatNumber(v, 3) + " m/s");

  TableSpeedRecord rec;
  rec.speed = v;
  rec.seed = seed;
  rec.dir = dir;
  rec.learned_now = true;
  rec.wall_time = r.curve.back().wall_time;
  rec.initial_cost = r.curve.front().cost.total;
  rec.final_cost = r.curve.back().cost.total;
  rec.cost_reduction = 1 - rec.final_cost / rec.initial_cost;
  if (lo.validate > 0) rec.validation = ValidationJson(r, lo);
  rec.start = start;
  learned->speed = v;
  learned->source = dir + "/policy.json";
  learned->policy = r.policy;
  return rec;
}

// A speed finished in an earlier session: its record from the learn.json that session wrote, its
// policy from policy.json.
TableSpeedRecord KeepSpeed(double v, int seed, const std::string& dir, LearnedPolicy* learned) {
  const std::string path = dir + "/learn.json";
  const Json lj = ReadJsonFile(path);
  TableSpeedRecord rec;
  rec.speed = v;
  rec.seed = seed;
  rec.dir = dir;
  rec.wall_time = JsonNumber(lj, "wall_time", path);
  rec.cost_reduction = JsonNumber(lj, "cost_reduction", path);
  rec.initial_cost = JsonNumber(JsonField(lj, "initial_cost", path), "total", path + ".initial_cost");
  rec.final_cost = JsonNumber(JsonField(lj, "final_cost", path), "total", path + ".final_cost");
  if (lj.contains("validation")) rec.validation = lj.at("validation");
  if (FileExists(WarmStartFile(dir))) rec.start = WarmStartFile(dir);
  const std::string policy = dir + "/policy.json";
  const Json pj = ReadJsonFile(policy);
  learned->speed = v;
  learned->source = policy;
  learned->policy.FromJsonValue(pj, policy);
  return rec;
}

// OUT/report.html: the table's plots and per-speed figures, links to each speed's report, and the
// replay of the validation run of the policy learned at the middle speed.
void WriteTableReport(std::shared_ptr<const RobotModel> model, const PlantParams& plant, const TrotParams& trot,
                      const TableJobOptions& o, const TableJobSummary& s, const std::vector<LearnedPolicy>& policies) {
  const size_t mid = (o.speeds.size() / 2) * static_cast<size_t>(o.replicates);
  LearnOptions lo = o.learn;
  lo.speed = policies[mid].speed;
  lo.seed = o.learn.seed;
  const TrotLearner learner(model, plant, trot, DefaultTrotPolicy(*model, Legs(*model), lo.speed), lo);
  ReportContent c;
  c.title = model->name + " gait table, " + std::to_string(o.speeds.size()) + " speeds";
  std::vector<std::string> pngs;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir + "/plots", ec))
    if (e.path().extension() == ".png") pngs.push_back(e.path().string());
  std::sort(pngs.begin(), pngs.end());
  c.images = pngs;
  Json rows = Json::object();
  for (const TableSpeedRecord& r : s.speeds) {
    const std::string rel = std::filesystem::path(r.dir).lexically_relative(o.out_dir).string();
    const std::string name = FormatNumber(r.speed, 3) + " m/s" + (o.replicates > 1 ? " seed " + std::to_string(r.seed) : "");
    rows[name] = Json{{"initial cost", r.initial_cost}, {"final cost", r.final_cost},
                           {"reduction", r.cost_reduction}};
    c.links.emplace_back(name, rel + "/report.html");
  }
  c.tables.emplace_back("Learning per speed (noiseless totals)", rows);
  WriteReport(o.out_dir + "/report.html", learner, policies[mid].policy, c);
}

}  // namespace

TrotPolicy WarmStartPolicy(const TrotPolicy& learned, double from_speed, double speed) {
  Require(from_speed > 0 && speed >= 0 && std::isfinite(speed) && std::isfinite(from_speed),
          "WarmStartPolicy: speeds must be finite, from_speed > 0");
  TrotPolicy p = learned;
  const double ratio = speed / from_speed;
  p.wcpg.V *= ratio;
  p.wcpg.L *= ratio;
  return p;
}

bool TableJobOptions::IsValid(std::string* why) const {
  if (speeds.size() < 2) return Fail(why, "speeds: the speed model needs at least 2 speeds");
  if (speeds.size() > static_cast<size_t>(kMaxSpeeds)) {
    return Fail(why, "speeds: more than " + std::to_string(kMaxSpeeds) + " speeds");
  }
  for (size_t i = 0; i < speeds.size(); ++i) {
    if (!(speeds[i] >= 0 && speeds[i] <= 3)) return Fail(why, "speeds: every speed must be in [0, 3] m/s");
    if (i > 0 && !(speeds[i] > speeds[i - 1])) return Fail(why, "speeds must be ascending and distinct");
  }
  if (out_dir.empty()) return Fail(why, "out_dir must name a folder");
  if (threads < 0 || threads > 1024) return Fail(why, "threads must be in [0, 1024]");
  if (replicates < 1 || replicates > 100) return Fail(why, "replicates must be in [1, 100]");
  if (static_cast<long long>(learn.seed) + replicates - 1 > 2147483647LL) return Fail(why, "replicates: learn.seed + replicates overflows");
  std::string sub;
  LearnOptions first = learn;  // learn.speed is set per speed
  first.speed = speeds.front();
  if (!first.IsValid(&sub)) return Fail(why, "learn: " + sub);
  if (!fit.IsValid(&sub)) return Fail(why, "speed model: " + sub);
  return true;
}

Json TableJobSummary::ToJson() const {
  Json log = Json::array();
  for (const TableSpeedRecord& r : speeds) {
    Json entry{{"speed", r.speed},
               {"seed", r.seed},
               {"dir", r.dir},
               {"wall_time", r.wall_time},
               {"cost_reduction", r.cost_reduction},
               {"initial_cost", r.initial_cost},
               {"final_cost", r.final_cost}};
    if (!r.validation.is_null()) entry["validation"] = r.validation;
    entry["start"] = r.start;
    log.push_back(entry);
  }
  return Json{{"robot", robot},
              {"speeds", log},
              {"learning_wall_time", learning_wall_time},
              {"session_wall_time", session_wall_time},
              {"fit", fit.ToJson()},
              {"screened", gaitlab::ToJson(screened)},
              {"plots", plots}};
}

TableJobSummary RunTableJob(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                            const TrotParams& trot, const TableJobOptions& o) {
  RequireValid(o, "invalid table options");
  auto log = [&o](const std::string& line) {
    if (o.log) o.log(line);
  };
  const std::string pol_dir = o.out_dir + "/policies";
  MakeDirectories(pol_dir);

  // 1. One learning run per speed (skipped when finished, resumed when checkpointed).
  const auto t0 = Clock::now();
  TableJobSummary s;
  s.robot = model->name;
  const size_t n = o.speeds.size() * static_cast<size_t>(o.replicates);
  const bool replicated = o.replicates > 1;
  std::vector<LearnedPolicy> policies(n);
  int learned_now = 0;
  double learned_time = 0;
  for (size_t i = 0; i < n; ++i) {
    const double v = o.speeds[i / static_cast<size_t>(o.replicates)];
    const int r = static_cast<int>(i % static_cast<size_t>(o.replicates));
    const int seed = o.learn.seed + r;
    const std::string dir = SpeedDir(pol_dir, v) + (r == 0 ? "" : "_seed" + std::to_string(seed));
    const std::string head = SpeedHead(i, n, v, seed, replicated);
    const bool finished = FileExists(dir + "/learn.json") && FileExists(dir + "/policy.json");
    const bool started = FileExists(dir + "/checkpoint.json");
    const LearnedPolicy* lower = i >= static_cast<size_t>(o.replicates) ? &policies[i - o.replicates] : nullptr;
    if (finished || started)
      Require(o.resume, dir + " holds earlier work: pass --resume to continue the table, or choose another --out");
    if (finished) {
      log(head + "done earlier, kept");
      s.speeds.push_back(KeepSpeed(v, seed, dir, &policies[i]));
    } else {
      std::string eta;
      if (learned_now > 0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, ", table ETA %.0f min", learned_time / learned_now * static_cast<double>(n - i) / 60);
        eta = buf;
      }
      log(head + "learning" + eta);
      const auto s0 = Clock::now();
      s.speeds.push_back(LearnSpeed(model, plant, trot, o, v, seed, dir, started, lower, false, log, &policies[i]));
      learned_time += SecondsSince(s0);
      ++learned_now;
    }
    // Learned from the RCF default but falling in its validation: learned again from the lower
    // speed's policy (the first run deleted, so that a resumed table decides the same).
    if (lower && s.speeds.back().start == "rcf default" && ValidationFell(s.speeds.back())) {
      log(head + "its policy learned from the RCF default fell in the validation: learning again");
      std::filesystem::remove_all(dir);
      const auto s0 = Clock::now();
      s.speeds.back() = LearnSpeed(model, plant, trot, o, v, seed, dir, false, lower, true, log, &policies[i]);
      learned_time += SecondsSince(s0);
    }
    const TableSpeedRecord& rec = s.speeds.back();
    char buf[96];
    std::snprintf(buf, sizeof buf, "cost %.3f -> %.3f (%.0f s)", rec.initial_cost, rec.final_cost, rec.wall_time);
    log(head + buf);
  }

  // 2. The speed model, the table and its plots.
  log("fitting the speed model over " + std::to_string(o.speeds.size()) + " speeds" +
      (replicated ? " x " + std::to_string(o.replicates) + " replicates" : ""));
  std::vector<LearnedPolicy> fitted = policies;
  if (o.fit.screen) {
    s.screened = ScreenAndCheck(&fitted, o.out_dir);
    for (const PolicyScreen& v : s.screened)
      if (!v.kept) log("left out of the speed model: " + v.source + ": " + v.reason);
  }
  const SpeedModel sm = SpeedModel::Fit(fitted, o.fit);
  sm.Save(o.out_dir + "/model.json");
  WriteFileAtomic(o.out_dir + "/runtime.json", sm.RuntimeJson().dump(1) + "\n");
  WriteGaitTable(sm, o.out_dir + "/gait_table.json", o.out_dir + "/gait_table.csv");
  s.plots = PlotGaitTable(GaitTableJson(sm), o.out_dir + "/plots");
  WriteTableReport(model, plant, trot, o, s, fitted);
  s.fit = sm.Summary();
  for (const TableSpeedRecord& r : s.speeds) s.learning_wall_time += r.wall_time;
  s.session_wall_time = SecondsSince(t0);
  WriteFileAtomic(o.out_dir + "/table.json", s.ToJson().dump(2) + "\n");
  return s;
}

}  // namespace gaitlab
