// The gait-table runtime (learn/runtime/gait_runtime.h) against the full speed model it was
// exported from: every parameter's clamped and raw mean, both sds and the clamp flags at 351
// speeds through and beyond the learned range equal SpeedModel::PredictDetail to 1e-12; the
// impedance schedule equals the predicted policy's own PhaseScheduledGain; the schedule's sd is
// the activation-weighted sum of the weights' variances; the constant and linear models' path
// too; and Predict and the gain calls allocate nothing.
#include "learn/runtime/gait_runtime.h"

#include <atomic>
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "learn/speed_model.h"

// Every malloc of the process counted while g_counting (the gait runtime must not allocate per
// query; Eigen allocates with malloc, not operator new). Not under ASan, which owns malloc.
#if !defined(__SANITIZE_ADDRESS__)
#define GAITLAB_COUNT_MALLOC 1
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
static std::atomic<bool> g_counting{false};
static std::atomic<long> g_mallocs{0};
extern "C" void* malloc(size_t n) {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (g_counting) ++g_mallocs;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting) ++g_mallocs;
  return __libc_realloc(p, n);
}
#endif

namespace gaitlab {
namespace {

const std::string kHyqModel = GAITLAB_SOURCE_DIR "/data/robots/hyq/gait_table/model.json";

void ExpectEqualToModel(const SpeedModel& model, const runtime::GaitRuntime& rt, double lo, double hi) {
  runtime::GaitQuery q = rt.NewQuery();
  ASSERT_EQ(rt.Names(), model.ParameterNames());
  int clamped_seen = 0, extrapolated_seen = 0;
  for (int i = 0; i <= 350; ++i) {
    const double v = lo + (hi - lo) * i / 350.0;
    const SpeedPrediction p = model.PredictDetail(v);
    rt.Predict(v, &q);
    EXPECT_EQ(q.extrapolated, p.extrapolated) << v;
    extrapolated_seen += q.extrapolated;
    for (size_t k = 0; k < p.mean.size(); ++k) {
      const double tol = 1e-12 * std::max(1.0, std::abs(p.raw_mean[k]));
      EXPECT_NEAR(q.raw_mean[k], p.raw_mean[k], tol) << p.speed << " " << rt.Names()[k];
      EXPECT_NEAR(q.mean[k], p.mean[k], tol) << p.speed << " " << rt.Names()[k];
      EXPECT_NEAR(q.sd[k], p.sd[k], 1e-12 * std::max(1.0, p.sd[k])) << p.speed << " " << rt.Names()[k];
      EXPECT_NEAR(q.sd_mean[k], p.sd_mean[k], 1e-12 * std::max(1.0, p.sd_mean[k])) << p.speed << " " << rt.Names()[k];
      const bool named = std::find(p.clamped.begin(), p.clamped.end(), rt.Names()[k]) != p.clamped.end();
      EXPECT_EQ(bool(q.clamped[k]), named) << p.speed << " " << rt.Names()[k];
      clamped_seen += named;
    }
    // The impedance schedule: the predicted policy's own gains over the phase, and their sd.
    const int n = rt.NumBases();
    for (double phase : {0.0, 0.7, 2.0, 3.3, 5.9, 8.0}) {
      for (int kind = 0; kind < 2; ++kind)
        for (int g = 0; g < 3; ++g) {
          const PhaseScheduledGain& gain = kind == 0 ? p.policy.gains.kp[g] : p.policy.gains.kd[g];
          double sd = 0;
          const double value = rt.Gain(q, runtime::GainKind(kind), runtime::JointGroupIndex(g), phase, &sd);
          EXPECT_NEAR(value, gain.Evaluate(phase), 1e-12 * std::max(1.0, std::abs(value)));
          std::vector<double> a(static_cast<size_t>(n));
          gain.Activations(phase, a.data());
          const int first = 5 + (3 * kind + g) * n;
          double var = 0;
          for (int b = 0; b < n; ++b) var += a[b] * a[b] * p.sd[first + b] * p.sd[first + b];
          EXPECT_NEAR(sd, std::sqrt(var), 1e-12 * std::max(1.0, sd));
        }
    }
    double sd_roll;
    EXPECT_NEAR(rt.Trunk(q, runtime::kKpRoll, &sd_roll), p.policy.gains.kp_roll, 1e-12 * p.policy.gains.kp_roll);
    EXPECT_DOUBLE_EQ(q.Wcpg(runtime::kF), p.policy.wcpg.f);
  }
  EXPECT_GT(extrapolated_seen, 0);
  (void)clamped_seen;
}

TEST(GaitRuntime, EqualsTheShippedHyqSpeedModel) {
  const SpeedModel model = SpeedModel::Load(kHyqModel);
  const runtime::GaitRuntime rt = runtime::GaitRuntime::FromJson(model.RuntimeJson(), "hyq runtime");
  ExpectEqualToModel(model, rt, -0.5, 3.0);
}

TEST(GaitRuntime, ReadsTheSpeedModelFileItself) {
  // model.json factorised by the runtime (no runtime.json): the same predictions.
  const SpeedModel model = SpeedModel::Load(kHyqModel);
  ExpectEqualToModel(model, runtime::GaitRuntime::Load(kHyqModel), -0.5, 3.0);
}

TEST(GaitRuntime, EqualsConstantAndLinearModelsToo) {
  const SpeedModel shipped = SpeedModel::Load(kHyqModel);
  std::vector<LearnedPolicy> policies;
  for (size_t i = 0; i < shipped.speeds().size(); ++i)
    policies.push_back({shipped.speeds()[i],
                        PolicyFromValues(shipped.training_values()[i], shipped.ToJson()["fixed"]["wcpg"], 8, 0.3,
                                         "policy " + std::to_string(i)),
                        "policy " + std::to_string(i)});
  for (const char* kind : {"constant", "linear"}) {
    SpeedModelOptions o;
    o.model = kind;
    const SpeedModel model = SpeedModel::Fit(policies, o);
    for (int g = 0; g < kNumSpeedGroups; ++g) ASSERT_EQ(SpeedModelKindName(model.group_model(g)), std::string(kind));
    const runtime::GaitRuntime rt = runtime::GaitRuntime::FromJson(model.RuntimeJson(), kind);
    ExpectEqualToModel(model, rt, -0.5, 3.0);
    ExpectEqualToModel(model, runtime::GaitRuntime::FromJson(model.ToJson(), kind), -0.5, 3.0);
  }
}

TEST(GaitRuntime, QueriesDoNotAllocate) {
#ifndef GAITLAB_COUNT_MALLOC
  GTEST_SKIP() << "malloc is not counted under ASan";
#else
  const runtime::GaitRuntime rt = runtime::GaitRuntime::FromJson(SpeedModel::Load(kHyqModel).RuntimeJson(), "hyq");
  runtime::GaitQuery q = rt.NewQuery();
  double sum = 0, sd = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 1000; ++i) {
    rt.Predict(0.002 * i, &q);
    sum += rt.Gain(q, runtime::kKp, runtime::kKfe, 0.01 * i, &sd) + rt.Trunk(q, runtime::kKdPitch) + q.Wcpg(runtime::kV);
  }
  g_counting = false;
  EXPECT_EQ(g_mallocs.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  // And the counter counts: a vector does allocate.
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  g_counting = false;
  EXPECT_GE(g_mallocs.load(), 2);
  delete v;
#endif
}

TEST(GaitRuntime, BadFilesAreOneErrorNamingTheField) {
  const Json good = SpeedModel::Load(kHyqModel).RuntimeJson();
  auto expect = [](Json j, const std::string& what) {
    try {
      runtime::GaitRuntime::FromJson(j, "t.json");
      ADD_FAILURE() << "no error for " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Json j = good;
  j["format"] = "x";
  expect(j, "not a gaitlab gait runtime file");
  j = good;
  j["outputs"][7]["alpha"].erase(0);
  expect(j, "runtime.outputs[7].alpha has");
  j = good;
  j["outputs"][9]["kind"] = "spline";
  expect(j, "runtime.outputs[9].kind");
  j = good;
  j["matrices"][0].erase(0);
  expect(j, "matrix of");
  j = good;
  j["n_bases"] = 1;
  expect(j, "n_bases");
  EXPECT_THROW(runtime::GaitRuntime::Load("/nonexistent/runtime.json"), std::runtime_error);
}

}  // namespace
}  // namespace gaitlab
