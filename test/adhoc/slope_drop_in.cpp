// Known limitation, measured (an adhoc program: built, not in ctest).
//
// A 10 kg sled (four 2 cm spheres at the corners of a 30 x 20 cm rectangle) dropped in at zero
// penetration, friction anchors unloaded, on ground inclined at 0.8 atan(mu_s) = 36 deg should
// stick: static friction can hold it. It moves ~1.40 mm in 2 s instead: 0.73 mm is the sticking
// anchor's elastic deflection (tan(theta) contact.stick_length), the rest is slip while the
// lightly damped contact rings after release. Raising contact.tangential_time or
// contact.dissipation enough to stop it makes the explicit 0.5 ms step unstable on HyQ's light
// shanks (measured: trot-pattern slip > 100 mm). Once settled the sled does not creep, and
// released in static equilibrium it sticks (test/plant/test_contact.cpp,
// ContactSlope.SettledSledDoesNotCreepBelowTheFrictionAngle and
// SledReleasedInEquilibriumSticksBelowTheFrictionAngle).
//
// Prints the creep; exits 0 if it is below 1 mm (the limitation is gone: move this back into
// the suite), 1 while the limitation holds.
#include <cmath>
#include <cstdio>

#include "lib/math.h"
#include "test/plant/sled_run.h"

int main() {
  using namespace gaitlab;
  const ContactParams c;
  const double theta = 0.8 * std::atan(c.static_friction);
  const test_util::SlopeRun r = test_util::RunSled(theta, 2.0, 1.0);  // dropped in: anchors unloaded
  if (!r.status.ok()) {
    std::printf("sled run failed: %s\n", r.status.message.c_str());
    return 2;
  }
  std::printf("slope %.2f deg (0.8 atan mu_s), dropped in: creep %.4e m in 2 s (anchor deflection %.4e m; "
              "a stick would be < 1e-3 m), speed trend %.3e m/s^2\n",
              theta * 180 / kPi, r.creep, std::tan(theta) * c.stick_length, r.acceleration);
  return std::abs(r.creep) < 1e-3 ? 0 : 1;
}
