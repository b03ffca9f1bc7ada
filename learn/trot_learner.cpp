#include "learn/trot_learner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include "lib/io.h"
#include "lib/parallel.h"
#include "lib/plot.h"
#include "lib/progress.h"
#include "lib/math.h"

namespace gaitlab {

namespace {

const char* const kCheckpointFormat = "gaitlab.learn_checkpoint";

std::string Fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

Json VecToJson(const Eigen::VectorXd& v) { return Json(std::vector<double>(v.data(), v.data() + v.size())); }

Json RowToJson(const LearningCurveRow& r) {
  return Json{{"update", r.update},
              {"cost", ToJson(r.cost)},
              {"mean_speed", r.mean_speed},
              {"cot", std::isfinite(r.cot) ? Json(r.cot) : Json(nullptr)},
              {"best_rollout_cost", r.best_rollout_cost},
              {"effective_sample_size", r.effective_sample_size},
              {"stddev", r.stddev},
              {"failed_rollouts", r.failed_rollouts},
              {"wall_time", r.wall_time}};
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
  r.update = j.at("update").get<int>();
  r.cost = WeighCost(TermsFromJson(j.at("cost").at("raw")), w);
  r.mean_speed = j.at("mean_speed").get<double>();
  r.cot = j.at("cot").is_null() ? SimTK::Infinity : j.at("cot").get<double>();
  r.best_rollout_cost = j.at("best_rollout_cost").get<double>();
  r.effective_sample_size = j.at("effective_sample_size").get<double>();
  r.stddev = j.at("stddev").get<double>();
  r.failed_rollouts = j.at("failed_rollouts").get<int>();
  r.wall_time = j.at("wall_time").get<double>();
  return r;
}

// The first path at which two JSON values differ ("" if equal).
std::string FirstDifference(const Json& a, const Json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return path + "." + it.key();
      const std::string d = FirstDifference(*it, b[it.key()], path + "." + it.key());
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path + "." + it.key();
    return "";
  }
  return a == b ? "" : path;
}

uint64_t StartSeed(int seed, int update, int rollout) {
  // Distinct and non-zero for every (seed, update, rollout) with update, rollout < 2^20.
  return 1 + ((static_cast<uint64_t>(static_cast<uint32_t>(seed)) << 40) |
              (static_cast<uint64_t>(update) << 20) | static_cast<uint64_t>(rollout));
}

}  // namespace

// ------------------------------------------------------------------------------------------

bool LearnOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!std::isfinite(speed) || speed < 0 || speed > 3) return fail("speed must be in [0, 3] m/s");
  if (updates < 1 || updates > 100000) return fail("updates must be in [1, 100000]");
  if (rollouts < 2 || rollouts > 10000) return fail("rollouts must be in [2, 10000]");
  if (reused < -1 || 2 * reused > rollouts) return fail("reused must be -1 (half) or in [0, rollouts/2]");
  if (wcpg_updates < 1) return fail("wcpg_updates must be >= 1");
  if (!std::isfinite(episode) || episode <= 0 || episode > 1e4) return fail("episode must be in (0, 1e4] s");
  if (!std::isfinite(settle) || settle < 0 || settle >= episode) return fail("settle must be in [0, episode) s");
  if (!std::isfinite(eliteness) || eliteness <= 0) return fail("eliteness must be > 0");
  if (!std::isfinite(initial_stddev) || initial_stddev <= 0) return fail("initial_stddev must be > 0");
  if (!std::isfinite(noise_decay) || noise_decay <= 0 || noise_decay > 1) return fail("noise_decay must be in (0, 1]");
  if (!std::isfinite(noise_floor) || noise_floor < 0 || noise_floor > 1) return fail("noise_floor must be in [0, 1]");
  if (!std::isfinite(wcpg_scale) || wcpg_scale <= 0 || wcpg_scale > 1) return fail("wcpg_scale must be in (0, 1]");
  if (!std::isfinite(gain_scale) || gain_scale <= 0 || gain_scale > 1) return fail("gain_scale must be in (0, 1]");
  if (!std::isfinite(fall_penalty) || fall_penalty < 0) return fail("fall_penalty must be >= 0");
  if (!std::isfinite(start_noise) || start_noise < 0 || start_noise > 0.2) return fail("start_noise must be in [0, 0.2] rad");
  if (snapshot_every < 1) return fail("snapshot_every must be >= 1");
  if (!std::isfinite(validate) || validate < 0 || (validate > 0 && validate <= settle))
    return fail("validate must be 0 or longer than settle (s)");
  return true;
}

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

TrotCost TrotLearner::Rollout(const Eigen::VectorXd& theta, uint64_t start_seed, const TrotCostWeights& w,
                              const TrotCostTerms* fallback, TrotSummary* summary) const {
  TrotRunOptions ro;
  ro.duration = options_.episode;
  ro.settle_time = options_.settle;
  ro.seed = options_.start_noise > 0 ? start_seed : 0;
  ro.start_noise = options_.start_noise;
  ro.target_speed = options_.speed;
  TrotSummary s;
  TrotCostTerms t;
  try {
    s = RunTrot(model_, plant_, space_.ToPolicy(theta), trot_, ro);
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

LearnResult TrotLearner::Run(const std::string& out_dir, bool resume, int threads, bool show_progress) const {
  Require(!out_dir.empty(), "learn: no output directory");
  MakeDirectories(out_dir);
  const std::string ckpt_path = out_dir + "/checkpoint.json";
  const Json config = Config();
  const auto wall0 = std::chrono::steady_clock::now();
  double wall_before = 0;  // seconds spent in earlier sessions

  Pi2Options po;
  po.mode = "episodic";
  po.rollouts = options_.rollouts;
  po.reused = options_.Reused();
  po.reevaluate_reused = true;
  po.updates = options_.updates;
  po.eliteness = options_.eliteness;
  po.seed = options_.seed;
  po.initial_stddev = options_.initial_stddev;
  po.noise_schedule = "geometric";
  po.noise_decay = options_.noise_decay;
  po.noise_floor = options_.noise_floor;
  Pi2Problem problem;
  problem.initial_mean = space_.initial;
  problem.scale = space_.scale;
  problem.lower = space_.lower;
  problem.upper = space_.upper;
  problem.names = space_.names;
  problem.group_of = space_.group_of;
  problem.group_active_updates = {options_.wcpg_updates, 0};  // GAIN set: always

  LearnResult result;
  Pi2Optimizer opt(problem, po);
  bool have_weights = false;
  TrotCostTerms initial_terms;
  std::vector<Json> curve_json;
  std::map<int, Eigen::VectorXd> snapshots;

  if (FileExists(ckpt_path)) {
    Require(resume, ckpt_path + " exists: pass --resume to continue that run, or choose another --out");
    Json ck;
    try {
      ck = Json::parse(ReadFile(ckpt_path));
    } catch (const nlohmann::json::exception& e) {
      throw Error(ckpt_path + ": not a readable checkpoint (" + e.what() + ")");
    }
    try {
      Require(ck.at("format") == kCheckpointFormat, ckpt_path + ": not a gaitlab learn checkpoint");
      const std::string diff = FirstDifference(ck.at("config"), config, "config");
      Require(diff.empty(), ckpt_path + ": written with other settings (first difference: " + diff +
                                "); resume with the same options or choose another --out");
      opt = Pi2Optimizer::FromJson(ck.at("optimizer"));
      initial_terms = TermsFromJson(ck.at("initial_terms"));
      FromJson(ck.at("weights"), "weights", &result.weights);
      have_weights = true;
      for (const Json& r : ck.at("curve")) curve_json.push_back(r);
      for (auto it = ck.at("snapshots").begin(); it != ck.at("snapshots").end(); ++it) {
        const std::vector<double> v = it->get<std::vector<double>>();
        snapshots[std::stoi(it.key())] = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<int>(v.size()));
      }
      wall_before = ck.at("wall_time").get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(ckpt_path + ": damaged checkpoint (" + e.what() + ")");
    }
    result.resumed_from = opt.update();
  }

  const int n_updates = options_.updates;
  std::unique_ptr<Progress> bar;
  if (show_progress) {
    char label[64];
    std::snprintf(label, sizeof label, "learn %.2f m/s", options_.speed);
    bar = std::make_unique<Progress>(label, n_updates + 1);
    if (opt.update() > 0) bar->Update(opt.update(), "resumed");
  }
  std::mutex bar_mutex;
  long rollouts_run = 0;
  std::string status;

  auto write_checkpoint = [&](double wall_now) {
    Json snaps = Json::object();
    for (const auto& [u, v] : snapshots) snaps[std::to_string(u)] = VecToJson(v);
    const Json ck{{"format", kCheckpointFormat},
                  {"version", 1},
                  {"config", config},
                  {"initial_terms", ToJson(initial_terms)},
                  {"weights", ToJson(result.weights)},
                  {"optimizer", opt.ToJson()},
                  {"curve", curve_json},
                  {"snapshots", snaps},
                  {"wall_time", wall_now}};
    WriteFileAtomic(ckpt_path, ck.dump() + "\n");
  };
  auto elapsed = [&] {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };

  // Updates: each batch evaluates the pending samples and the current mean (noiseless) together.
  while (static_cast<int>(curve_json.size()) <= n_updates) {
    const int u = opt.update();
    const bool last = opt.done();  // only the final mean is left to evaluate
    const std::vector<Pi2Sample> samples = last ? std::vector<Pi2Sample>{} : opt.Samples();
    const Eigen::VectorXd mean = opt.mean();
    const int n_jobs = 1 + static_cast<int>(samples.size());
    std::vector<TrotCostTerms> terms(n_jobs);
    std::vector<TrotSummary> summaries(n_jobs);
    int finished = 0;
    ParallelFor(n_jobs, threads, [&](int i, int) {
      const bool noiseless = i == 0;
      if (!noiseless && !samples[i - 1].needs_evaluation) return;
      const Eigen::VectorXd& theta = noiseless ? mean : samples[i - 1].theta;
      const TrotCost c = Rollout(theta, noiseless ? 0 : StartSeed(options_.seed, u, i - 1), TrotCostWeights{},
                                 nullptr, &summaries[i]);
      terms[i] = c.raw;
      if (bar) {
        std::lock_guard<std::mutex> lock(bar_mutex);
        ++finished;
        bar->Update(u + static_cast<double>(finished) / (n_jobs + 1), status);  // the update itself ends it
      }
    });
    rollouts_run += n_jobs;
    if (!have_weights) {
      Require(!terms[0].fell, "the initial policy fails at " + Fmt("%.2f", options_.speed) +
                                  " m/s (fell or diverged: " + summaries[0].message +
                                  "); start from another policy (--params) or another speed");
      initial_terms = terms[0];
      result.weights = TrotCostWeights::Normalised(initial_terms, options_.fall_penalty);
      have_weights = true;
    }
    // Falls with no steady part to measure take the initial policy's terms (see trot_cost.h).
    auto weigh = [&](int i) {
      TrotCostTerms t = terms[i];
      if (t.fell && !TermsMeasurable(summaries[i], options_.settle)) CopyMeasuredTerms(initial_terms, &t);
      return WeighCost(t, result.weights);
    };
    LearningCurveRow row;
    row.update = u;
    row.cost = weigh(0);
    row.mean_speed = summaries[0].mean_speed;
    row.cot = summaries[0].cot;
    if (!last) {
      std::vector<Pi2RolloutCost> costs(samples.size());
      for (size_t k = 0; k < samples.size(); ++k) {
        if (!samples[k].needs_evaluation) continue;
        const TrotCost c = weigh(static_cast<int>(k) + 1);
        costs[k].cost = c.total;
        costs[k].group_costs = Eigen::Vector2d(c.wcpg, c.total);
        if (c.raw.fell) ++row.failed_rollouts;
      }
      const Pi2UpdateSummary sum = opt.Update(costs);
      row.best_rollout_cost = sum.best_cost;
      row.effective_sample_size = sum.effective_sample_size;
      row.stddev = sum.stddev;
    }
    if (u % options_.snapshot_every == 0 || last) snapshots[u] = mean;
    row.wall_time = elapsed();
    curve_json.push_back(RowToJson(row));
    write_checkpoint(row.wall_time);
    const double c0 = curve_json.front().at("cost").at("total").get<double>();
    status = "cost " + Fmt("%.3f", row.cost.total) + " (" + Fmt("%+.1f", 100 * (row.cost.total / c0 - 1)) + "%)";
    if (bar && u + 1 < n_updates + 1) bar->Update(u + 1, status);
    if (after_update) after_update(u);
  }
  if (bar) bar->Finish(status);

  for (const Json& r : curve_json) result.curve.push_back(RowFromJson(r, result.weights));
  result.snapshots = snapshots;
  result.policy = space_.ToPolicy(opt.mean());
  const double session = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.rollouts_per_second = session > 0 ? rollouts_run / session : 0;

  if (options_.validate > 0) {
    TrotRunOptions ro;
    ro.duration = options_.validate;
    ro.settle_time = options_.settle;
    ro.target_speed = options_.speed;
    const TrotPolicy policies[2] = {result.policy, initial_};
    TrotSummary out[2];
    ParallelFor(2, threads, [&](int i, int) { out[i] = RunTrot(model_, plant_, policies[i], trot_, ro); });
    result.learned_validation = out[0];
    result.initial_validation = out[1];
  }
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

// Gnuplot: a seed-Fig.-3-style stacked learning curve and seed-Fig.-4/5-style impedance profiles.
std::string PlotScript(const LearnResult& r, double duty_final) {
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 1000,600 font ',10'\n"
    << "set output 'learning_curve.png'\nset title 'Noiseless cost per term (stacked)'\n"
    << "set xlabel 'update'\nset ylabel 'cost'\nset key outside right\nset style fill solid 0.8 noborder\n";
  // Columns: 4 speed 5 energy 6 joint_limits 7 torques 8 pitch_roll 9 fall 10 control.
  const char* labels[] = {"speed tracking", "energy (CoT)", "joint limits", "torques", "pitch-roll variance", "fall",
                          "control (gains)"};
  const char* colours[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#e6c229", "#444444", "#e377c2"};
  g << "plot ";
  for (int top = 6; top >= 0; --top) {
    std::string sum;
    for (int c = 0; c <= top; ++c) sum += (c ? "+$" : "$") + std::to_string(4 + c);
    g << "'learning_curve.csv' every ::1 using 1:(" << sum << ") with filledcurves x1 lc rgb '" << colours[top]
      << "' title '" << labels[top] << "'" << ", ";
  }
  g << "'learning_curve.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'total'\n";
  g << "set output 'impedance.png'\nset terminal pngcairo size 1200,700 font ',10'\nunset title\n"
    << "set multiplot layout 2,3 title 'Impedance over the gait phase (TD = touch-down, TO = take-off at the final "
       "duty factor)'\nset xlabel 'normalised phase'\nset key top right font ',8'\nset xrange [0:1]\n";
  for (int kind = 0; kind < 2; ++kind) {
    for (int k = 0; k < kNumJointGroups; ++k) {
      const int col = 5 + kind * 3 + k;
      g << "unset arrow\nset arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'\n"
        << "set arrow from " << duty_final << ", graph 0 to " << duty_final << ", graph 1 nohead dt 2 lc rgb 'gray'\n"
        << "set label 1 'TD' at graph 0.01, graph 0.95\nset label 2 'TO' at " << duty_final << ", graph 0.95\n"
        << "set ylabel '" << (kind == 0 ? "KP " : "KD ") << JointGroupName(k)
        << (kind == 0 ? " [Nm/rad]" : " [Nm s/rad]") << "'\nplot ";
      int b = 0;
      for (const auto& entry : r.snapshots) {
        g << (b ? ", " : "") << "'impedance.csv' index " << b << " using 3:" << col << " with lines lw 2 title 'update "
          << entry.first << "'";
        ++b;
      }
      g << "\n";
    }
  }
  g << "unset multiplot\n";
  return g.str();
}

Json SummaryBrief(const TrotSummary& s) {
  return Json{{"fell", s.fell},
              {"mean_speed", s.mean_speed},
              {"speed_error", std::isfinite(s.speed_error) ? Json(s.speed_error) : Json(nullptr)},
              {"cot", std::isfinite(s.cot) ? Json(s.cot) : Json(nullptr)},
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

  std::vector<std::string> pngs;
  WriteFileAtomic(dir + "/plots.gp", PlotScript(r, r.policy.wcpg.d));
  if (RunGnuplot(dir + "/plots.gp") != "ok") return pngs;
  pngs = {dir + "/learning_curve.png", dir + "/impedance.png"};
  return pngs;
}

}  // namespace gaitlab
