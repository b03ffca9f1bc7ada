// Tests of learn/speed_model.h and learn/gait_table.h: synthetic policies generated from known
// smooth functions of speed (no robot needed), functions drawn from a GP with a known length scale,
// the noise-free interpolation limit, bad inputs naming the culprit, round trips through model.json
// and the gait table, and the profile sd against a Monte Carlo of weight draws.
#include "learn/fit_job.h"
#include "learn/gait_table.h"
#include "learn/speed_model.h"
#include "learn/trot_cost.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "lib/io.h"
#include "lib/random.h"
#include "test/expect_error.h"
#include "lib/math.h"

namespace gaitlab {
namespace {

using test_util::ExpectErrorNaming;
namespace fs = std::filesystem;

// ---- synthetic policies: every learned parameter a known smooth function of speed v ----

double TrueH(double v) { return 0.10 + 0.03 * std::sin(1.2 * v); }
double TrueD(double v) { return 0.65 - 0.12 * v + 0.02 * v * v; }
double TrueF(double v) { return 1.4 + 0.35 * v; }
// Weight i of gain k (0..5: kp HAA, HFE, KFE, kd HAA, HFE, KFE): the RCF weight modulated over speed.
double TrueWeight(double rcf, int k, int i, double v) { return rcf * (1.0 + 0.25 * std::sin(1.3 * v + 0.4 * i + k)); }

TrotPolicy SyntheticPolicy(double v) {
  TrotPolicy p;
  p.wcpg.substeps = 5;  // a fixed field, as gaitlab learn would leave it
  p.wcpg.H = TrueH(v);
  p.wcpg.d = TrueD(v);
  p.wcpg.f = TrueF(v);
  p.wcpg.V = v;
  p.wcpg.L = v * p.wcpg.d / p.wcpg.f;
  p.gains = GainPolicy::RcfDefaults(0.4, 8);
  for (int k = 0; k < 6; ++k) {
    PhaseScheduledGain& g = k < 3 ? p.gains.kp[k] : p.gains.kd[k - 3];
    std::vector<double> w = g.weights();
    for (int i = 0; i < static_cast<int>(w.size()); ++i) w[i] = TrueWeight(w[i], k, i, v);
    g.set_weights(w);
  }
  p.gains.kp_roll = 2000.0 * (1.0 + 0.1 * v * v);
  p.gains.kd_roll = 200.0 + 30.0 * v;
  p.gains.kp_pitch = 2000.0 + 400.0 * std::sin(v);
  p.gains.kd_pitch = 200.0;  // constant: predicted exactly
  return p;
}

std::vector<double> Values(const TrotPolicy& p) {
  std::vector<double> v = {p.wcpg.H, p.wcpg.L, p.wcpg.d, p.wcpg.f, p.wcpg.V};
  for (double x : p.gains.Flatten()) v.push_back(x);
  return v;
}

std::vector<double> TrainingSpeeds() { return {0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75}; }

std::vector<LearnedPolicy> SyntheticSet(const std::vector<double>& speeds) {
  std::vector<LearnedPolicy> set;
  for (double v : speeds) set.push_back({v, SyntheticPolicy(v), "synthetic_v" + std::to_string(v) + ".json"});
  return set;
}

// Options for the noise-free limit of the GP: every group a GP, its noise variance pinned near
// 1e-10 (standardised units).
SpeedModelOptions NoiseFreeOptions() {
  SpeedModelOptions o;
  o.model = "gp";
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    o.gp(g).noise_variance_floor = 1e-12;
    o.gp(g).prior_noise_variance = 1e-10;
    o.gp(g).prior_log_noise_variance_sd = 0.01;
  }
  return o;
}

// A fresh folder under the temp directory, removed with the object.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("gaitlab_speed_model_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

void WritePolicy(const std::string& path, double speed, const TrotPolicy& p) {
  Json j = p.ToJsonValue();
  j["speed"] = speed;
  j["meta"] = {{"note", "synthetic"}};
  MakeDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, j.dump(1));
}

// The synthetic set at `speeds`, but each of the 24 stiffness weights rcf * (1 + 0.2 g(v)) with g
// drawn from a zero-mean, unit-variance GP with squared-exponential length scale `length` (m/s).
std::vector<LearnedPolicy> GpDrawnStiffnessSet(const std::vector<double>& speeds, double length, std::uint32_t seed) {
  const int m = static_cast<int>(speeds.size());
  Eigen::MatrixXd K(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) K(i, j) = std::exp(-std::pow(speeds[i] - speeds[j], 2) / (2 * length * length));
  }
  K.diagonal().array() += 1e-10;
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(K).matrixL();
  RandomStream normal(seed);
  std::vector<LearnedPolicy> set = SyntheticSet(speeds);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 8; ++i) {
      Eigen::VectorXd z(m);
      for (int r = 0; r < m; ++r) z[r] = normal.Normal();
      const Eigen::VectorXd g = L * z;
      for (int r = 0; r < m; ++r) {
        std::vector<double> w = set[r].policy.gains.kp[k].weights();
        w[i] = GainPolicy::RcfDefaults().kp[k].weights()[i] * (1.0 + 0.2 * g[r]);
        set[r].policy.gains.kp[k].set_weights(w);
      }
    }
  }
  return set;
}

std::vector<double> TenSpeeds() {
  std::vector<double> speeds;
  for (int i = 0; i < 10; ++i) speeds.push_back(0.2 + 0.2 * i);
  return speeds;
}

// ---------------------------------------------------------------------------------------------
TEST(SpeedModel, RecoversSmoothParameterSchedulesAtHeldOutSpeeds) {
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  ASSERT_EQ(model.ParameterNames().size(), 5u + 6u * 8u + 4u);
  std::vector<double> held_out;
  for (double v = 0.375; v < 1.75; v += 0.25) held_out.push_back(v);
  const std::vector<std::string>& names = model.ParameterNames();
  for (size_t k = 0; k < names.size(); ++k) {
    double lo = 1e300, hi = -1e300, sum = 0;
    for (double v : TrainingSpeeds()) {
      lo = std::min(lo, Values(SyntheticPolicy(v))[k]);
      hi = std::max(hi, Values(SyntheticPolicy(v))[k]);
    }
    for (double v : held_out) {
      const double e = Values(model.Predict(v))[k] - Values(SyntheticPolicy(v))[k];
      sum += e * e;
    }
    const double rmse = std::sqrt(sum / held_out.size());
    if (hi > lo) {
      EXPECT_LT(rmse, 0.05 * (hi - lo)) << names[k];
    } else {
      EXPECT_EQ(rmse, 0.0) << names[k] << " is constant and must be predicted exactly";
    }
  }
  // The fixed fields are copied, not regressed.
  EXPECT_EQ(model.Predict(0.9).wcpg.substeps, 5);
  EXPECT_EQ(model.Predict(0.9).gains.n_bases(), 8);
}

TEST(SpeedModel, RecoversTheLengthScaleOfStiffnessWeightsDrawnFromAKnownGp) {
  // 24 stiffness weights drawn with l = 0.6 m/s, observed noise-free at 8 speeds over 0.25-2.0 m/s.
  // (Seeds 1-12 gave fitted l = 0.505-0.595 m/s; with 10 speeds 0.55-0.59.)
  constexpr double kLength = 0.6;
  std::vector<double> speeds;
  for (int i = 0; i < 8; ++i) speeds.push_back(0.25 + 0.25 * i);
  const std::vector<LearnedPolicy> set = GpDrawnStiffnessSet(speeds, kLength, 42u);
  const SpeedModel model = SpeedModel::Fit(set);
  const SpeedModelSummary s = model.Summary();
  EXPECT_EQ(s.groups[kGroupKp].group, "kp");
  EXPECT_NEAR(s.groups[kGroupKp].hyperparameters.length_scale, kLength, 0.3 * kLength);
  EXPECT_LT(s.groups[kGroupKp].gradient_check_error, 1e-4);
}

TEST(SpeedModel, InterpolatesTheLearnedPoliciesWithNearZeroSdThereAsTheNoiseGoesToZero) {
  const SpeedModel model = SpeedModel::Fit(GpDrawnStiffnessSet(TenSpeeds(), 0.3, 42u), NoiseFreeOptions());
  const size_t P = model.ParameterNames().size();
  std::vector<double> range(P, 0.0);
  for (size_t k = 0; k < P; ++k) {
    double lo = 1e300, hi = -1e300;
    for (const auto& row : model.training_values()) lo = std::min(lo, row[k]), hi = std::max(hi, row[k]);
    range[k] = hi - lo;
  }
  const std::vector<double>& v = model.speeds();
  for (size_t i = 0; i < v.size(); ++i) {
    const SpeedPrediction p = model.PredictDetail(v[i]);
    EXPECT_FALSE(p.extrapolated);
    for (size_t k = 0; k < P; ++k) {
      if (range[k] == 0) continue;
      EXPECT_NEAR(p.mean[k], model.training_values()[i][k], 1e-4 * range[k]) << model.ParameterNames()[k];
      EXPECT_LT(p.sd[k], 1e-4 * range[k]) << model.ParameterNames()[k];
    }
  }
  // The stiffness weights (l = 0.3 m/s, spacing 0.2): the sd between learned speeds is far above
  // its value at them; beyond the range it grows monotonically towards the prior sd.
  for (int k = 5; k < 5 + 24; ++k) {
    const std::string& name = model.ParameterNames()[k];
    for (size_t i = 0; i + 1 < v.size(); ++i) {
      const double at = model.PredictDetail(v[i]).sd[k], mid = model.PredictDetail(0.5 * (v[i] + v[i + 1])).sd[k];
      EXPECT_GT(mid, 10 * at) << name << " between " << v[i] << " and " << v[i + 1];
    }
    double previous = model.PredictDetail(v.back()).sd[k];
    for (double s : {2.1, 2.3, 2.6, 3.0, 4.0}) {
      const double sd = model.PredictDetail(s).sd[k];
      EXPECT_GT(sd, previous) << name << " at " << s;
      previous = sd;
    }
    EXPECT_NEAR(model.PredictDetail(10.0).sd[k], std::sqrt(model.group(kGroupKp).hyperparameters(0).signal_variance) *
                                                     model.group(kGroupKp).target_scale()[k - 5],
                1e-6 * range[k])
        << name;
  }
}

TEST(SpeedModel, ExtrapolatesExactlyOutsideTheLearnedSpeedRange) {
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  EXPECT_TRUE(model.Extrapolates(0.2499));
  EXPECT_FALSE(model.Extrapolates(0.25));
  EXPECT_FALSE(model.Extrapolates(1.75));
  EXPECT_TRUE(model.Extrapolates(1.7501));
  const Json table = GaitTableJson(model);
  ASSERT_EQ(table["rows"].size(), 43u);  // 0, 0.05, ..., 2.1
  int outside = 0;
  for (const Json& row : table["rows"]) {
    const double s = row["speed"].get<double>();
    EXPECT_EQ(row["extrapolated"].get<bool>(), s < 0.25 || s > 1.75) << s;
    outside += row["extrapolated"].get<bool>();
  }
  EXPECT_EQ(outside, 5 + 7);  // 0-0.2 and 1.8-2.1
  EXPECT_EQ(table["rows"][5]["speed"].get<double>(), 0.25);
  EXPECT_EQ(table["rows"][6]["speed"].get<double>(), 0.3);  // grid speeds are the decimal values
  EXPECT_EQ(table["learned_speeds"].get<std::vector<double>>(), TrainingSpeeds());
}

TEST(SpeedModel, ClampsPredictionsToValidValuesAndSaysSo) {
  SpeedModelOptions o;
  o.max_duty = 0.5;  // the synthetic duty runs 0.63 to 0.50
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()), o);
  const SpeedPrediction p = model.PredictDetail(0.5);
  EXPECT_EQ(p.policy.wcpg.d, 0.5);
  EXPECT_GT(p.raw_mean[2], 0.5);
  ASSERT_EQ(p.clamped.size(), 1u);
  EXPECT_EQ(p.clamped[0], "d");
  const Json table = GaitTableJson(model);
  EXPECT_EQ(table["rows"][10]["speed"].get<double>(), 0.5);
  EXPECT_EQ(table["rows"][10]["clamped"], Json::array({"d"}));
  EXPECT_EQ(table["rows"][10]["wcpg"]["d"]["mean"].get<double>(), 0.5);
}

TEST(SpeedModel, SummaryReportsEachGroupAndTheLeaveOneSpeedOutErrorOfEveryParameter) {
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  const SpeedModelSummary s = model.Summary();
  ASSERT_EQ(s.groups.size(), 4u);
  EXPECT_EQ(s.groups[kGroupWcpg].outputs, 5);
  EXPECT_EQ(s.groups[kGroupKp].outputs, 24);
  EXPECT_EQ(s.groups[kGroupKd].outputs, 24);
  EXPECT_EQ(s.groups[kGroupTrunk].outputs, 4);
  EXPECT_EQ(s.groups[kGroupTrunk].constant_outputs, 1);  // kd_pitch
  ASSERT_EQ(s.parameters.size(), model.ParameterNames().size());
  for (int g = 0; g < kNumSpeedGroups; ++g) {
    EXPECT_LT(s.groups[g].gradient_check_error, 1e-4) << s.groups[g].group;
    EXPECT_GT(s.groups[g].hyperparameters.length_scale, 0.0);
    // The figures are the chosen model's, held out speed by speed (the GP re-centred on the other
    // speeds' mean, as the constant and linear models estimate theirs).
    const GpLooResult loo_of[3] = {PolynomialSpeedModel::Fit(model.group(g), 0).LeaveOneOut(),
                                   PolynomialSpeedModel::Fit(model.group(g), 1).LeaveOneOut(),
                                   model.group(g).LeaveOneOut(true)};
    EXPECT_EQ(s.groups[g].candidates.size(), 3u);
    for (int d = 0; d < model.group(g).num_outputs(); ++d) {
      int k = 0;
      while (model.ParameterNames()[k] != model.group(g).output_names()[d]) ++k;
      const GpLooResult& loo = loo_of[static_cast<int>(model.parameter_model(k))];
      const SpeedParameterLoo* p = nullptr;
      for (const auto& q : s.parameters) {
        if (q.name == model.group(g).output_names()[d]) p = &q;
      }
      ASSERT_NE(p, nullptr);
      EXPECT_EQ(p->rmse, loo.rmse[d]);
      EXPECT_EQ(p->group, SpeedGroupName(g));
      EXPECT_LT(p->relative, 0.1) << p->name;  // smooth schedules: LOO within 10% of the spread
    }
  }
  // The WCPG group fits each parameter its own hyperparameters (the default): the summary says
  // so and gives each one's, not the first's as the group's.
  const SpeedGroupSummary& w = s.groups[kGroupWcpg];
  EXPECT_FALSE(w.shared);
  EXPECT_TRUE(s.groups[kGroupKp].shared && s.groups[kGroupKp].per_output.empty());
  ASSERT_EQ(static_cast<int>(w.per_output.size()), model.group(kGroupWcpg).num_outputs() - w.constant_outputs);
  for (size_t k = 0; k < w.per_output.size(); ++k) {
    const int d = static_cast<int>(k);  // the WCPG set has no constant output here
    EXPECT_EQ(w.per_output[k].name, model.group(kGroupWcpg).output_names()[d]);
    EXPECT_EQ(w.per_output[k].hyperparameters.length_scale, model.group(kGroupWcpg).hyperparameters(d).length_scale);
  }
  const Json wj = s.ToJson()["groups"][kGroupWcpg];
  EXPECT_FALSE(wj.contains("length_scale"));
  EXPECT_EQ(wj["per_output"].size(), w.per_output.size());
  const std::string report = s.Report();
  EXPECT_NE(report.find("per output, below"), std::string::npos);
  EXPECT_NE(report.find("kp_kfe[3]"), std::string::npos);
  EXPECT_NE(report.find("leave-one-speed-out"), std::string::npos);
  EXPECT_EQ(s.ToJson()["parameters"].size(), model.ParameterNames().size());
}

TEST(SpeedModel, SavedAndLoadedModelPredictsIdentically) {
  TempDir dir("roundtrip");
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  model.Save(dir / "model.json");
  const SpeedModel loaded = SpeedModel::Load(dir / "model.json");
  EXPECT_EQ(loaded.speeds(), model.speeds());
  EXPECT_EQ(loaded.sources(), model.sources());
  EXPECT_EQ(loaded.fixed_wcpg(), model.fixed_wcpg());
  for (double v : {0.0, 0.3, 1.1, 1.75, 2.5}) {
    const SpeedPrediction a = model.PredictDetail(v), b = loaded.PredictDetail(v);
    EXPECT_EQ(a.mean, b.mean) << v;
    EXPECT_EQ(a.sd, b.sd) << v;
    EXPECT_EQ(a.sd_mean, b.sd_mean) << v;
    EXPECT_EQ(a.clamped, b.clamped) << v;
  }
  EXPECT_EQ(loaded.Summary().ToJson(), model.Summary().ToJson());
  for (int k = 0; k < static_cast<int>(model.ParameterNames().size()); ++k)
    EXPECT_EQ(loaded.parameter_model(k), model.parameter_model(k));
  Json old = model.ToJson();
  old["version"] = 1;  // GP-only models whose sd left the learning noise out: refused by name
  ExpectErrorNaming([&] { SpeedModel::FromJson(old, "old.json"); }, {"old.json", "version 1"}, true);
  Json broken = model.ToJson();
  broken["groups"].erase("kd");
  ExpectErrorNaming([&] { SpeedModel::FromJson(broken, "broken.json"); }, {"broken.json", "kd"}, true);
}

TEST(SpeedModel, HugeSizesInAModelFileAreRefusedBeforeAllocating) {
  const Json good = SpeedModel::Fit(SyntheticSet(TrainingSpeeds())).ToJson();
  Json bases = good;
  bases["fixed"]["n_bases"] = 100000000;  // once std::bad_alloc after ~35 s
  ExpectErrorNaming([&] { SpeedModel::FromJson(bases, "model.json"); }, {"model.json", "fixed.n_bases", "256"}, true);
  Json few = good;
  few["fixed"]["n_bases"] = 1;
  ExpectErrorNaming([&] { SpeedModel::FromJson(few, "model.json"); }, {"model.json", "fixed.n_bases"}, true);
  Json speeds = good;
  speeds["learned"] = Json::array();
  for (size_t i = 0; i <= kMaxLearnedSpeeds; ++i) speeds["learned"].push_back(good["learned"][0]);
  ExpectErrorNaming([&] { SpeedModel::FromJson(speeds, "model.json"); }, {"model.json", "learned", "1000"}, true);
  Json values = good;
  values["learned"][1]["values"] = std::vector<double>(1000000, 1.0);
  ExpectErrorNaming([&] { SpeedModel::FromJson(values, "model.json"); }, {"model.json", "learned[1].values"}, true);
}

TEST(FitJob, WritesTheModelAndTableOfTheFolderAndNamesTheClampedSpeeds) {
  TempDir dir("fit_job");
  for (double v : TrainingSpeeds()) WritePolicy(dir / ("pol/v" + std::to_string(v) + "/policy.json"), v, SyntheticPolicy(v));
  FitJobOptions o;
  o.policies = dir / "pol";
  o.model_out = dir / "model.json";
  o.table_csv = dir / "table.csv";
  const FitJobSummary s = RunFitJob(o);
  // The same model as a fit in memory of the same policies.
  const SpeedModel direct = SpeedModel::Fit(LoadLearnedPolicies(o.policies), o.fit);
  const SpeedModel saved = SpeedModel::Load(o.model_out);
  EXPECT_EQ(saved.ToJson(), direct.ToJson());
  EXPECT_EQ(ReadFile(o.table_csv), GaitTableCsv(direct));
  EXPECT_FALSE(FileExists(dir / "table.json"));  // not asked for
  EXPECT_EQ(s.sources, direct.sources());
  EXPECT_TRUE(s.plots.empty());
  // Clamped speeds: exactly the grid speeds whose prediction names the parameter.
  for (double v : GaitTableSpeeds(o.fit)) {
    for (const std::string& name : direct.PredictDetail(v).clamped) {
      ASSERT_TRUE(s.clamped.count(name)) << name;
      EXPECT_NE(std::find(s.clamped.at(name).begin(), s.clamped.at(name).end(), v), s.clamped.at(name).end());
    }
  }
  const Json j = s.ToJson(o);
  EXPECT_EQ(j.at("model").get<std::string>(), o.model_out);
  EXPECT_EQ(j.at("table_csv").get<std::string>(), o.table_csv);
  EXPECT_FALSE(j.contains("table_json"));
  FitJobOptions bad = o;
  bad.policies.clear();
  ExpectErrorNaming([&] { RunFitJob(bad); }, {"policies"}, true);
}

TEST(GaitTable, HugeSizesInATableFileAreRefusedBeforeAllocating) {
  const Json good = GaitTableJson(SpeedModel::Fit(SyntheticSet(TrainingSpeeds())));
  Json bases = good;
  bases["fixed"]["n_bases"] = 100000000;
  ExpectErrorNaming([&] { PolicyFromTable(bases, 1.0, "t.json"); }, {"t.json", "fixed.n_bases", "256"}, true);
  Json rows = good;
  rows["rows"] = Json::array();
  for (size_t i = 0; i <= kMaxGaitTableRows; ++i) rows["rows"].push_back(nullptr);
  ExpectErrorNaming([&] { PolicyFromTable(rows, 1.0, "t.json"); }, {"t.json", "rows", "100000"}, true);
  Json weights = good;
  weights["rows"][20]["gains"]["kp_kfe"]["mean"] = std::vector<double>(1000000, 1.0);
  ExpectErrorNaming([&] { PolicyFromTable(weights, 1.0, "t.json"); }, {"t.json", "rows[20].gains.kp_kfe.mean"}, true);
}

TEST(GaitTable, PolicyFromTableAtAGridSpeedEqualsThePredictionThere) {
  TempDir dir("table");
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  WriteGaitTable(model, dir / "gait_table.json", dir / "gait_table.csv");
  for (double v : {0.0, 0.3, 1.1, 2.1}) {
    const TrotPolicy predicted = model.Predict(v);
    EXPECT_EQ(Values(PolicyFromTable(dir / "gait_table.json", v)), Values(predicted)) << v;
    EXPECT_EQ(ToJson(PolicyFromTable(dir / "gait_table.json", v).wcpg), ToJson(predicted.wcpg)) << v;
  }
  // Between grid speeds: linear interpolation of the two rows.
  const Json table = Json::parse(ReadFile(dir / "gait_table.json"));
  const std::vector<double> a = Values(model.Predict(1.1)), b = Values(model.Predict(1.15));
  const std::vector<double> mid = Values(PolicyFromTable(table, 1.1375));
  for (size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(mid[k], 0.25 * a[k] + 0.75 * b[k], 1e-12 * (1 + std::abs(a[k])));
  ExpectErrorNaming([&] { PolicyFromTable(table, 2.2, "t.json"); }, {"t.json", "2.2", "outside"}, true);
  // CSV: one row per grid speed, speed, extrapolated, then value and sd of every parameter.
  const std::string csv = ReadFile(dir / "gait_table.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("speed,extrapolated,H,H_sd,L,L_sd,d,d_sd,f,f_sd,V,V_sd,kp_haa[0],kp_haa[0]_sd", 0), 0u);
  EXPECT_EQ(static_cast<size_t>(std::count(header.begin(), header.end(), ',')), 2 * model.ParameterNames().size() + 2);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 44);
}

TEST(GaitTable, ProfileSdMatchesAMonteCarloOfIndependentWeightDraws) {
  const SpeedModel model = SpeedModel::Fit(SyntheticSet(TrainingSpeeds()));
  const Json table = GaitTableJson(model);
  const Json& row = table["rows"][40];  // 2.0 m/s: extrapolated, so the sd is large
  ASSERT_EQ(row["speed"].get<double>(), 2.0);
  const std::vector<double> mean = row["gains"]["kp_kfe"]["mean"].get<std::vector<double>>();
  const std::vector<double> sd = row["gains"]["kp_kfe"]["sd"].get<std::vector<double>>();
  const Json& profile = row["profiles"]["kp_kfe"];
  const std::vector<double> phase = profile["phase"].get<std::vector<double>>();
  ASSERT_EQ(phase.size(), 64u);
  const PhaseScheduledGain at_mean(mean, model.intersection());
  constexpr int kDraws = 40000;
  RandomStream normal(7u);
  std::vector<double> sum(phase.size(), 0.0), sum2(phase.size(), 0.0);
  for (int s = 0; s < kDraws; ++s) {
    std::vector<double> w(mean.size());
    for (size_t i = 0; i < w.size(); ++i) w[i] = mean[i] + sd[i] * normal.Normal();
    const PhaseScheduledGain g(w, model.intersection());
    for (size_t j = 0; j < phase.size(); ++j) {
      const double x = g.Evaluate(phase[j]);
      sum[j] += x;
      sum2[j] += x * x;
    }
  }
  for (size_t j = 0; j < phase.size(); j += 3) {
    const double m = sum[j] / kDraws, var = sum2[j] / kDraws - m * m;
    EXPECT_NEAR(profile["sd"][j].get<double>(), std::sqrt(var), 0.03 * std::sqrt(var)) << "phase " << phase[j];
    EXPECT_NEAR(profile["mean"][j].get<double>(), at_mean.Evaluate(phase[j]), 1e-9);
  }
}

TEST(SpeedModelInput, LoadsPolicyFilesAndSubfoldersSortedBySpeedAndSkipsOtherJson) {
  TempDir dir("load");
  WritePolicy(dir / "v1.0/policy.json", 1.0, SyntheticPolicy(1.0));
  WritePolicy(dir / "fast.json", 1.5, SyntheticPolicy(1.5));
  WritePolicy(dir / "v0.5/policy.json", 0.5, SyntheticPolicy(0.5));
  WriteFileAtomic(dir / "model.json", "{\"format\": \"gaitlab-speed-model\"}");
  const std::vector<LearnedPolicy> set = LoadLearnedPolicies(dir.path.string());
  ASSERT_EQ(set.size(), 3u);
  EXPECT_EQ(set[0].speed, 0.5);
  EXPECT_EQ(set[1].speed, 1.0);
  EXPECT_EQ(set[2].speed, 1.5);
  EXPECT_EQ(set[2].source, dir / "fast.json");
  EXPECT_EQ(Values(set[1].policy), Values(SyntheticPolicy(1.0)));
}

TEST(SpeedModelInput, OnePolicyIsAnErrorNamingTheFolder) {
  TempDir dir("one");
  WritePolicy(dir / "a.json", 1.0, SyntheticPolicy(1.0));
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {dir.path.string(), ">= 2 speeds", "found 1"}, true);
  ExpectErrorNaming([] { SpeedModel::Fit(SyntheticSet({1.0})); }, {">= 2 speeds", "synthetic_v1"}, true);
}

TEST(SpeedModelInput, PoliciesAtOneSpeedAreReplicatesButOneSpeedAloneIsAnError) {
  TempDir dir("dup");
  WritePolicy(dir / "a.json", 1.0, SyntheticPolicy(1.0));
  WritePolicy(dir / "b.json", 1.0, SyntheticPolicy(1.1));
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {"2 distinct speeds", dir / "a.json", dir / "b.json"},
                    true);
  WritePolicy(dir / "c.json", 0.5, SyntheticPolicy(0.5));
  const std::vector<LearnedPolicy> set = LoadLearnedPolicies(dir.path.string());
  ASSERT_EQ(set.size(), 3u);
  const SpeedModel model = SpeedModel::Fit(set);
  EXPECT_EQ(model.speeds(), (std::vector<double>{0.5, 1.0, 1.0}));
  EXPECT_EQ(model.Summary().groups[kGroupWcpg].replicate_speeds, 1);
}

// A learning folder's learn.json with just the validation fields the screen reads.
void WriteValidation(const std::string& dir, bool learned_fell, double learned_error, double initial_error) {
  const Json v{{"duration", 20.0},
               {"learned", {{"fell", learned_fell}, {"speed_error", learned_error}}},
               {"initial", {{"fell", false}, {"speed_error", initial_error}}}};
  WriteFileAtomic(dir + "/learn.json", Json{{"validation", v}}.dump());
}

TEST(SpeedModelInput, TheScreenDropsPoliciesWhoseValidationFellOrLostTheirSpeed) {
  TempDir dir("screen");
  for (const auto& [name, v] :
       std::vector<std::pair<std::string, double>>{{"v0.5", 0.5}, {"v1", 1.0}, {"v1.5", 1.5}, {"v2", 2.0}, {"v2.5", 2.5}})
    WritePolicy(dir / (name + "/policy.json"), v, SyntheticPolicy(v));
  WritePolicy(dir / "loose.json", 0.75, SyntheticPolicy(0.75));  // no learning folder: nothing to judge by
  WriteValidation(dir / "v0.5", false, 0.01, 0.10);              // better than the initial policy: kept
  WriteValidation(dir / "v1", true, 0.01, 0.10);                 // fell: dropped
  WriteValidation(dir / "v1.5", false, 0.30, 0.20);              // slower than the initial policy: dropped
  WriteValidation(dir / "v2", false, 0.20, 0.20);                // as good as the initial policy: kept
  // Worse than an initial policy that held its speed, but within the cost's speed floor: kept.
  WriteValidation(dir / "v2.5", false, 0.99 * TrotCostFloors{}.speed, 0.001);
  std::vector<LearnedPolicy> set = LoadLearnedPolicies(dir.path.string());
  ASSERT_EQ(set.size(), 6u);
  const std::vector<PolicyScreen> verdicts = ScreenAndCheck(&set, "here");
  ASSERT_EQ(verdicts.size(), 6u);  // input order: by speed
  std::vector<double> kept;
  for (const LearnedPolicy& p : set) kept.push_back(p.speed);
  EXPECT_EQ(kept, (std::vector<double>{0.5, 0.75, 2.0, 2.5}));
  EXPECT_TRUE(verdicts[0].kept && verdicts[1].kept && verdicts[4].kept && verdicts[5].kept);
  EXPECT_FALSE(verdicts[2].kept);
  EXPECT_NE(verdicts[2].reason.find("fell"), std::string::npos) << verdicts[2].reason;
  EXPECT_FALSE(verdicts[3].kept);
  EXPECT_NE(verdicts[3].reason.find("30.0%"), std::string::npos) << verdicts[3].reason;
  EXPECT_NE(verdicts[3].reason.find("20.0%"), std::string::npos) << verdicts[3].reason;
  const std::string report = ScreenReport(verdicts);
  EXPECT_NE(report.find("4 of 6 policies fitted"), std::string::npos) << report;
  EXPECT_NE(report.find(dir / "v1.5/policy.json"), std::string::npos) << report;
  // The fit job applies it unless speed_model.screen is off.
  FitJobOptions o;
  o.policies = dir.path.string();
  o.model_out = dir / "model.json";
  EXPECT_EQ(RunFitJob(o).sources.size(), 4u);
  o.fit.screen = false;
  EXPECT_EQ(RunFitJob(o).sources.size(), 6u);
  EXPECT_TRUE(RunFitJob(o).screened.empty());
}

TEST(SpeedModelInput, TooFewPoliciesLeftByTheScreenOrAMalformedValidationAreErrorsNamingThem) {
  TempDir dir("screen_few");
  WritePolicy(dir / "a/policy.json", 0.5, SyntheticPolicy(0.5));
  WritePolicy(dir / "b/policy.json", 1.0, SyntheticPolicy(1.0));
  WriteValidation(dir / "b", true, 0.0, 0.1);
  std::vector<LearnedPolicy> set = LoadLearnedPolicies(dir.path.string());
  ExpectErrorNaming([&] { ScreenAndCheck(&set, "the folder"); },
                    {"the folder", "fewer than 2", dir / "b/policy.json", "fell", "speed_model.screen"}, true);
  WriteFileAtomic(dir / "b/learn.json", R"({"validation": {"learned": {"fell": false}}})");
  set = LoadLearnedPolicies(dir.path.string());
  ExpectErrorNaming([&] { ScreenLearnedPolicies(&set); }, {dir / "b/learn.json", "speed_error"}, true);
}

// Policies as a learner would give them: at each of `speeds`, `replicates` policies whose WCPG
// follows the synthetic schedules plus learning noise (2% of each value), whose 48 joint-gain
// weights carry no speed information at all (the RCF weight times 1 + 0.1 z, z ~ N(0, 1) per
// policy) and whose trunk gains follow the synthetic schedules plus 2% noise.
std::vector<LearnedPolicy> NoisySet(const std::vector<double>& speeds, int replicates, std::uint64_t seed) {
  RandomStream normal(seed);
  std::vector<LearnedPolicy> set;
  const GainPolicy rcf = GainPolicy::RcfDefaults(0.4, 8);
  for (double v : speeds) {
    for (int r = 0; r < replicates; ++r) {
      TrotPolicy p = SyntheticPolicy(v);
      p.wcpg.H *= 1.0 + 0.02 * normal.Normal();
      p.wcpg.d *= 1.0 + 0.02 * normal.Normal();
      p.wcpg.f *= 1.0 + 0.02 * normal.Normal();
      p.wcpg.V *= 1.0 + 0.02 * normal.Normal();
      p.wcpg.L *= 1.0 + 0.02 * normal.Normal();
      for (int k = 0; k < 6; ++k) {
        PhaseScheduledGain& g = k < 3 ? p.gains.kp[k] : p.gains.kd[k - 3];
        const PhaseScheduledGain& base = k < 3 ? rcf.kp[k] : rcf.kd[k - 3];
        std::vector<double> w = base.weights();
        for (double& x : w) x *= 1.0 + 0.1 * normal.Normal();
        g.set_weights(w);
      }
      p.gains.kp_roll *= 1.0 + 0.02 * normal.Normal();
      p.gains.kd_roll *= 1.0 + 0.02 * normal.Normal();
      p.gains.kp_pitch *= 1.0 + 0.02 * normal.Normal();
      p.gains.kd_pitch *= 1.0 + 0.02 * normal.Normal();
      set.push_back({v, p, "noisy_v" + std::to_string(v) + "_r" + std::to_string(r)});
    }
  }
  return set;
}

SpeedModelOptions AutoOptions() {
  SpeedModelOptions o;
  o.model = "auto";
  return o;
}

TEST(SpeedModel, AutoGivesAGroupWithNoSpeedInformationTheConstantModelWithTheLearningNoiseAsItsSd) {
  const SpeedModel model = SpeedModel::Fit(NoisySet(TrainingSpeeds(), 3, 11), AutoOptions());
  EXPECT_TRUE(model.Summary().groups[kGroupWcpg].per_output_models);
  EXPECT_EQ(model.group_model(kGroupKp), SpeedModelKind::kConstant);
  EXPECT_EQ(model.group_model(kGroupKd), SpeedModelKind::kConstant);
  EXPECT_NE(model.parameter_model(4), SpeedModelKind::kConstant);  // V follows the speed
  EXPECT_NE(model.parameter_model(3), SpeedModelKind::kConstant);  // f too
  const SpeedModelSummary s = model.Summary();
  // The weights' true sd is 10% of the RCF weight.  The replicates' pooled sd (14 degrees of
  // freedom per weight), the model's noise sd and the predicted sd of a new policy (the mean of 21
  // policies adds ~2%) all find it: over the 48 weights the mean square of estimate / truth is
  // within 15% of 1 (672 degrees of freedom: > 3 sigma), and every single ratio within the 99.9%
  // range of a chi distribution with 14 degrees of freedom ([0.47, 1.6], widened to [0.45, 1.8]).
  const GainPolicy rcf = GainPolicy::RcfDefaults(0.4, 8);
  const std::vector<double> truth = rcf.Flatten();
  const SpeedPrediction p = model.PredictDetail(0.9);
  double r2[3] = {0, 0, 0};
  int weights = 0;
  for (size_t k = 0; k < s.parameters.size(); ++k) {
    const SpeedParameterLoo& q = s.parameters[k];
    if (q.group != "kp" && q.group != "kd") continue;
    const double sd = 0.1 * truth[k - 5];
    const double ratio[3] = {q.replicate_sd / sd, q.model_noise_sd / sd, p.sd[k] / sd};
    for (int j = 0; j < 3; ++j) {
      EXPECT_GT(ratio[j], 0.45) << q.name << " estimate " << j;
      EXPECT_LT(ratio[j], 1.8) << q.name << " estimate " << j;
      r2[j] += ratio[j] * ratio[j];
    }
    ++weights;
    // The mean of n = 21 policies under the constant model: sd_mean / sd = 1 / sqrt(n + 1) (+ prior).
    EXPECT_NEAR(p.sd_mean[k] / p.sd[k], 1.0 / std::sqrt(22.0), 0.01) << q.name;
  }
  ASSERT_EQ(weights, 48);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(r2[j] / weights, 1.0, 0.15) << "estimate " << j;
  for (const SpeedGroupSummary& g : s.groups) {
    EXPECT_GE(g.calibration, 0.5) << g.group;
    EXPECT_LE(g.calibration, 2.0) << g.group;
  }
}

TEST(SpeedModel, SdOfANewPolicyCoversPoliciesLearnedAtUnseenSpeeds) {
  // Independent check of the sd: draw new noisy policies at speeds between and beside the learned
  // ones from the same process, and compare their distance from the prediction with the sd.
  for (const char* kind : {"gp", "auto"}) {
    SpeedModelOptions o;
    o.model = kind;
    const SpeedModel model = SpeedModel::Fit(NoisySet(TrainingSpeeds(), 3, 12), o);
    const std::vector<LearnedPolicy> fresh = NoisySet({0.4, 0.9, 1.1, 1.6}, 5, 99);
    double z2[kNumSpeedGroups] = {0, 0, 0, 0};
    int count[kNumSpeedGroups] = {0, 0, 0, 0};
    for (const LearnedPolicy& lp : fresh) {
      const SpeedPrediction p = model.PredictDetail(lp.speed);
      const std::vector<double> truth = Values(lp.policy);
      for (size_t k = 0; k < truth.size(); ++k) {
        if (p.sd[k] == 0.0) continue;  // kd_pitch: constant in the synthetic schedules
        const int g = model.GroupOf(static_cast<int>(k));
        z2[g] += std::pow((truth[k] - p.raw_mean[k]) / p.sd[k], 2);
        ++count[g];
      }
    }
    for (int g = 0; g < kNumSpeedGroups; ++g) {
      const double rms = std::sqrt(z2[g] / count[g]);
      EXPECT_GT(rms, 0.5) << SpeedGroupName(g) << " " << kind;
      EXPECT_LT(rms, 2.0) << SpeedGroupName(g) << " " << kind;
    }
  }
}

TEST(SpeedModel, WithReplicatesTheGpOfAGroupWithNoSpeedInformationIsFlatWithTheLearningNoiseAsItsSd) {
  // The default GP on the noisy set: the joint-gain weights carry no speed information, and the
  // replicates tell the GP so: its noise takes most of the standardised variance, and its
  // prediction of a new policy's sd is the weights' true sd (10%), as the constant model's.
  const SpeedModel model = SpeedModel::Fit(NoisySet(TrainingSpeeds(), 3, 11));
  EXPECT_EQ(model.group_model(kGroupKp), SpeedModelKind::kGp);
  EXPECT_GT(model.group(kGroupKp).hyperparameters(0).noise_variance, 0.7);
  const std::vector<double> truth = GainPolicy::RcfDefaults(0.4, 8).Flatten();
  const SpeedPrediction p = model.PredictDetail(0.9);
  double r2 = 0.0;
  for (int k = 5; k < 5 + 48; ++k) r2 += std::pow(p.sd[k] / (0.1 * truth[k - 5]), 2);
  EXPECT_NEAR(r2 / 48, 1.0, 0.2);
  const SpeedModelSummary s = model.Summary();
  EXPECT_EQ(s.groups[kGroupKp].auto_models[0], SpeedModelKind::kConstant);  // and auto would say so
  EXPECT_NE(s.groups[kGroupKp].reason.find("auto would choose constant"), std::string::npos) << s.groups[kGroupKp].reason;
}

TEST(SpeedModel, TheModelOptionForcesOneModelOnEveryGroup) {
  for (const char* kind : {"constant", "linear", "gp"}) {
    SpeedModelOptions o;
    o.model = kind;
    const SpeedModel model = SpeedModel::Fit(NoisySet(TrainingSpeeds(), 2, 13), o);
    for (int g = 0; g < kNumSpeedGroups; ++g) EXPECT_STREQ(SpeedModelKindName(model.group_model(g)), kind);
    EXPECT_FALSE(model.Summary().groups[kGroupWcpg].per_output_models);
  }
}

TEST(SpeedModelInput, BadSpeedsAreErrorsNamingTheFile) {
  TempDir dir("speed");
  WritePolicy(dir / "a.json", 1.0, SyntheticPolicy(1.0));
  WritePolicy(dir / "b.json", -0.5, SyntheticPolicy(0.5));
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {dir / "b.json", "speed", "-0.5"}, true);
  Json j = SyntheticPolicy(0.5).ToJsonValue();
  WriteFileAtomic(dir / "b.json", j.dump());  // a policy with no speed
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {dir / "b.json", "speed"}, true);
  j["speed"] = "fast";
  WriteFileAtomic(dir / "b.json", j.dump());
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {dir / "b.json", "speed", "fast"}, true);
  std::vector<LearnedPolicy> set = SyntheticSet({0.5, 1.0});
  set[1].speed = std::numeric_limits<double>::infinity();
  ExpectErrorNaming([&] { SpeedModel::Fit(set); }, {set[1].source, "speed"}, true);
}

TEST(SpeedModelInput, NanInAPolicyIsAnErrorNamingTheFileAndParameter) {
  TempDir dir("nan");
  WritePolicy(dir / "a.json", 1.0, SyntheticPolicy(1.0));
  std::string text = SyntheticPolicy(0.5).ToJsonValue().dump();
  text.replace(text.find("\"H\":") + 4, text.find(',', text.find("\"H\":")) - text.find("\"H\":") - 4, "NaN");
  WriteFileAtomic(dir / "b.json", "{\"speed\": 0.5, " + text.substr(1));  // NaN as Python's json writes it
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); }, {dir / "b.json"}, true);
  std::vector<LearnedPolicy> set = SyntheticSet({0.5, 1.0, 1.5});
  std::vector<double> w = set[2].policy.gains.kd[kKFE].weights();
  w[3] = std::numeric_limits<double>::quiet_NaN();
  set[2].policy.gains.kd[kKFE].set_weights(w);
  ExpectErrorNaming([&] { SpeedModel::Fit(set); }, {set[2].source, "kd_kfe[3]", "not finite"}, true);
}

TEST(SpeedModelInput, MismatchedParameterSetsAreAnErrorNamingBothFiles) {
  TempDir dir("mismatch");
  WritePolicy(dir / "a.json", 0.5, SyntheticPolicy(0.5));
  TrotPolicy ten = SyntheticPolicy(1.0);
  ten.gains = GainPolicy::RcfDefaults(0.4, 10);
  WritePolicy(dir / "b.json", 1.0, ten);
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); },
                    {"mismatched parameter sets", dir / "a.json", dir / "b.json", "Von Mises", "10"}, true);
  TrotPolicy other = SyntheticPolicy(1.0);
  other.wcpg.k_coup = 0.25;  // a fixed field that differs
  WritePolicy(dir / "b.json", 1.0, other);
  ExpectErrorNaming([&] { LoadLearnedPolicies(dir.path.string()); },
                    {"mismatched parameter sets", dir / "a.json", dir / "b.json", "wcpg.k_coup"}, true);
}

TEST(SpeedModelOptionsValidation, EachInvalidOptionIsRejectedByName) {
  const std::vector<std::pair<std::string, std::function<void(SpeedModelOptions*)>>> cases = {
      {"grid_min", [](SpeedModelOptions* o) { o->grid_min = -1; }},
      {"grid_max", [](SpeedModelOptions* o) { o->grid_max = -0.5; }},
      {"grid_step", [](SpeedModelOptions* o) { o->grid_step = 0; }},
      {"phase_samples", [](SpeedModelOptions* o) { o->phase_samples = 1; }},
      {"min_duty", [](SpeedModelOptions* o) { o->min_duty = 0; }},
      {"max_duty", [](SpeedModelOptions* o) { o->max_duty = 1; }},
      {"min_step_height", [](SpeedModelOptions* o) { o->min_step_height = 0; }},
      {"min_frequency", [](SpeedModelOptions* o) { o->min_frequency = std::nan(""); }},
      {"gp_kd: restarts", [](SpeedModelOptions* o) { o->kd_gp.restarts = -1; }},
      {"model", [](SpeedModelOptions* o) { o->model = "cubic"; }},
      {"simpler_within", [](SpeedModelOptions* o) { o->simpler_within = -0.1; }},
  };
  EXPECT_TRUE(SpeedModelOptions{}.IsValid(nullptr));
  for (const auto& [name, breaker] : cases) {
    SpeedModelOptions o;
    breaker(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << name;
    EXPECT_NE(why.find(name), std::string::npos) << why;
    ExpectErrorNaming([&] { SpeedModel::Fit(SyntheticSet(TrainingSpeeds()), o); }, {name});
  }
}

}  // namespace
}  // namespace gaitlab
