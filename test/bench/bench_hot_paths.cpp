// Google Benchmark timings of gaitlab's hot paths on HyQ (outside ctest; run
// build/test/bench/bench_hot_paths):
//   Dynamics       one right-hand-side evaluation: realize a standing state through
//                  Stage::Acceleration (contact forces, gravity, udot), what an integrator step
//                  costs per evaluation;
//   ContactForces  one contact-force pass: the force on each of the four feet at that state;
//   ControllerTick one TrotController::Compute in a steady trot (the plant's step is not timed);
//   GpPredict      one speed-model GP prediction (10 outputs) at one input.
// Figures are per call; read the CPU column (Time also counts what other processes take of the
// machine; for ControllerTick, Time is this thread's CPU time in Compute alone, and CPU includes
// the untimed plant steps). Compare only on the same machine and build type (Release).
#include <cmath>
#include <ctime>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "gait/trot_controller.h"
#include "gait/trot_policy.h"
#include "learn/gp.h"
#include "plant/plant.h"
#include "plant/scenarios.h"

namespace gaitlab {
namespace {

std::shared_ptr<const RobotModel> Hyq() {
  static const auto m = std::make_shared<const RobotModel>(LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/hyq/hyq.urdf"));
  return m;
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// HyQ standing in its home posture, settled for 0.3 s under the joint hold.
void Stand(Plant& plant) {
  const JointHold hold = StandOnGround(plant);
  for (int k = 0; k < 300; ++k) plant.Step(hold.Torques(plant));
}

void BM_Dynamics(benchmark::State& st) {
  Plant plant(Hyq(), PlantParams{});
  Stand(plant);
  SimTK::State s = plant.State();
  for (auto _ : st) {
    s.invalidateAllCacheAtOrAbove(SimTK::Stage::Position);
    plant.System().realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getUDot()[0]);
  }
}
BENCHMARK(BM_Dynamics);

void BM_ContactForces(benchmark::State& st) {
  Plant plant(Hyq(), PlantParams{});
  Stand(plant);
  for (auto _ : st)
    for (int f = 0; f < plant.NumFeet(); ++f) benchmark::DoNotOptimize(plant.FootContact(f).normal_force);
}
BENCHMARK(BM_ContactForces);

// The trot at 1 m/s as RunTrot starts it: start posture, 0.3 s of hold, then 1 s of trot before
// timing; each timed call is one real tick, the plant stepped in between (untimed). The manual
// time is this thread's CPU time, so that other processes on the machine do not inflate it.
void BM_ControllerTick(benchmark::State& st) {
  Plant plant(Hyq(), PlantParams{});
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), Legs(*Hyq()), 1.0);
  TrotController ctrl(Hyq(), policy);
  const SimTK::Vector start = ctrl.StartPosture(plant);
  const JointHold hold = StandOnGround(plant, 0.0, &start);
  for (int k = 0; k < 300; ++k) plant.Step(hold.Torques(plant));
  plant.ResetTime();
  ctrl.Reset(plant);
  for (int k = 0; k < 1000; ++k) plant.Step(ctrl.Compute(plant));
  for (auto _ : st) {
    const double t0 = ThreadCpuSeconds();
    const SimTK::Vector& tau = ctrl.Compute(plant);
    st.SetIterationTime(ThreadCpuSeconds() - t0);
    if (!plant.Step(tau).ok()) st.SkipWithError("the trot diverged");
  }
}
BENCHMARK(BM_ControllerTick)->UseManualTime()->Iterations(4000);

// A GP over 8 speeds with 10 smooth outputs (the size of one speed-model group).
void BM_GpPredict(benchmark::State& st) {
  GpData data;
  for (int i = 0; i < 8; ++i) {
    const double v = 0.25 * (i + 1);
    data.inputs.push_back(v);
    std::vector<double> row;
    for (int d = 0; d < 10; ++d) row.push_back(std::sin(v + d) + 0.1 * d * v);
    data.targets.push_back(row);
  }
  const GaussianProcess gp = GaussianProcess::Fit(data);
  double v = 0.9;
  for (auto _ : st) {
    benchmark::DoNotOptimize(gp.Predict(v).mean[0]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_GpPredict);

}  // namespace
}  // namespace gaitlab

BENCHMARK_MAIN();
