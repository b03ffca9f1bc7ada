#include "plant/params.h"

#include <cstdio>

namespace gaitlab {
namespace {
bool Positive(double x) { return std::isfinite(x) && x > 0; }
bool NonNegative(double x) { return std::isfinite(x) && x >= 0; }
}  // namespace

bool ContactParams::IsValid(std::string* why) const {
  if (model != "elastic_anchor" && model != "smooth_sphere" && model != "hunt_crossley")
    return Fail(why, "contact.model '" + model + "' is unknown (elastic_anchor, smooth_sphere, hunt_crossley)");
  // Bounded by physics: steel on steel is E* ~ 1e11 Pa; far beyond, the contact time constant is
  // below any usable step and Simbody's own Hertz models overflow.
  if (!Positive(stiffness) || stiffness > 1e12) return Fail(why, "contact.stiffness must be in (0, 1e12] Pa");
  if (!NonNegative(dissipation) || dissipation > 1e3) return Fail(why, "contact.dissipation must be in [0, 1000] s/m");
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
  if (type != "plane" && type != "step" && type != "stairs" && type != "rough" && type != "map")
    return Fail(why, "ground.type must be plane, step, stairs, rough or map (got \"" + type + "\")");
  if (!std::isfinite(x0)) return Fail(why, "ground.x0 must be finite");
  if (!std::isfinite(step_height) || std::abs(step_height) > 2) return Fail(why, "ground.step_height must be in [-2, 2] m");
  if (!Positive(edge)) return Fail(why, "ground.edge must be > 0 m");
  if (steps < 1 || steps > 1000) return Fail(why, "ground.steps must be in [1, 1000]");
  if (!std::isfinite(step_length) || step_length <= edge) return Fail(why, "ground.step_length must be > ground.edge");
  if (!NonNegative(amplitude) || amplitude > 1) return Fail(why, "ground.amplitude must be in [0, 1] m");
  if (!Positive(wavelength)) return Fail(why, "ground.wavelength must be > 0 m");
  if (modes < 1 || modes > 4096) return Fail(why, "ground.modes must be in [1, 4096]");
  if (seed < 0) return Fail(why, "ground.seed must be >= 0");
  if (type == "map" && map.empty()) return Fail(why, "ground.type = map needs ground.map (a .csv or .png file)");
  if (!Positive(cell)) return Fail(why, "ground.cell must be > 0 m");
  if (!std::isfinite(map_x) || !std::isfinite(map_y)) return Fail(why, "ground.map_x and ground.map_y must be finite");
  if (!std::isfinite(map_scale)) return Fail(why, "ground.map_scale must be finite");
  return true;
}

bool LimitParams::IsValid(std::string* why) const {
  if (!NonNegative(stop_stiffness)) return Fail(why, "limits.stop_stiffness must be >= 0");
  if (!NonNegative(stop_damping)) return Fail(why, "limits.stop_damping must be >= 0");
  if (!Positive(effort_fraction) || effort_fraction > 10) return Fail(why, "limits.effort_fraction must be in (0, 10]");
  return true;
}

const std::vector<IntegratorInfo>& Integrators() {
  static const std::vector<IntegratorInfo> kTable = {
      {"semi_explicit_euler", IntegratorKind::kSemiExplicitEuler, true},
      {"simbody_semi_explicit_euler", IntegratorKind::kSimbodySemiExplicitEuler, true},
      {"semi_explicit_euler2", IntegratorKind::kSemiExplicitEuler2, false},
      {"explicit_euler", IntegratorKind::kExplicitEuler, true},
      {"rk2", IntegratorKind::kRk2, true},
      {"rk3", IntegratorKind::kRk3, false},
      {"rkm", IntegratorKind::kRkm, false},
      {"rkf", IntegratorKind::kRkf, false},
      {"verlet", IntegratorKind::kVerlet, false},
      {"cpodes", IntegratorKind::kCpodes, false},
  };
  return kTable;
}

const IntegratorInfo* FindIntegrator(const std::string& name) {
  for (const IntegratorInfo& i : Integrators())
    if (name == i.name) return &i;
  return nullptr;
}

std::string IntegratorNames(const char* separator) {
  std::string out;
  for (const IntegratorInfo& i : Integrators()) out += (out.empty() ? "" : separator) + std::string(i.name);
  return out;
}

int TickCount(double duration, double period, const std::string& what) {
  const double n = duration / period;
  if (!(std::isfinite(n) && n >= 0 && n < 2147483647.0)) {
    char msg[128];
    std::snprintf(msg, sizeof msg, ": %g s is not a usable number of %g s control ticks (0 to 2^31)", duration, period);
    throw Error(what + msg);
  }
  return static_cast<int>(std::llround(n));
}

bool SimParams::IsFixedStep() const {
  const IntegratorInfo* i = FindIntegrator(integrator);
  return i && i->fixed_step;
}

bool SimParams::IsValid(std::string* why) const {
  // Bounded below so that tick and sub-step counts stay far inside int range.
  if (!(control_period >= 1e-6 && control_period <= 0.1))
    return Fail(why, "sim.control_period must be in [1e-6, 0.1] s");
  if (!FindIntegrator(integrator))
    return Fail(why, "sim.integrator '" + integrator + "' is unknown (" + IntegratorNames(", ") + ")");
  if (!Positive(accuracy) || accuracy > 1) return Fail(why, "sim.accuracy must be in (0, 1]");
  if (!(step >= control_period * 1e-6) || step > control_period * (1 + 1e-12))
    return Fail(why, "sim.step must be in [control_period / 1e6, control_period] s");
  if (!NonNegative(gravity)) return Fail(why, "sim.gravity must be >= 0");
  if (!(inertia_refresh >= 0 && inertia_refresh <= 10)) return Fail(why, "sim.inertia_refresh must be in [0, 10] s");
  if (touchdown_substeps < 1 || touchdown_substeps > 64) return Fail(why, "sim.touchdown_substeps must be in [1, 64]");
  if (sliding_substeps < 1 || sliding_substeps > 64) return Fail(why, "sim.sliding_substeps must be in [1, 64]");
  if (!(touchdown_time >= 0 && touchdown_time <= 1)) return Fail(why, "sim.touchdown_time must be in [0, 1] s");
  if (anchor_updates < 1 || anchor_updates > 1000) return Fail(why, "sim.anchor_updates must be in [1, 1000]");
  return true;
}

}  // namespace gaitlab
