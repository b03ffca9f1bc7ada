// Cost of the gait-table runtime's per-tick query (learn/runtime/gait_runtime.h) on the shipped
// HyQ table: Predict at a speed (57 parameters, 19 learned policies), one gain at a phase, and
// the full speed model's PredictDetail for comparison.
#include <benchmark/benchmark.h>

#include "learn/runtime/gait_runtime.h"
#include "learn/speed_model.h"

namespace {

const std::string kModel = GAITLAB_SOURCE_DIR "/data/robots/hyq/gait_table/model.json";

void BM_RuntimePredict(benchmark::State& state) {
  const auto rt = gaitlab::runtime::GaitRuntime::FromJson(gaitlab::SpeedModel::Load(kModel).RuntimeJson(), "hyq");
  auto q = rt.NewQuery();
  double v = 0.3;
  for (auto _ : state) {
    rt.Predict(v, &q);
    benchmark::DoNotOptimize(q.mean.data());
    v = v > 1.9 ? 0.3 : v + 1e-3;
  }
}
BENCHMARK(BM_RuntimePredict);

void BM_RuntimePredictMeansOnly(benchmark::State& state) {
  const auto rt = gaitlab::runtime::GaitRuntime::FromJson(gaitlab::SpeedModel::Load(kModel).RuntimeJson(), "hyq");
  auto q = rt.NewQuery();
  double v = 0.3;
  for (auto _ : state) {
    rt.Predict(v, &q, false);
    benchmark::DoNotOptimize(q.mean.data());
    v = v > 1.9 ? 0.3 : v + 1e-3;
  }
}
BENCHMARK(BM_RuntimePredictMeansOnly);

void BM_RuntimeGain(benchmark::State& state) {
  const auto rt = gaitlab::runtime::GaitRuntime::FromJson(gaitlab::SpeedModel::Load(kModel).RuntimeJson(), "hyq");
  auto q = rt.NewQuery();
  rt.Predict(1.0, &q);
  double phase = 0, sd;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rt.Gain(q, gaitlab::runtime::kKp, gaitlab::runtime::kKfe, phase, &sd));
    phase += 0.01;
  }
}
BENCHMARK(BM_RuntimeGain);

void BM_SpeedModelPredictDetail(benchmark::State& state) {
  const gaitlab::SpeedModel model = gaitlab::SpeedModel::Load(kModel);
  double v = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.PredictDetail(v));
    v = v > 1.9 ? 0.3 : v + 1e-3;
  }
}
BENCHMARK(BM_SpeedModelPredictDetail);

}  // namespace

BENCHMARK_MAIN();
