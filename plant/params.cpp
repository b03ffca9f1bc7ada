#include "plant/params.h"

namespace gaitlab {
namespace {
bool Positive(double x) { return std::isfinite(x) && x > 0; }
bool NonNegative(double x) { return std::isfinite(x) && x >= 0; }
}  // namespace

bool ContactParams::IsValid(std::string* why) const {
  if (model != "elastic_anchor" && model != "smooth_sphere" && model != "hunt_crossley")
    return Fail(why, "contact.model '" + model + "' is unknown (elastic_anchor, smooth_sphere, hunt_crossley)");
  if (!Positive(stiffness)) return Fail(why, "contact.stiffness must be > 0 Pa");
  if (!NonNegative(dissipation)) return Fail(why, "contact.dissipation must be >= 0 s/m");
  if (!NonNegative(static_friction)) return Fail(why, "contact.static_friction must be >= 0");
  if (!NonNegative(dynamic_friction) || dynamic_friction > static_friction)
    return Fail(why, "contact.dynamic_friction must be in [0, static_friction]");
  if (!Positive(transition_velocity)) return Fail(why, "contact.transition_velocity must be > 0 m/s");
  if (!Positive(stick_length)) return Fail(why, "contact.stick_length must be > 0 m");
  if (!NonNegative(tangential_time)) return Fail(why, "contact.tangential_time must be >= 0 s");
  return true;
}

bool GroundParams::IsValid(std::string* why) const {
  if (!std::isfinite(height)) return Fail(why, "ground.height must be finite");
  if (!std::isfinite(slope) || std::abs(slope) >= 1.2)
    return Fail(why, "ground.slope must be a finite angle in (-1.2, 1.2) rad");
  return true;
}

bool LimitParams::IsValid(std::string* why) const {
  if (!NonNegative(stop_stiffness)) return Fail(why, "limits.stop_stiffness must be >= 0");
  if (!NonNegative(stop_damping)) return Fail(why, "limits.stop_damping must be >= 0");
  return true;
}

bool SimParams::IsFixedStep() const {
  return integrator == "semi_explicit_euler" || integrator == "simbody_semi_explicit_euler" ||
         integrator == "explicit_euler" || integrator == "rk2";
}

bool SimParams::IsValid(std::string* why) const {
  if (!Positive(control_period) || control_period > 0.1)
    return Fail(why, "sim.control_period must be in (0, 0.1] s");
  static const char* kNames[] = {"semi_explicit_euler", "simbody_semi_explicit_euler", "semi_explicit_euler2", "explicit_euler", "rk2",
                                 "rk3", "rkm", "rkf", "verlet", "cpodes"};
  bool known = false;
  for (const char* n : kNames) known |= integrator == n;
  if (!known) return Fail(why, "sim.integrator '" + integrator + "' is unknown");
  if (!Positive(accuracy) || accuracy > 1) return Fail(why, "sim.accuracy must be in (0, 1]");
  if (!Positive(step) || step > control_period * (1 + 1e-12))
    return Fail(why, "sim.step must be in (0, control_period]");
  if (!NonNegative(gravity)) return Fail(why, "sim.gravity must be >= 0");
  return true;
}

}  // namespace gaitlab
