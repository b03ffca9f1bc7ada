// Uses the installed libraries: a HyQ plant from the installed robots settles on the ground, and
// the installed gait-table runtime agrees with the installed speed model. Prints one JSON line.
#include <cmath>
#include <cstdio>
#include <memory>

#include "learn/runtime/gait_runtime.h"
#include "learn/speed_model.h"
#include "plant/plant.h"

int main() {
  const std::string robots = std::string(GAITLAB_DATA) + "/robots/hyq";
  auto model = std::make_shared<const gaitlab::RobotModel>(gaitlab::LoadUrdf(robots + "/hyq.urdf"));
  gaitlab::Plant plant(model, gaitlab::PlantParams());
  plant.PlaceOnGround(0.0);
  const gaitlab::StepResult r = plant.Run(SimTK::Vector(plant.NumJoints(), 0.0), 0.2);
  const gaitlab::SpeedModel sm = gaitlab::SpeedModel::Load(robots + "/gait_table/model.json");
  const auto rt = gaitlab::runtime::GaitRuntime::Load(robots + "/gait_table/runtime.json");
  auto q = rt.NewQuery();
  double worst = 0;
  for (double v = 0; v <= 2.5; v += 0.05) {
    const gaitlab::SpeedPrediction p = sm.PredictDetail(v);
    rt.Predict(v, &q);
    for (size_t k = 0; k < p.mean.size(); ++k)
      worst = std::max({worst, std::abs(q.mean[k] - p.mean[k]) / std::max(1.0, std::abs(p.mean[k])),
                        std::abs(q.sd[k] - p.sd[k]) / std::max(1.0, p.sd[k])});
  }
  std::printf("{\"mass\": %.17g, \"time\": %.17g, \"ok\": %s, \"runtime_vs_model\": %.3g}\n", plant.TotalMass(),
              plant.Time(), r.ok() ? "true" : "false", worst);
  return r.ok() && worst < 1e-12 ? 0 : 1;
}
