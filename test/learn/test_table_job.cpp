// The table job: per-speed learning, resume, the speed-model fit and the files it promises.
#include "learn/table_job.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "learn/speed_list.h"
#include "lib/io.h"
#include "lib/json.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

namespace fs = std::filesystem;
using test_util::Hyq;

// Two speeds with tiny learning settings: a few seconds in all.
TableJobOptions TinyJob(const std::string& out, std::vector<std::string>* log) {
  TableJobOptions o;
  o.speeds = {0.5, 1.0};
  o.out_dir = out;
  o.threads = 2;
  o.progress = false;
  o.learn.updates = 2;
  o.learn.rollouts = 4;
  o.learn.episode = 3;
  o.learn.validate = 2.5;
  o.log = [log](const std::string& line) { log->push_back(line); };
  return o;
}

class TableJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = ::testing::TempDir() + "/gaitlab_table_job_" + std::to_string(::getpid());
    fs::remove_all(out_);
    summary_ = new TableJobSummary(RunTableJob(Hyq(), PlantParams{}, TrotParams{}, TinyJob(out_, &log_)));
  }
  static void TearDownTestSuite() {
    delete summary_;
    fs::remove_all(out_);
  }
  static std::string out_;
  static std::vector<std::string> log_;
  static TableJobSummary* summary_;
};
std::string TableJob::out_;
std::vector<std::string> TableJob::log_;
TableJobSummary* TableJob::summary_ = nullptr;

TEST_F(TableJob, WritesEveryFileItPromises) {
  for (const char* f : {"model.json", "gait_table.json", "gait_table.csv", "table.json", "plots/wcpg.dat",
                        "plots/kp_kfe_surface.dat", "plots/kp_kfe_learned.dat", "plots/liftoff.dat",
                        "plots/wcpg_learned.dat"})
    EXPECT_TRUE(FileExists(out_ + "/" + f)) << f;
  for (double v : {0.5, 1.0}) {
    for (const char* f : {"policy.json", "learn.json", "learning_curve.csv", "checkpoint.json"})
      EXPECT_TRUE(FileExists(SpeedDir(out_ + "/policies", v) + "/" + f)) << v << " " << f;
  }
  // The gnuplot script is shipped, not written into the output.
  EXPECT_FALSE(FileExists(out_ + "/plots/gait_table.gp"));
  if (summary_->plots == "ok") {
    EXPECT_TRUE(FileExists(out_ + "/plots/kp_kfe_surface.png"));
    EXPECT_TRUE(FileExists(out_ + "/plots/wcpg_vs_speed.png"));
  }
}

TEST_F(TableJob, ItsRecordAgreesWithWhatTheLearnerWrote) {
  const Json table = ReadJsonFile(out_ + "/table.json");
  ASSERT_EQ(summary_->speeds.size(), 2u);
  EXPECT_EQ(table.at("speeds").size(), 2u);
  double learning = 0;
  for (size_t i = 0; i < 2; ++i) {
    const TableSpeedRecord& r = summary_->speeds[i];
    EXPECT_TRUE(r.learned_now);
    const Json learn = ReadJsonFile(r.dir + "/learn.json");
    const Json meta = ReadJsonFile(r.dir + "/policy.json").at("meta");
    EXPECT_EQ(r.initial_cost, meta.at("initial_cost").get<double>());
    EXPECT_EQ(r.final_cost, meta.at("final_cost").get<double>());
    EXPECT_EQ(r.cost_reduction, 1 - r.final_cost / r.initial_cost);
    EXPECT_EQ(r.wall_time, learn.at("wall_time").get<double>());
    EXPECT_EQ(r.validation, learn.at("validation"));
    EXPECT_EQ(r.validation.at("duration").get<double>(), 2.5);
    EXPECT_EQ(table.at("speeds")[i].at("final_cost").get<double>(), r.final_cost);
    learning += r.wall_time;
  }
  EXPECT_EQ(summary_->learning_wall_time, learning);
  EXPECT_GE(summary_->session_wall_time, 0.0);
  EXPECT_EQ(table.at("robot").get<std::string>(), Hyq()->name);
}

TEST_F(TableJob, TheModelPredictsTheLearnedPoliciesAtTheLearnedSpeedsWithinTheNoise) {
  const SpeedModel model = SpeedModel::Load(out_ + "/model.json");
  ASSERT_EQ(model.speeds(), (std::vector<double>{0.5, 1.0}));
  const std::vector<LearnedPolicy> policies = LoadLearnedPolicies(out_ + "/policies");
  ASSERT_EQ(policies.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const double v = model.speeds()[i];
    ASSERT_EQ(policies[i].speed, v);
    // The learned values as the policy file holds them: H, L, d, f, V, then the flattened gains.
    const WcpgParams& w = policies[i].policy.wcpg;
    std::vector<double> learned = {w.H, w.L, w.d, w.f, w.V};
    const std::vector<double> gains = policies[i].policy.gains.Flatten();
    learned.insert(learned.end(), gains.begin(), gains.end());
    const SpeedPrediction p = model.PredictDetail(v);
    ASSERT_EQ(p.raw_mean.size(), learned.size());
    for (size_t k = 0; k < learned.size(); ++k) {
      const int g = model.GroupOf(static_cast<int>(k));
      const GaussianProcess& gp = model.group(g);
      const int d = static_cast<int>(k) - [&] {
        int begin = 0;
        while (model.GroupOf(begin) != g) ++begin;
        return begin;
      }();
      // The noise sd of this output in its own units: sqrt(sn2 + floor) x its standardisation scale.
      const double noise_sd = std::sqrt(gp.hyperparameters(d).noise_variance + gp.options().noise_variance_floor) *
                              gp.target_scale()[d];
      EXPECT_LE(std::abs(p.raw_mean[k] - learned[k]), 2 * noise_sd + 1e-12 * std::abs(learned[k]))
          << model.ParameterNames()[k] << " at " << v << " m/s";
    }
  }
}

TEST_F(TableJob, EarlierWorkWithoutResumeIsAnErrorNamingTheFolder) {
  std::vector<std::string> log;
  test_util::ExpectErrorNaming([&] { RunTableJob(Hyq(), PlantParams{}, TrotParams{}, TinyJob(out_, &log)); },
                               {SpeedDir(out_ + "/policies", 0.5), "--resume"}, true);
}

TEST_F(TableJob, ResumeKeepsFinishedSpeedsAndLearnsTheRestAsBefore) {
  const std::string slow = SpeedDir(out_ + "/policies", 0.5), fast = SpeedDir(out_ + "/policies", 1.0);
  const std::string slow_policy = ReadFile(slow + "/policy.json"), fast_policy = ReadFile(fast + "/policy.json");
  const std::string model = ReadFile(out_ + "/model.json"), table = ReadFile(out_ + "/gait_table.csv");
  fs::remove_all(fast);  // as if the job had been stopped before the second speed
  std::vector<std::string> log;
  TableJobOptions o = TinyJob(out_, &log);
  o.resume = true;
  const TableJobSummary s = RunTableJob(Hyq(), PlantParams{}, TrotParams{}, o);
  ASSERT_EQ(s.speeds.size(), 2u);
  EXPECT_FALSE(s.speeds[0].learned_now);
  EXPECT_TRUE(s.speeds[1].learned_now);
  EXPECT_NE(std::find(log.begin(), log.end(), "[1/2] 0.50 m/s: done earlier, kept"), log.end());
  // The kept speed keeps its record; the relearned one is the same run; so the fit is the same.
  EXPECT_EQ(s.speeds[0].final_cost, summary_->speeds[0].final_cost);
  EXPECT_EQ(s.speeds[0].validation, summary_->speeds[0].validation);
  EXPECT_EQ(ReadFile(slow + "/policy.json"), slow_policy);
  EXPECT_EQ(ReadFile(fast + "/policy.json"), fast_policy);
  EXPECT_EQ(ReadFile(out_ + "/model.json"), model);
  EXPECT_EQ(ReadFile(out_ + "/gait_table.csv"), table);
}

TEST(TableJobReplicates, EachSpeedIsLearnedWithEverySeedAndTheModelSeesTheReplicates) {
  const std::string out = ::testing::TempDir() + "/gaitlab_table_replicates_" + std::to_string(::getpid());
  fs::remove_all(out);
  std::vector<std::string> log;
  TableJobOptions o = TinyJob(out, &log);
  o.replicates = 2;
  o.learn.seed = 5;
  // Runs this short need not beat the initial policy in their validation; the screen (tested in
  // test_speed_model) would then leave them out, and this test is about the replicates.
  o.fit.screen = false;
  const TableJobSummary s = RunTableJob(Hyq(), PlantParams{}, TrotParams{}, o);
  ASSERT_EQ(s.speeds.size(), 4u);
  EXPECT_TRUE(s.screened.empty());
  const double speeds[4] = {0.5, 0.5, 1.0, 1.0};
  const int seeds[4] = {5, 6, 5, 6};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s.speeds[i].speed, speeds[i]);
    EXPECT_EQ(s.speeds[i].seed, seeds[i]);
    // Each run's own learn.json says which seed it was learned with.
    const Json lj = ReadJsonFile(s.speeds[i].dir + "/learn.json");
    EXPECT_EQ(lj.at("options").at("seed").get<int>(), seeds[i]) << s.speeds[i].dir;
  }
  EXPECT_EQ(s.speeds[1].dir, SpeedDir(out + "/policies", 0.5) + "_seed6");
  // Different seeds, different policies: the scatter the model takes as the learning noise.
  const std::vector<LearnedPolicy> policies = LoadLearnedPolicies(out + "/policies");
  ASSERT_EQ(policies.size(), 4u);
  EXPECT_NE(policies[0].policy.wcpg.H, policies[1].policy.wcpg.H);
  const SpeedModel model = SpeedModel::Load(out + "/model.json");
  EXPECT_EQ(model.speeds(), (std::vector<double>{0.5, 0.5, 1.0, 1.0}));
  EXPECT_EQ(model.Summary().groups[kGroupWcpg].replicate_speeds, 2);
  EXPECT_GT(model.Summary().parameters[0].replicate_sd, 0.0);
  // Resuming the finished job keeps all four runs.
  o.resume = true;
  log.clear();
  const TableJobSummary again = RunTableJob(Hyq(), PlantParams{}, TrotParams{}, o);
  EXPECT_EQ(std::count_if(log.begin(), log.end(), [](const std::string& l) { return l.find("done earlier, kept") != std::string::npos; }), 4);
  EXPECT_EQ(again.speeds[3].final_cost, s.speeds[3].final_cost);
  // With the screen: one verdict per run, and the model holds exactly the policies kept.
  o.fit.screen = true;
  const TableJobSummary screened = RunTableJob(Hyq(), PlantParams{}, TrotParams{}, o);
  ASSERT_EQ(screened.screened.size(), 4u);
  std::vector<std::string> kept;
  for (const PolicyScreen& v : screened.screened)
    if (v.kept) kept.push_back(v.source);
  EXPECT_EQ(SpeedModel::Load(out + "/model.json").sources(), kept);
  EXPECT_EQ(ReadJsonFile(out + "/table.json").at("screened").size(), 4u);
  fs::remove_all(out);
}

// A speed whose policy learned from the RCF default falls in its validation is learned again
// from the lower speed's policy (WarmStartPolicy), its first run deleted. HyQ at 15% of its
// effort limits, 3 s episodes (the RCF default's first rollout stands) and one update: the
// policies learned from the RCF default at 0.5 and 1.5 m/s fall in the 10 s validation (the
// RCF default itself trots 10 s at 0.5 m/s and falls at 8.2 s at 1.5 m/s). Every speed
// learned from the RCF default validated without a fall, every retried one started from the
// lower speed's final policy carried to its speed, and at least one was retried.
TEST(TableJobRetry, AFallingValidationIsLearnedAgainFromTheLowerSpeed) {
  const std::string out = ::testing::TempDir() + "/gaitlab_table_retry_" + std::to_string(::getpid());
  fs::remove_all(out);
  std::vector<std::string> log;
  TableJobOptions o = TinyJob(out, &log);
  o.speeds = {0.3, 0.5, 1.5};
  o.learn.updates = 1;
  o.learn.validate = 10;
  o.fit.screen = false;  // the speed model over these crippled runs is not what is tested
  PlantParams plant;
  plant.limits.effort_fraction = 0.15;
  const TableJobSummary s = RunTableJob(Hyq(), plant, TrotParams{}, o);
  ASSERT_EQ(s.speeds.size(), 3u);
  const Json table = ReadJsonFile(out + "/table.json");
  int retried = 0;
  for (size_t i = 0; i < s.speeds.size(); ++i) {
    const TableSpeedRecord& r = s.speeds[i];
    const std::string dir = SpeedDir(out + "/policies", r.speed);
    const bool fell = r.validation.at("learned").at("fell").get<bool>();
    EXPECT_EQ(table.at("speeds").at(i).at("start"), r.start) << r.speed;
    if (r.start == "rcf default") {
      EXPECT_FALSE(fell) << r.speed << " m/s fell in its validation and was kept";
      EXPECT_FALSE(FileExists(dir + "/initial_policy.json")) << r.speed;
      continue;
    }
    ASSERT_GT(i, 0u);
    ++retried;
    EXPECT_EQ(r.start, dir + "/initial_policy.json") << r.speed;
    const double from = s.speeds[i - 1].speed;
    const std::string lower_path = SpeedDir(out + "/policies", from) + "/policy.json";
    TrotPolicy lower;
    lower.FromJsonValue(ReadJsonFile(lower_path), lower_path);
    EXPECT_EQ(ReadJsonFile(dir + "/initial_policy.json"), WarmStartPolicy(lower, from, r.speed).ToJsonValue()) << r.speed;
  }
  EXPECT_GE(retried, 1);
  const int logged = static_cast<int>(std::count_if(log.begin(), log.end(), [](const std::string& l) {
    return l.find("fell in the validation: learning again") != std::string::npos;
  }));
  EXPECT_EQ(logged, retried);
  fs::remove_all(out);
}

// The warm start of a speed whose RCF default fails: the lower speed's learned policy with the
// stride's speed and length scaled by the speed ratio, everything else as learned.
TEST(TableJobWarmStart, ScalesVAndLAndKeepsTheRest) {
  TrotPolicy learned;
  learned.wcpg = RcfTrotParams(1.4);
  learned.wcpg.V = 1.47;
  learned.wcpg.L = 0.31;
  learned.gains.kp_roll = 123.0;
  const TrotPolicy p = WarmStartPolicy(learned, 1.4, 1.6);
  EXPECT_NEAR(p.wcpg.V, 1.47 * 1.6 / 1.4, 1e-15);
  EXPECT_NEAR(p.wcpg.L, 0.31 * 1.6 / 1.4, 1e-15);
  EXPECT_EQ(p.wcpg.H, learned.wcpg.H);
  EXPECT_EQ(p.wcpg.d, learned.wcpg.d);
  EXPECT_EQ(p.wcpg.f, learned.wcpg.f);
  EXPECT_EQ(p.gains.kp_roll, 123.0);
  EXPECT_EQ(p.gains.Flatten(), learned.gains.Flatten());
  test_util::ExpectErrorNaming([&] { WarmStartPolicy(learned, 0.0, 1.0); }, {"from_speed"});
}

TEST(TableJobOptions, NamesWhatIsWrong) {
  std::vector<std::string> log;
  TableJobOptions o = TinyJob("out", &log);
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.speeds = {1.0};
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"speeds", "at least 2"}, true);
  o = TinyJob("out", &log);
  o.speeds = {1.0, 0.5};
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"ascending"}, true);
  o = TinyJob("out", &log);
  o.learn.rollouts = 0;
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"learn", "rollouts"}, true);
  o = TinyJob("out", &log);
  o.fit.grid_step = 0;
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"grid_step"}, true);
  o = TinyJob("", &log);
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"out_dir"}, true);
  o = TinyJob("out", &log);
  o.replicates = 0;
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"replicates"}, true);
}

}  // namespace
}  // namespace gaitlab
