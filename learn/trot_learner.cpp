#include "learn/trot_learner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "gait/robot_defaults.h"
#include "learn/cmaes.h"
#include "learn/stress.h"
#include "lib/cluster.h"
#include "lib/dir_lock.h"
#include "lib/error.h"
#include "lib/format.h"
#include "lib/io.h"
#include "lib/json.h"
#include "lib/math.h"
#include "lib/plot.h"
#include "lib/progress.h"

namespace gaitlab {

namespace {

const char* const kCheckpointFormat = "gaitlab.learn_checkpoint";

std::string Fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

// A row's update and sample statistics: all of it but its mean rollout's figures and wall time
// (what a checkpoint's pending row holds, RunUpdate).
Json SampleFieldsToJson(const LearningCurveRow& r) {
  return Json{{"update", r.update},
              {"best_rollout_cost", r.best_rollout_cost},
              {"effective_sample_size", r.effective_sample_size},
              {"stddev", r.stddev},
              {"failed_rollouts", r.failed_rollouts}};
}

void SampleFieldsFromJson(const Json& j, LearningCurveRow* r) {
  r->update = j.at("update").get<int>();
  r->best_rollout_cost = j.at("best_rollout_cost").get<double>();
  r->effective_sample_size = j.at("effective_sample_size").get<double>();
  r->stddev = j.at("stddev").get<double>();
  r->failed_rollouts = j.at("failed_rollouts").get<int>();
}

Json RowToJson(const LearningCurveRow& r) {
  Json j = SampleFieldsToJson(r);
  j["cost"] = ToJson(r.cost);
  j["mean_speed"] = r.mean_speed;
  j["cot"] = std::isfinite(r.cot) ? Json(r.cot) : Json(nullptr);
  j["wall_time"] = r.wall_time;
  return j;
}

TrotCostTerms TermsFromJson(const Json& j) {
  TrotCostTerms t;
  t.speed = j.at("speed").get<double>();
  t.energy = j.at("energy").get<double>();
  t.joint_limits = j.at("joint_limits").get<double>();
  t.torques = j.at("torques").get<double>();
  t.pitch_roll = j.at("pitch_roll").get<double>();
  t.fall = j.at("fall").get<double>();
  t.control = j.at("control").get<double>();
  t.fell = j.at("fell").get<bool>();
  return t;
}

LearningCurveRow RowFromJson(const Json& j, const TrotCostWeights& w) {
  LearningCurveRow r;
  SampleFieldsFromJson(j, &r);
  r.cost = WeighCost(TermsFromJson(j.at("cost").at("raw")), w);
  r.mean_speed = j.at("mean_speed").get<double>();
  r.cot = j.at("cot").is_null() ? SimTK::Infinity : j.at("cot").get<double>();
  r.wall_time = j.at("wall_time").get<double>();
  return r;
}

uint64_t RolloutSeed(int seed, int update, int rollout) {
  // Distinct and non-zero for every (seed, update, rollout) with update, rollout < 2^20.
  return 1 + ((static_cast<uint64_t>(static_cast<uint32_t>(seed)) << 40) |
              (static_cast<uint64_t>(update) << 20) | static_cast<uint64_t>(rollout));
}

}  // namespace

// ------------------------------------------------------------------------------------------

namespace {
// learn.groups as its names, in order.
std::vector<std::string> GroupNames(const std::string& groups) {
  std::vector<std::string> names;
  std::stringstream list(groups);
  for (std::string g; std::getline(list, g, ',');) names.push_back(g);
  return names;
}
}  // namespace

bool LearnOptions::Learns(int group) const {
  const std::vector<std::string> names = GroupNames(groups);
  return std::count(names.begin(), names.end(), group == TrotParameterSpace::kWcpgGroup ? "wcpg" : "gains") > 0;
}

bool LearnOptions::IsValid(std::string* why) const {
  // Fields only the learner has, then the PI2 options they map to, named as learn.<field>.
  if (!std::isfinite(speed) || speed < 0 || speed > 3) return Fail(why, "learn.speed must be in [0, 3] m/s");
  // Start seeds and sample streams hold update and rollout in 20 bits each (RolloutSeed).
  if (updates < 1 || updates > 100000) return Fail(why, "learn.updates must be in [1, 100000]");
  if (rollouts < 2 || rollouts > 10000) return Fail(why, "learn.rollouts must be in [2, 10000]");
  if (reused < -1 || 2 * reused > rollouts) return Fail(why, "learn.reused must be -1 (half) or in [0, rollouts/2]");
  if (wcpg_updates < 1) return Fail(why, "learn.wcpg_updates must be >= 1");
  {
    const std::vector<std::string> names = GroupNames(groups);
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string& g = names[i];
      if (g != "wcpg" && g != "gains")
        return Fail(why, "learn.groups: unknown group '" + g + "' (a comma list of wcpg, gains)");
      if (std::find(names.begin(), names.begin() + i, g) != names.begin() + i)
        return Fail(why, "learn.groups names '" + g + "' twice");
    }
    if (names.empty()) return Fail(why, "learn.groups must name at least one of wcpg, gains");
    if (names == std::vector<std::string>{"wcpg"} && wcpg_updates < updates)
      return Fail(why, "learn.groups = wcpg learns nothing after update learn.wcpg_updates = " +
                           std::to_string(wcpg_updates) + " of learn.updates = " + std::to_string(updates) +
                           ": give as many updates as the WCPG schedule (--updates " + std::to_string(wcpg_updates) +
                           ") or lengthen it (learn.wcpg_updates)");
  }
  if (!std::isfinite(episode) || episode <= 0 || episode > 1e4) return Fail(why, "learn.episode must be in (0, 1e4] s");
  if (!std::isfinite(settle) || settle < 0 || settle >= episode)
    return Fail(why, "learn.settle must be in [0, episode) s (got " + FormatNumber(settle) + " s with learn.episode " +
                         FormatNumber(episode) + " s): lower learn.settle or lengthen the episode");
  if (!std::isfinite(wcpg_scale) || wcpg_scale <= 0 || wcpg_scale > 1) return Fail(why, "learn.wcpg_scale must be in (0, 1]");
  if (!std::isfinite(gain_scale) || gain_scale <= 0 || gain_scale > 1) return Fail(why, "learn.gain_scale must be in (0, 1]");
  if (!std::isfinite(fall_penalty) || fall_penalty < 0) return Fail(why, "learn.fall_penalty must be >= 0");
  if (!std::isfinite(start_noise) || start_noise < 0 || start_noise > 0.2)
    return Fail(why, "learn.start_noise must be in [0, 0.2] rad");
  if (snapshot_every < 1) return Fail(why, "learn.snapshot_every must be >= 1");
  if (Randomization r; !Randomization::Parse(randomize, &r, why)) return false;
  if (randomize_draws < 1 || randomize_draws > 16) return Fail(why, "learn.randomize_draws must be in [1, 16]");
  if (randomize_draws > 1 && randomize.empty())
    return Fail(why, "learn.randomize_draws > 1 needs learn.randomize (undisturbed draws would all be the same run)");
  if (randomize_undisturbed && randomize_draws < 2)
    return Fail(why, "learn.randomize_undisturbed needs learn.randomize_draws >= 2 (one undisturbed, one disturbed draw)");
  if (!std::isfinite(validate) || validate < 0 || (validate > 0 && validate <= settle))
    return Fail(why, "learn.validate must be 0 or longer than learn.settle (s)");
  // Pi2Options::IsValid's reasons start with the field name, which is the same here.
  std::string pi2_why;
  if (!ToPi2Options().IsValid(&pi2_why)) return Fail(why, "learn." + pi2_why);
  if (gain_start < 0 || gain_start >= updates)
    return Fail(why, "learn.gain_start must be in [0, learn.updates) (got " + std::to_string(gain_start) + ")");
  if (optimizer != "pi2" && optimizer != "pi2_cma" && optimizer != "pi2_cma_groups" && optimizer != "cmaes")
    return Fail(why, "learn.optimizer must be pi2, pi2_cma, pi2_cma_groups or cmaes (got \"" + optimizer + "\")");
  return true;
}

Pi2Options LearnOptions::ToPi2Options() const {
  // The one mapping from the learn group to the optimizer's options.
  Pi2Options po;
  po.mode = "episodic";
  po.rollouts = rollouts;
  po.reused = Reused();
  po.reevaluate_reused = true;
  po.updates = updates;
  po.eliteness = eliteness;
  po.seed = seed;
  po.initial_stddev = initial_stddev;
  po.noise_schedule = "geometric";
  po.noise_decay = noise_decay;
  po.noise_floor = noise_floor;
  po.covariance_adaptation = optimizer == "pi2_cma" || optimizer == "pi2_cma_groups";
  po.covariance_per_group = optimizer == "pi2_cma_groups";
  return po;
}

CmaEsOptions LearnOptions::ToCmaEsOptions() const {
  CmaEsOptions co;
  co.rollouts = rollouts;
  co.updates = updates;
  co.seed = seed;
  co.initial_stddev = initial_stddev;
  return co;
}

double LearnOptions::DefaultSettle(double episode) { return std::min(2.0, 2.0 * episode / 3.0); }

// ------------------------------------------------------------------------------------------
// Parameter space

TrotParameterSpace TrotParameterSpace::ForPolicy(const TrotPolicy& initial, const LearnOptions& o) {
  RequireValid(initial.wcpg, "initial policy wcpg");
  RequireValid(initial.gains, "initial policy gains");
  TrotParameterSpace s;
  s.base = initial;
  s.base.wcpg.L_from_V = false;  // L is learned on its own
  const WcpgParams& w = initial.wcpg;
  const double L0 = w.EffectiveL();
  struct Entry {
    const char* name;
    double x0, scale, lo, hi;
  };
  const Entry wcpg[kNumWcpg] = {
      {"H", w.H, o.wcpg_scale * w.H, 0.4 * w.H, 2 * w.H},
      {"L", L0, std::max(0.02, o.wcpg_scale * std::abs(L0)), std::min(0.0, L0), 2 * std::abs(L0) + 0.1},
      {"d", w.d, 0.03, std::min(0.25, w.d), std::max(0.75, w.d)},
      {"f", w.f, o.wcpg_scale * w.f, 0.5 * w.f, 1.6 * w.f},
      {"V", w.V, std::max(0.05, o.wcpg_scale * w.V), 0.0, 2 * w.V + 0.3},
  };
  const std::vector<double> g = initial.gains.Flatten();
  const std::vector<std::string> gn = initial.gains.FlatNames();
  const int n = kNumWcpg + static_cast<int>(g.size());
  s.initial.resize(n);
  s.scale.resize(n);
  s.lower.resize(n);
  s.upper.resize(n);
  for (int j = 0; j < kNumWcpg; ++j) {
    s.names.push_back(wcpg[j].name);
    s.initial[j] = wcpg[j].x0;
    s.scale[j] = wcpg[j].scale;
    s.lower[j] = wcpg[j].lo;
    s.upper[j] = wcpg[j].hi;
    s.group_of.push_back(kWcpgGroup);
  }
  for (size_t i = 0; i < g.size(); ++i) {
    const int j = kNumWcpg + static_cast<int>(i);
    Require(g[i] > 0, "initial policy: gain " + gn[i] + " must be > 0 to be learned (its scale is a fraction of it)");
    s.names.push_back(gn[i]);
    s.initial[j] = g[i];
    s.scale[j] = o.gain_scale * g[i];
    s.lower[j] = 0.1 * g[i];
    s.upper[j] = 3 * g[i];
    s.group_of.push_back(kGainGroup);
  }
  return s;
}

Eigen::VectorXd TrotParameterSpace::ToVector(const TrotPolicy& p) const {
  Eigen::VectorXd v(size());
  v[0] = p.wcpg.H;
  v[1] = p.wcpg.EffectiveL();
  v[2] = p.wcpg.d;
  v[3] = p.wcpg.f;
  v[4] = p.wcpg.V;
  const std::vector<double> g = p.gains.Flatten();
  Require(static_cast<int>(g.size()) + kNumWcpg == size(), "policy has another number of gain parameters");
  for (size_t i = 0; i < g.size(); ++i) v[kNumWcpg + static_cast<int>(i)] = g[i];
  return v;
}

TrotPolicy TrotParameterSpace::ToPolicy(const Eigen::VectorXd& theta) const {
  Require(theta.size() == size(), "parameter vector has " + std::to_string(theta.size()) + " entries, expected " +
                                      std::to_string(size()));
  for (int j = 0; j < size(); ++j)
    Require(std::isfinite(theta[j]), "parameter '" + names[j] + "' is not finite");
  TrotPolicy p = base;
  p.wcpg.H = theta[0];
  p.wcpg.L = theta[1];
  p.wcpg.d = theta[2];
  p.wcpg.f = theta[3];
  p.wcpg.V = theta[4];
  p.gains.Unflatten(std::vector<double>(theta.data() + kNumWcpg, theta.data() + theta.size()));
  return p;
}

double TrotParameterSpace::ControlCost(const Eigen::VectorXd& theta) const {
  return GainControlCost(std::vector<double>(theta.data() + kNumWcpg, theta.data() + theta.size()),
                         std::vector<double>(initial.data() + kNumWcpg, initial.data() + initial.size()));
}

// ------------------------------------------------------------------------------------------
// Impedance profiles

ImpedanceProfile SampleImpedance(const GainPolicy& g, int samples) {
  Require(samples >= 2, "SampleImpedance: samples must be >= 2");
  ImpedanceProfile p;
  JointGains jg;
  for (int i = 0; i < samples; ++i) {
    const double phase = kTwoPi * i / (samples - 1);
    g.Evaluate(phase, &jg);
    p.phase.push_back(phase);
    for (int k = 0; k < kNumJointGroups; ++k) {
      p.kp[k].push_back(jg.kp[k]);
      p.kd[k].push_back(jg.kd[k]);
    }
  }
  return p;
}

StanceSwingStiffness MeanStiffness(const GainPolicy& g, double duty) {
  Require(duty > 0 && duty < 1, "MeanStiffness: duty must be in (0, 1)");
  StanceSwingStiffness s;
  constexpr int kSamples = 720;
  int n_stance = 0, n_swing = 0;
  JointGains jg;
  for (int i = 0; i < kSamples; ++i) {
    const double phase = kTwoPi * (i + 0.5) / kSamples;
    g.Evaluate(phase, &jg);
    const bool stance = phase < kTwoPi * duty;
    (stance ? n_stance : n_swing)++;
    for (int k = 0; k < kNumJointGroups; ++k) (stance ? s.stance : s.swing)[k] += jg.kp[k];
  }
  for (int k = 0; k < kNumJointGroups; ++k) {
    s.stance[k] /= std::max(1, n_stance);
    s.swing[k] /= std::max(1, n_swing);
  }
  return s;
}

// ------------------------------------------------------------------------------------------
// Learner

TrotLearner::TrotLearner(std::shared_ptr<const RobotModel> model, PlantParams plant, TrotParams trot,
                         TrotPolicy initial, LearnOptions options)
    : model_(std::move(model)),
      plant_(std::move(plant)),
      trot_(std::move(trot)),
      initial_(std::move(initial)),
      options_(std::move(options)) {
  Require(model_ != nullptr, "TrotLearner: no robot model");
  RequireValid(options_, "learn");
  RequireValid(trot_, "trot");
  space_ = TrotParameterSpace::ForPolicy(initial_, options_);
  Randomization::Parse(options_.randomize, &randomization_, nullptr);
  if (!randomization_.empty()) hip_height_ = DeriveDefaults(*model_, Legs(*model_)).measures.hip_height;
}

Json TrotLearner::Config() const {
  return Json{{"robot", model_->name},
              {"robot_mass", model_->TotalMass()},
              {"learn", ToJson(options_)},
              {"contact", ToJson(plant_.contact)},
              {"ground", ToJson(plant_.ground)},
              {"limits", ToJson(plant_.limits)},
              {"sim", ToJson(plant_.sim)},
              {"trot", ToJson(trot_)},
              {"initial_policy", initial_.ToJsonValue()}};
}

uint64_t TrotLearner::StartSeed(int update, int rollout) const { return RolloutSeed(options_.seed, update, rollout); }

uint64_t TrotLearner::DisturbanceSeed(int update, int rollout, int draw) const {
  const uint64_t base = RolloutSeed(options_.seed, update, options_.randomize_shared ? 0 : rollout);
  if (draw == 0) return options_.randomize_undisturbed ? 0 : base;
  // Further draws: the base seed mixed with the draw index (SplitMix64's finaliser), never 0.
  uint64_t x = base + 0x9e3779b97f4a7c15ull * static_cast<uint64_t>(draw);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x == 0 ? 1 : x;
}

TrotCost TrotLearner::Rollout(const Eigen::VectorXd& theta, uint64_t start_seed, const TrotCostWeights& w,
                              const TrotCostTerms* fallback, TrotSummary* summary, uint64_t disturbance_seed) const {
  TrotRunOptions ro;
  ro.duration = options_.episode;
  ro.settle_time = options_.settle;
  ro.seed = options_.start_noise > 0 ? start_seed : 0;
  ro.start_noise = options_.start_noise;
  ro.target_speed = options_.speed;
  TrotSummary s;
  TrotCostTerms t;
  try {
    const TrotPolicy policy = space_.ToPolicy(theta);
    PlantParams plant = plant_;
    if (disturbance_seed != 0 && !randomization_.empty())
      randomization_.Apply(disturbance_seed, hip_height_, policy, &plant, &ro);
    s = RunTrot(model_, plant, policy, trot_, ro);
    t = TermsFromSummary(s, options_.speed, options_.episode, options_.settle, fallback);
    // A joint far outside its range (beyond the compliant stop) counts as a failure.
    if (!t.fell && s.joint_limit_fraction > 1.1) {
      t.fell = true;
      t.fall = 1;
    }
  } catch (const Error& e) {
    // Any rollout failure is a costly sample, never a crash: a run that failed at t = 0.
    s = TrotSummary{};
    s.fell = true;
    s.message = e.what();
    t = TermsFromSummary(s, options_.speed, options_.episode, options_.settle, fallback);
  }
  t.control = space_.ControlCost(theta);
  if (summary) *summary = s;
  return WeighCost(t, w);
}

// ------------------------------------------------------------------------------------------
// The run: its state, checkpoint store, progress bar, update loop and final validation

struct LearnRunState {
  explicit LearnRunState(std::unique_ptr<EpisodicOptimizer> o) : opt(std::move(o)) {}
  std::unique_ptr<EpisodicOptimizer> opt;
  bool have_weights = false;      // false until the first batch measured the initial policy
  TrotCostTerms initial_terms;    // the initial policy's noiseless terms (fallback of early falls)
  TrotCostWeights weights;        // frozen after the first batch
  std::vector<Json> curve_json;   // learning-curve rows as checkpointed (bit-exact doubles)
  std::map<int, Eigen::VectorXd> snapshots;
  double wall_before = 0;         // s spent in earlier sessions
  long rollouts_run = 0;          // this session's
  // An update whose noiseless mean rollout was deferred to the next batch (RunUpdate): its row
  // without the mean's cost, and the mean to evaluate. Checkpointed, so a resume runs it.
  struct Pending {
    LearningCurveRow row;
    Eigen::VectorXd mean;
  };
  std::optional<Pending> pending;
};

namespace {

// DIR/checkpoint.json: written atomically after every update, read back for an exact resume.
class CheckpointStore {
 public:
  CheckpointStore(const std::string& dir, Json config) : dir_(dir), path_(dir + "/checkpoint.json"), config_(std::move(config)) {}

  const std::string& path() const { return path_; }

  // Removes temporaries of a checkpoint write that was killed (checkpoint.json.tmp.PID.N, as
  // WriteFileAtomic names them); only that pattern, and only under the folder's lock.
  void RemoveStaleTemporaries() const {
    if (!IsLeadProcess()) return;  // the lead's temporaries, not a worker's to remove
    namespace fs = std::filesystem;
    static const std::regex kTemporary(R"(checkpoint\.json\.tmp\.[0-9]+\.[0-9]+)");
    std::error_code ec;
    std::vector<fs::path> stale;
    for (const auto& entry : fs::directory_iterator(dir_, ec))
      if (entry.is_regular_file(ec) && std::regex_match(entry.path().filename().string(), kTemporary))
        stale.push_back(entry.path());
    for (const fs::path& p : stale) fs::remove(p, ec);
  }

  void Write(const LearnRunState& st, double wall_now) const;
  // Restores *st from the checkpoint if there is one (an error unless `resume`); true if it did.
  bool Load(bool resume, LearnRunState* st) const;

 private:
  std::string dir_, path_;
  Json config_;
};

}  // namespace

// Progress of a run on stderr: a bar over the updates with the current cost.
class LearnProgress {
 public:
  LearnProgress(double speed, int n_updates, int resumed_at) {
    char label[64];
    std::snprintf(label, sizeof label, "learn %.2f m/s", speed);
    bar_ = std::make_unique<Progress>(label, n_updates + 1);
    n_updates_ = n_updates;
    if (resumed_at > 0) bar_->Update(resumed_at, "resumed");
  }
  // One rollout of update u's batch of n_jobs finished (called from worker threads).
  void RolloutDone(int u, int n_jobs) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_;
    bar_->Update(u + static_cast<double>(finished_) / (n_jobs + 1), status_);  // the update itself ends it
  }
  // Update `row.update` is done; c0 is the cost of update 0.
  void UpdateDone(const LearningCurveRow& row, double c0) {
    finished_ = 0;
    status_ = "cost " + Fmt("%.3f", row.cost.total) + " (" + Fmt("%+.1f", 100 * (row.cost.total / c0 - 1)) + "%)";
    if (row.update + 1 < n_updates_ + 1) bar_->Update(row.update + 1, status_);
  }
  void Finish() { bar_->Finish(status_); }

 private:
  std::unique_ptr<Progress> bar_;
  std::mutex mutex_;
  int n_updates_ = 0, finished_ = 0;
  std::string status_;
};

namespace {

void CheckpointStore::Write(const LearnRunState& st, double wall_now) const {
  Json snaps = Json::object();
  for (const auto& [u, v] : st.snapshots) snaps[std::to_string(u)] = ToJson(v);
  Json ck{{"format", kCheckpointFormat},
          {"version", 1},
          {"config", config_},
          {"initial_terms", ToJson(st.initial_terms)},
          {"weights", ToJson(st.weights)},
          {"optimizer", st.opt->ToJson()},
          {"curve", st.curve_json},
          {"snapshots", snaps},
          {"wall_time", wall_now}};
  if (st.pending) {
    ck["pending"] = Json{{"row", SampleFieldsToJson(st.pending->row)}, {"mean", ToJson(st.pending->mean)}};
  }
  WriteFileAtomic(path_, ck.dump() + "\n");
}

bool CheckpointStore::Load(bool resume, LearnRunState* st) const {
  if (!FileExists(path_)) return false;
  Require(resume, path_ + " exists: pass --resume to continue that run, or choose another --out");
  Json ck;
  try {
    ck = Json::parse(ReadFile(path_));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path_ + ": not a readable checkpoint (" + e.what() + ")");
  }
  try {
    Require(ck.at("format") == kCheckpointFormat, path_ + ": not a gaitlab learn checkpoint");
    Json diff = Json::diff(ck.at("config"), config_);
    // A learn option added after the checkpoint was written is missing there; it reads as its
    // default, so a run started by an older build resumes unless the option is set otherwise now.
    const Json learn_defaults = ToJson(LearnOptions{});
    Json differences = Json::array();
    for (const Json& op : diff) {
      const std::string p = op.at("path").get<std::string>();
      const std::string key = p.rfind("/learn/", 0) == 0 ? p.substr(7) : std::string();
      const bool new_default = op.at("op") == "add" && !key.empty() && key.find('/') == std::string::npos &&
                               learn_defaults.contains(key) && learn_defaults.at(key) == op.at("value");
      if (!new_default) differences.push_back(op);
    }
    diff = differences;
    Json optimizer = ck.at("optimizer");
    // A larger learn.updates, all else equal, extends the run: the schedules the learner uses
    // (geometric noise, PI2-CMA, CMA-ES) do not depend on the horizon, so the extended run is the
    // longer run.  The final row and snapshot, written without an update, are redone as update `done`.
    const int done = static_cast<int>(ck.at("curve").size()) - 1;
    const bool extends = diff.size() == 1 && diff[0].at("path") == "/learn/updates";
    if (extends) {
      const int updates = config_.at("learn").at("updates").get<int>();
      Require(updates >= done, path_ + ": the run has done " + std::to_string(done) + " updates; learn.updates = " +
                                   std::to_string(updates) + " cannot shorten it");
      optimizer.at("options")["updates"] = updates;
      diff = Json::array();
    }
    if (!diff.empty()) {
      std::string key = diff.front().at("path").get<std::string>();  // a JSON pointer: /learn/rollouts
      std::replace(key.begin(), key.end(), '/', '.');
      throw Error(path_ + ": written with other settings (first difference: config" + key +
                  "); resume with the same options or choose another --out");
    }
    st->opt = OptimizerFromJson(optimizer);
    st->initial_terms = TermsFromJson(ck.at("initial_terms"));
    FromJson(ck.at("weights"), "weights", &st->weights);
    st->have_weights = true;
    for (const Json& r : ck.at("curve")) st->curve_json.push_back(r);
    for (auto it = ck.at("snapshots").begin(); it != ck.at("snapshots").end(); ++it)
      st->snapshots[std::stoi(it.key())] = JsonToVector(*it, path_ + ": snapshots." + it.key());
    st->wall_before = ck.at("wall_time").get<double>();
    if (ck.contains("pending")) {
      LearnRunState::Pending p;
      SampleFieldsFromJson(ck.at("pending").at("row"), &p.row);
      p.mean = JsonToVector(ck.at("pending").at("mean"), path_ + ": pending.mean");
      Require(p.row.update == static_cast<int>(st->curve_json.size()) && p.row.update + 1 == st->opt->update(),
              path_ + ": damaged checkpoint (pending update " + std::to_string(p.row.update) + " out of order)");
      st->pending = std::move(p);
    }
    if (extends && static_cast<int>(st->curve_json.size()) - 1 == st->opt->update() && !st->opt->done()) {
      st->curve_json.pop_back();  // the finished run's last row: evaluated again with update `done`'s samples
      if (done % config_.at("learn").at("snapshot_every").get<int>() != 0) st->snapshots.erase(done);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path_ + ": damaged checkpoint (" + e.what() + ")");
  }
  return true;
}

}  // namespace

namespace {
// One rollout's result, as it comes back from whichever thread or rank ran it.
struct RolloutOutcome {
  TrotCostTerms terms;
  TrotSummary summary;
};
template <class A>
void Archive(A& a, RolloutOutcome& r) {
  a(r.terms, r.summary);
}
}  // namespace

std::vector<LearningCurveRow> TrotLearner::RunUpdate(LearnRunState* st, int threads, LearnProgress* progress) const {
  // One update: evaluates the pending samples and the current mean (noiseless) in one batch, then
  // hands the weighted costs to PI2 (after the last update, only the final mean is evaluated).
  //
  // The mean's rollout feeds only its learning-curve row (and, in update 0, the cost weights), not
  // the next samples, so when the batch's rollouts fill every worker exactly (10 samples on 2
  // threads) it is deferred to the next batch, which then runs it beside that update's own mean
  // (12 on 2 threads): 5.5 rounds an update instead of 6. Nothing the learner computes changes;
  // only when a row is complete does (one update later), so never with callbacks, which must see
  // each row before the next update.
  EpisodicOptimizer& opt = *st->opt;
  const int u = opt.update();
  const bool last = opt.done();
  const std::vector<Pi2Sample> samples = last ? std::vector<Pi2Sample>{} : opt.Samples();
  const Eigen::VectorXd mean = opt.mean();
  const int draws = options_.randomize_draws;
  int fresh = st->pending ? 1 : 0;  // rollouts this batch runs besides the current mean
  for (const Pi2Sample& s : samples) fresh += s.needs_evaluation ? draws : 0;
  // Every rank must decide alike: across ranks only an explicit thread count is known to all
  // (threads = 0 is each machine's own core count), so there it never defers.
  const int per_rank = threads > 0 ? threads : (ClusterSize() > 1 ? 0 : HardwareThreads());
  const int workers = per_rank * ClusterSize();
  const bool defer = options_.callbacks.empty() && st->have_weights && !last && !st->pending && workers > 1 &&
                     fresh % workers == 0;
  // Jobs: the pending update's mean, this update's mean (unless deferred), then draw j of sample
  // k at first_sample + k * draws + j (learn.randomize_draws).
  const int pending_job = st->pending ? 0 : -1;
  const int mean_job = defer ? -1 : (st->pending ? 1 : 0);
  const int first_sample = (st->pending ? 1 : 0) + (defer ? 0 : 1);
  const int n_jobs = first_sample + static_cast<int>(samples.size()) * draws;
  // The batch spreads over threads and MPI ranks (lib/cluster.h); each rollout depends only on
  // (theta, seeds), so the results are the same wherever it ran.
  const std::vector<RolloutOutcome> outcomes = DistributedMap<RolloutOutcome>(
      n_jobs, threads,
      [&](int i) {
        RolloutOutcome r;
        if (i == pending_job || i == mean_job) {
          r.terms = Rollout(i == pending_job ? st->pending->mean : mean, 0, TrotCostWeights{}, nullptr, &r.summary).raw;
          return r;
        }
        const int k = (i - first_sample) / draws, j = (i - first_sample) % draws;
        if (!samples[k].needs_evaluation) return r;
        r.terms = Rollout(samples[k].theta, StartSeed(u, k), TrotCostWeights{}, nullptr, &r.summary,
                          DisturbanceSeed(u, k, j))
                      .raw;
        return r;
      },
      [&](int) {
        if (progress) progress->RolloutDone(u, n_jobs);
      });
  st->rollouts_run += n_jobs;
  if (!st->have_weights) {
    Require(!outcomes[mean_job].terms.fell, [&] {
      const TrotSummary& s0 = outcomes[mean_job].summary;
      // A rollout fails by falling or by its plant step failing (TrotCostTerms::fell, trot_cost.cpp).
      const std::string why = s0.status != StepStatus::kOk
                                  ? std::string(StepStatusName(s0.status)) + ": " + s0.message
                                  : "fell at " + Fmt("%.2f", s0.fall_time) + " s";
      return "the initial policy fails at " + Fmt("%.2f", options_.speed) + " m/s (" + why +
             "); start from another policy (--params) or another speed";
    });
    st->initial_terms = outcomes[mean_job].terms;
    st->weights = TrotCostWeights::Normalised(st->initial_terms, options_.fall_penalty);
    st->have_weights = true;
  }
  // Falls with no steady part to measure take the initial policy's terms (see trot_cost.h).
  auto weigh = [&](int i) {
    TrotCostTerms t = outcomes[i].terms;
    if (t.fell && !TermsMeasurable(outcomes[i].summary, options_.settle)) CopyMeasuredTerms(st->initial_terms, &t);
    return WeighCost(t, st->weights);
  };
  // A row's mean figures, from the mean's job.
  auto complete = [&](LearningCurveRow* row, int job) {
    row->cost = weigh(job);
    row->mean_speed = outcomes[job].summary.mean_speed;
    row->cot = outcomes[job].summary.cot;
  };
  std::vector<LearningCurveRow> rows;
  if (st->pending) {
    rows.push_back(st->pending->row);
    complete(&rows.back(), pending_job);
    st->pending.reset();
  }
  LearningCurveRow row;
  row.update = u;
  if (!defer) complete(&row, mean_job);
  if (!last) {
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) {
      if (!samples[k].needs_evaluation) continue;
      // The sample's cost: the mean over its draws (one draw: that rollout's cost).
      double total = 0, wcpg = 0;
      bool fell = false;
      for (int j = 0; j < draws; ++j) {
        const TrotCost c = weigh(first_sample + static_cast<int>(k) * draws + j);
        total += c.total;
        wcpg += c.wcpg;
        fell = fell || c.raw.fell;
      }
      costs[k].cost = total / draws;
      costs[k].group_costs = Eigen::Vector2d(wcpg / draws, total / draws);
      if (fell) ++row.failed_rollouts;
    }
    const Pi2UpdateSummary sum = opt.Update(costs);
    row.best_rollout_cost = sum.best_cost;
    row.effective_sample_size = sum.effective_sample_size;
    row.stddev = sum.stddev;
  }
  if (defer)
    st->pending = LearnRunState::Pending{row, mean};
  else
    rows.push_back(row);
  if (u % options_.snapshot_every == 0 || last) st->snapshots[u] = mean;
  return rows;
}

TrotSummary TrotLearner::ValidationRun(const TrotPolicy& policy, const TrotObserver& observer, double duration) const {
  TrotRunOptions ro;
  ro.duration = duration > 0 ? duration : options_.validate;
  ro.settle_time = options_.settle;
  ro.target_speed = options_.speed;
  return RunTrot(model_, plant_, policy, trot_, ro, observer);
}

void TrotLearner::Validate(int threads, LearnResult* result) const {
  // Final check: `validate` s of the learned and of the initial policy, from exact starts.
  const TrotPolicy policies[2] = {result->policy, initial_};
  const std::vector<TrotSummary> out =
      DistributedMap<TrotSummary>(2, threads, [&](int i) { return ValidationRun(policies[i]); });
  result->learned_validation = out[0];
  result->initial_validation = out[1];
}

Pi2Problem TrotLearner::Problem() const {
  Pi2Problem problem;
  problem.initial_mean = space_.initial;
  problem.scale = space_.scale;
  problem.lower = space_.lower;
  problem.upper = space_.upper;
  problem.names = space_.names;
  problem.group_of = space_.group_of;
  problem.group_active_updates = {options_.wcpg_updates, 0};  // GAIN set: always
  problem.group_held = {!options_.Learns(TrotParameterSpace::kWcpgGroup),
                        !options_.Learns(TrotParameterSpace::kGainGroup)};
  if (options_.gain_start > 0) problem.group_first_update = {0, options_.gain_start};
  return problem;
}

LearnResult TrotLearner::Run(const std::string& out_dir, bool resume, int threads, bool show_progress) const {
  // The job: lock the folder, start or resume, run the updates with a checkpoint after each, validate.
  Require(!out_dir.empty(), "learn: no output directory");
  const DirLock lock(out_dir);
  const CheckpointStore store(out_dir, Config());
  store.RemoveStaleTemporaries();
  const auto wall0 = std::chrono::steady_clock::now();

  const Pi2Problem problem = Problem();
  LearnRunState st(options_.optimizer == "cmaes"
                        ? std::unique_ptr<EpisodicOptimizer>(
                              std::make_unique<CmaEsOptimizer>(problem, options_.ToCmaEsOptions()))
                        : std::make_unique<Pi2Optimizer>(problem, options_.ToPi2Options()));
  LearnResult result;
  if (store.Load(resume, &st)) result.resumed_from = st.opt->update();

  const int n_updates = options_.updates;
  std::unique_ptr<LearnProgress> progress;
  if (show_progress) progress = std::make_unique<LearnProgress>(options_.speed, n_updates, st.opt->update());
  while (static_cast<int>(st.curve_json.size()) <= n_updates && !result.stopped) {
    std::vector<LearningCurveRow> rows = RunUpdate(&st, threads, progress.get());
    const double wall = st.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    for (LearningCurveRow& row : rows) {
      row.wall_time = wall;
      st.curve_json.push_back(RowToJson(row));
    }
    store.Write(st, wall);
    for (const LearningCurveRow& row : rows) {
      if (progress) progress->UpdateDone(row, st.curve_json.front().at("cost").at("total").get<double>());
      for (const LearnCallback& callback : options_.callbacks)
        if (callback && callback(row) == LearnCallbackReturn::kStop) result.stopped = true;
    }
  }
  if (progress) progress->Finish();

  result.weights = st.weights;
  for (const Json& r : st.curve_json) result.curve.push_back(RowFromJson(r, result.weights));
  result.snapshots = st.snapshots;
  result.policy = space_.ToPolicy(st.opt->mean());
  const double session = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.rollouts_per_second = session > 0 ? st.rollouts_run / session : 0;
  if (options_.validate > 0 && !result.stopped) Validate(threads, &result);
  return result;
}

// ------------------------------------------------------------------------------------------
// Outputs

namespace {

const char* const kTermNames[] = {"speed", "energy", "joint_limits", "torques", "pitch_roll", "fall", "control"};

std::string LearningCurveCsv(const LearnResult& r) {
  std::ostringstream o;
  o.precision(10);
  o << "update,total,wcpg_total";
  for (const char* n : kTermNames) o << ',' << n;
  o << ",raw_speed_error,raw_cot,raw_joint_limits,raw_torque_sq,raw_pitch_roll_var,fell,raw_control,mean_speed,"
       "best_rollout_cost,effective_sample_size,stddev,failed_rollouts,wall_time\n";
  for (const LearningCurveRow& row : r.curve) {
    const TrotCost& c = row.cost;
    o << row.update << ',' << c.total << ',' << c.wcpg << ',' << c.speed << ',' << c.energy << ',' << c.joint_limits
      << ',' << c.torques << ',' << c.pitch_roll << ',' << c.fall << ',' << c.control << ',' << c.raw.speed << ','
      << c.raw.energy << ',' << c.raw.joint_limits << ',' << c.raw.torques << ',' << c.raw.pitch_roll << ','
      << int(c.raw.fell) << ',' << c.raw.control << ',' << row.mean_speed << ',' << row.best_rollout_cost << ','
      << row.effective_sample_size << ',' << row.stddev << ',' << row.failed_rollouts << ',' << row.wall_time << '\n';
  }
  return o.str();
}

std::string ImpedanceCsv(const LearnResult& r, const TrotParameterSpace& space) {
  std::ostringstream o;
  o.precision(10);
  o << "update,phase,phase_norm,duty";
  for (int k = 0; k < kNumJointGroups; ++k) o << ",kp_" << JointGroupName(k);
  for (int k = 0; k < kNumJointGroups; ++k) o << ",kd_" << JointGroupName(k);
  o << '\n';
  for (const auto& [u, theta] : r.snapshots) {
    const TrotPolicy p = space.ToPolicy(theta);
    const ImpedanceProfile prof = SampleImpedance(p.gains);
    for (size_t i = 0; i < prof.phase.size(); ++i) {
      o << u << ',' << prof.phase[i] << ',' << prof.phase[i] / kTwoPi << ',' << p.wcpg.d;
      for (int k = 0; k < kNumJointGroups; ++k) o << ',' << prof.kp[k][i];
      for (int k = 0; k < kNumJointGroups; ++k) o << ',' << prof.kd[k][i];
      o << '\n';
    }
    o << "\n\n";  // gnuplot data blocks, one per update
  }
  return o.str();
}

// The gnuplot variables of scripts/plots/impedance.gp: final duty factor, snapshot updates, joint groups.
std::map<std::string, std::string> ImpedancePlotVars(const LearnResult& r) {
  std::string updates, groups;
  for (const auto& entry : r.snapshots) updates += (updates.empty() ? "" : " ") + std::to_string(entry.first);
  for (int k = 0; k < kNumJointGroups; ++k) groups += (k ? " " : "") + std::string(JointGroupName(k));
  return {{"duty", FormatNumber(r.policy.wcpg.d)}, {"updates", "'" + updates + "'"}, {"groups", "'" + groups + "'"}};
}

Json SummaryBrief(const TrotSummary& s) {
  return Json{{"fell", s.fell},
              {"mean_speed", s.mean_speed},
              {"speed_error", JsonFiniteOrNull(s.speed_error)},
              {"cot", JsonFiniteOrNull(s.cot)},
              {"pitch_roll_var", s.pitch_roll_var},
              {"max_roll", s.max_roll},
              {"max_pitch", s.max_pitch},
              {"sim_time", s.sim_time}};
}

}  // namespace

Json ValidationJson(const LearnResult& r, const LearnOptions& options) {
  return Json{{"duration", options.validate},
              {"learned", SummaryBrief(r.learned_validation)},
              {"initial", SummaryBrief(r.initial_validation)}};
}

std::vector<std::string> WriteLearnOutputs(const std::string& dir, const LearnResult& r,
                                           const TrotParameterSpace& space, const LearnOptions& options,
                                           const std::string& robot_name) {
  Require(!r.curve.empty(), "WriteLearnOutputs: empty learning curve");
  const LearningCurveRow& first = r.curve.front();
  const LearningCurveRow& last = r.curve.back();
  Json policy = r.policy.ToJsonValue();
  policy["speed"] = options.speed;
  policy["meta"] = Json{{"robot", robot_name},
                        {"updates", last.update},
                        {"seed", options.seed},
                        {"initial_cost", first.cost.total},
                        {"final_cost", last.cost.total}};
  WriteFileAtomic(dir + "/policy.json", policy.dump(2) + "\n");
  WriteFileAtomic(dir + "/learning_curve.csv", LearningCurveCsv(r));
  WriteFileAtomic(dir + "/impedance.csv", ImpedanceCsv(r, space));

  Json stiff = Json::object();
  for (const auto& [u, theta] : r.snapshots) {
    const TrotPolicy p = space.ToPolicy(theta);
    const StanceSwingStiffness m = MeanStiffness(p.gains, p.wcpg.d);
    Json ju = Json::object();
    for (int k = 0; k < kNumJointGroups; ++k)
      ju[JointGroupName(k)] = Json{{"stance", m.stance[k]}, {"swing", m.swing[k]}, {"swing_over_stance", m.swing[k] / m.stance[k]}};
    stiff[std::to_string(u)] = ju;
  }
  Json learn{{"robot", robot_name},
             {"options", ToJson(options)},
             {"weights", ToJson(r.weights)},
             {"initial_cost", ToJson(first.cost)},
             {"final_cost", ToJson(last.cost)},
             {"cost_reduction", 1 - last.cost.total / first.cost.total},
             {"mean_stiffness", stiff},
             {"rollouts_per_second", r.rollouts_per_second},
             {"resumed_from", r.resumed_from},
             {"wall_time", last.wall_time}};
  if (options.validate > 0) learn["validation"] = ValidationJson(r, options);
  WriteFileAtomic(dir + "/learn.json", learn.dump(2) + "\n");

  // Plots: the shipped scripts read the CSVs just written (a seed-Fig.-3-style stacked learning
  // curve and seed-Fig.-4/5-style impedance profiles).
  std::vector<std::string> pngs;
  if (RunPlotScript("learning_curve.gp", dir) == "ok") pngs.push_back(dir + "/learning_curve.png");
  if (RunPlotScript("impedance.gp", dir, ImpedancePlotVars(r)) == "ok") pngs.push_back(dir + "/impedance.png");
  return pngs;
}

}  // namespace gaitlab
