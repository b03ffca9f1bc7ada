// Google Benchmark timings of the Simbody operators the plant's implicit contact step and the
// controller's stance dynamics are built from, on HyQ standing (outside ctest; run
// build/test/bench/bench_simbody_operators). Each is measured on a state realized through
// Stage::Dynamics with its articulated-body inertias computed, as in a plant step: what one more
// call costs there. Read the CPU column; compare only on the same machine and build type.
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "plant/plant.h"
#include "plant/scenarios.h"

namespace gaitlab {
namespace {

struct Fixture {
  Plant plant;
  SimTK::State s;
  Fixture() : plant(std::make_shared<const RobotModel>(LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/hyq/hyq.urdf")),
                    PlantParams{}) {
    const JointHold hold = StandOnGround(plant);
    for (int k = 0; k < 300; ++k) plant.Step(hold.Torques(plant));
    s = plant.State();
    plant.System().realize(s, SimTK::Stage::Acceleration);
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_MultiplyByMInv(benchmark::State& st) {
  Fixture& f = Get();
  SimTK::Vector v(f.s.getNU(), 1.0), out;
  for (auto _ : st) {
    f.plant.Matter().multiplyByMInv(f.s, v, out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_MultiplyByMInv);

void BM_CalcM(benchmark::State& st) {
  Fixture& f = Get();
  SimTK::Matrix M;
  for (auto _ : st) {
    f.plant.Matter().calcM(f.s, M);
    benchmark::DoNotOptimize(M(0, 0));
  }
}
BENCHMARK(BM_CalcM);

void BM_SystemJacobianTranspose(benchmark::State& st) {
  Fixture& f = Get();
  SimTK::Vector_<SimTK::SpatialVec> F(f.plant.Matter().getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0.1), SimTK::Vec3(1)));
  SimTK::Vector out;
  for (auto _ : st) {
    f.plant.Matter().multiplyBySystemJacobianTranspose(f.s, F, out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_SystemJacobianTranspose);

void BM_CalcStationJacobianOneFoot(benchmark::State& st) {
  Fixture& f = Get();
  for (auto _ : st) benchmark::DoNotOptimize(f.plant.FootJacobian(0)(0, 0));
}
BENCHMARK(BM_CalcStationJacobianOneFoot);

void BM_ResidualForce(benchmark::State& st) {
  Fixture& f = Get();
  const int nu = f.s.getNU();
  SimTK::Vector udot(nu, 0.1), tau(nu, 0.0), out;
  SimTK::Vector_<SimTK::SpatialVec> F(f.plant.Matter().getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (auto _ : st) {
    f.plant.Matter().calcResidualForceIgnoringConstraints(f.s, tau, F, udot, out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_ResidualForce);

void BM_RealizeDynamicsFromVelocity(benchmark::State& st) {
  Fixture& f = Get();
  SimTK::State s = f.s;
  for (auto _ : st) {
    s.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
    f.plant.System().realize(s, SimTK::Stage::Dynamics);
    benchmark::DoNotOptimize(s.getU()[0]);
  }
}
BENCHMARK(BM_RealizeDynamicsFromVelocity);

}  // namespace
}  // namespace gaitlab

BENCHMARK_MAIN();
