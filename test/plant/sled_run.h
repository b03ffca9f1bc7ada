// The sled-on-a-slope run shared by the contact tests (test/plant/test_contact.cpp) and the
// drop-in limitation program (test/adhoc/slope_drop_in.cpp).
#pragma once

#include <cmath>

#include "plant/plant.h"
#include "plant/scenarios.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace test_util {

struct SlopeRun {
  double creep = 0;         // m, down-slope displacement of the centre of mass
  double acceleration = 0;  // m/s^2, least-squares slope of the down-slope speed after t_fit
  StepResult status;
};

// A 10 kg sled (four spheres of 2 cm at the corners of a 30 x 20 cm rectangle, centre of mass
// 2 cm above the ground) released at rest on ground inclined by theta, all four spheres
// touching. Production configuration: default contact and integrator.
// equilibrium = true: released at rest in static equilibrium (SettleAtStaticEquilibrium: Hertz
// depth and friction anchors loaded with the static forces); false: dropped in at zero
// penetration with unloaded anchors.
inline SlopeRun RunSled(double theta, double duration, double t_fit, bool equilibrium = false) {
  PlantParams p = test_util::PlantParamsUnderTest();
  p.ground.slope = theta;
  Plant plant(Model(SledUrdf(10.0, 0.15, 0.10, 0.02, theta), "sled"), p);
  plant.PlaceOnGround(0.0);
  if (equilibrium) SettleAtStaticEquilibrium(plant);
  const SimTK::Vec3 down(-std::cos(theta), 0, -std::sin(theta));  // the surface rises along +x
  const SimTK::Vec3 start = plant.CenterOfMass();
  LineFit fit;
  SlopeRun out;
  const int ticks = int(std::lround(duration / p.sim.control_period));
  for (int k = 0; k < ticks; ++k) {
    out.status = plant.Step(SimTK::Vector(0));
    if (!out.status.ok()) return out;
    if (plant.Time() > t_fit) fit.Add(plant.Time(), ~plant.BaseVelocity()[1] * down);
  }
  out.creep = ~(plant.CenterOfMass() - start) * down;
  out.acceleration = fit.n > 1 ? fit.Slope() : 0;
  return out;
}

}  // namespace test_util
}  // namespace gaitlab
