// Parameter groups of the plant: contact, ground, joint limits, simulation.
//
// Tuning guide
// ------------
// * Penetration too deep / robot sinks: raise contact.stiffness (E*, Pa). Static penetration of
//   a sphere of radius R under load F is d = (3F / (4 E* sqrt(R)))^(2/3). HyQ (84.8 kg, feet
//   R = 0.02175 m, ~208 N per foot standing) at the default E* = 1e7 Pa: d = 2.3 mm.
//   Stiffer ground shortens the contact time constant; the 1 ms step's springs stay stable while
//   h^2 k / m < 4 + 2 h c / m on the lightest foot (gait/robot_defaults.h; `gaitlab info` prints
//   the measure), so for much stiffer ground lower sim.step.
// * Bounces too lively: raise contact.dissipation (Hunt-Crossley c, s/m; restitution ~ 1 - c v).
// * Feet creep while they should stick: lower contact.stick_length (the elastic anchor's
//   deflection at full friction is mu * stick_length). Feet chatter: raise it or
//   contact.tangential_time.
// * Speed: the default (semi_explicit_euler at sim.step = 1 ms, the contact damping linearly
//   implicit) takes about one dynamics evaluation per 1 ms control tick (touch-down ticks two);
//   `--set sim.implicit_contact=false --set sim.step=0.0005`, the explicit contact, needs 0.5 ms
//   and two (at 1 ms a light shank's explicit contact damping goes unstable; plant.h;
//   `gaitlab bench` compares both). Error-controlled integrators (rk3, rkm) are for accuracy checks.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "lib/config.h"

namespace gaitlab {

// Each parameter struct documents its fields once, in VisitFields (units, meaning): the same
// strings are what --help, config dumps and error messages print.

/// Foot-ground contact: Hertz / Hunt-Crossley normal force and an elastic-anchor stick-slip
/// Coulomb friction model (no mu*F/v_t regularisation stiffness). Field docs: VisitFields.
struct ContactParams {
  std::string model = "elastic_anchor";
  double stiffness = 1.0e7;
  double dissipation = 1.0;
  double static_friction = 1.0;
  double dynamic_friction = 0.8;
  double transition_velocity = 0.01;
  double stick_length = 1.0e-3;
  double tangential_time = 1.0e-3;
  bool stick_on_reversal = true;

  template <class V>
  void VisitFields(V& v) {
    v("model", model,
      "elastic_anchor (gaitlab's, see contact.h) | smooth_sphere (Simbody SmoothSphereHalfSpaceForce) | "
      "hunt_crossley (Simbody CompliantContactSubsystem); Simbody's have regularised friction");
    v("stiffness", stiffness, "Pa, effective Hertz modulus E* of the foot-ground pair: F = 4/3 E* sqrt(R) d^1.5");
    v("dissipation", dissipation, "s/m, Hunt-Crossley dissipation c: F *= (1 + 1.5 c d_dot)");
    v("static_friction", static_friction, "static friction coefficient mu_s: a sticking contact holds up to mu_s F_n");
    v("dynamic_friction", dynamic_friction, "dynamic friction coefficient mu_d (<= mu_s): sliding pulls with mu_d F_n");
    v("transition_velocity", transition_velocity, "m/s, slip speed below which a sliding contact sticks again");
    v("stick_length", stick_length,
      "m, elastic anchor compliance: tangential stiffness = F_n / stick_length (full friction at mu * stick_length)");
    v("tangential_time", tangential_time, "s, tangential damping / stiffness ratio");
    v("stick_on_reversal", stick_on_reversal,
      "a sliding contact also sticks again when its slip, taken linear between two anchor updates, fell below "
      "transition_velocity within the interval (it reversed), not only when the slip at an update is below it "
      "(contact.h; off: the default before the shipped tables were re-learned with it)");
  }
  bool IsValid(std::string* why) const;
};

/// The ground: a half-space whose surface passes through (0, 0, height) and rises along +x
/// with the slope angle (a rotation about the y axis). Field docs: VisitFields.
struct GroundParams {
  std::string type = "plane";
  double height = 0.0;
  double slope = 0.0;
  double x0 = 0.5;
  double step_height = 0.05;
  double edge = 0.01;
  int steps = 5;
  double step_length = 0.3;
  double amplitude = 0.01;
  double wavelength = 0.5;
  int modes = 32;
  int seed = 1;
  std::string map;
  double cell = 0.02;
  double map_x = 0.0;
  double map_y = 0.0;
  double map_scale = 1.0;
  template <class V>
  void VisitFields(V& v) {
    v("type", type, "plane, step, stairs, rough or map (plant/terrain.h)");
    v("height", height, "m, ground surface height at x = y = 0");
    v("slope", slope, "rad, ground inclination about y (surface z = height + x tan(slope), rises along +x)");
    v("x0", x0, "m, where the step, the stairs or the roughness begin (along +x)");
    v("step_height", step_height, "m, rise of a step (< 0: down)");
    v("edge", edge, "m, width of a step's rounded (C1) edge");
    v("steps", steps, "number of stairs");
    v("step_length", step_length, "m, tread length of the stairs");
    v("amplitude", amplitude, "m, RMS height of the roughness");
    v("wavelength", wavelength, "m, mean wavelength of the roughness");
    v("modes", modes, "plane waves summed into the roughness");
    v("seed", seed, "random seed of the roughness");
    v("map", map, "height map file, .csv (m) or .png (grey, times map_scale)");
    v("cell", cell, "m, grid spacing of the height map");
    v("map_x", map_x, "m, x of the map's first column");
    v("map_y", map_y, "m, y of the map's first row");
    v("map_scale", map_scale, "m, height of a white pixel in a PNG map");
  }
  bool IsValid(std::string* why) const;
};

/// Joint-limit stops and torque saturation. Field docs: VisitFields.
struct LimitParams {
  double stop_stiffness = 1.0e4;
  double stop_damping = 10.0;
  bool saturate_effort = true;
  double effort_fraction = 1.0;
  template <class V>
  void VisitFields(V& v) {
    v("stop_stiffness", stop_stiffness, "Nm/rad (N/m), compliant stop beyond the URDF limits");
    v("stop_damping", stop_damping,
      "Nm s/rad (N s/m), linear damping inside a limit stop (a penetration-scaled Hunt-Crossley term is unstable "
      "at 0.5 ms)");
    v("saturate_effort", saturate_effort, "clamp commanded torques to the URDF effort limits");
    v("effort_fraction", effort_fraction, "the effort limits applied are this fraction of the URDF's (or profile's)");
  }
  bool IsValid(std::string* why) const;
};

/// The integrators sim.integrator names, in one table (validation, the plant and --help read it).
enum class IntegratorKind {
  kSemiExplicitEuler, kSimbodySemiExplicitEuler, kSemiExplicitEuler2, kExplicitEuler, kRk2, kRk3, kRkm, kRkf,
  kVerlet, kCpodes
};
struct IntegratorInfo {
  const char* name;
  IntegratorKind kind;
  bool fixed_step;  ///< steps at sim.step (else error-controlled, sim.step is the largest step)
};
/// Every integrator, the default first.
const std::vector<IntegratorInfo>& Integrators();
/// The entry named `name`, or nullptr.
const IntegratorInfo* FindIntegrator(const std::string& name);
/// "a|b|c": the integrator names for help texts.
std::string IntegratorNames(const char* separator = "|");

/// Whole control ticks in `duration` s at `period` s (rounded). Throws naming `what` (the
/// option that set the duration) unless the count is finite and below 2^31.
int TickCount(double duration, double period, const std::string& what);

/// Time stepping. The controller runs every control_period with torques held in between.
/// Field docs: VisitFields.
struct SimParams {
  double control_period = 1.0e-3;
  std::string integrator = "semi_explicit_euler";
  double accuracy = 1.0e-3;
  double step = 1.0e-3;
  bool implicit_contact = true;
  double inertia_refresh = 0.01;
  bool implicit_stiffness = false;
  int touchdown_substeps = 2;
  int sliding_substeps = 1;
  double touchdown_time = 0.01;
  int anchor_updates = 1;
  double gravity = 9.81;
  template <class V>
  void VisitFields(V& v) {
    v("control_period", control_period, "s, controller tick; torques held between ticks");
    static const std::string kIntegratorDoc =
        IntegratorNames() + " (the first is gaitlab's fixed-step one; choosing: plant.h)";
    v("integrator", integrator, kIntegratorDoc.c_str());
    v("accuracy", accuracy, "relative accuracy of error-controlled integrators");
    v("step", step,
      "s, fixed step of fixed-step integrators (<= control_period); for error-controlled ones the largest step");
    v("implicit_contact", implicit_contact,
      "semi_explicit_euler only: the foot contact forces (Hertz, friction anchor, their damping) are integrated "
      "linearly implicitly with the feet's apparent inertia J M^-1 J' (plant.h), stable at sim.step = 1 ms");
    v("inertia_refresh", inertia_refresh,
      "s, how long the feet's apparent inertia of the implicit contact is reused before it is recomputed "
      "(a foot that touches down recomputes it at once)");
    v("implicit_stiffness", implicit_stiffness,
      "implicit_contact only: take the contact stiffness (Hertz slope, anchor spring) at the end-of-step position "
      "too, backward Euler on the springs (numerically dissipative: an undamped ball barely bounces); off: the "
      "springs explicit as in semi-explicit Euler, only the damping implicit (plant.h)");
    v("touchdown_substeps", touchdown_substeps,
      "implicit_contact only: steps per control tick while a foot touches down (the Hertz impact; plant.h)");
    v("sliding_substeps", sliding_substeps,
      "implicit_contact only: steps per control tick while a foot's anchor slides (plant.h; 1: none)");
    v("touchdown_time", touchdown_time, "s, how long after a foot's first contact its ticks count as touch-down");
    v("anchor_updates", anchor_updates,
      "error-controlled integrators: friction-anchor updates per control tick (the fixed-step one updates them every "
      "step); 20 makes rk3's sliding converge (plant.h)");
    v("gravity", gravity, "m/s^2, gravity magnitude along -z");
  }
  bool IsValid(std::string* why) const;
  bool IsFixedStep() const;
};

/// Anchor updates per 1 ms tick at which an error-controlled integrator's sliding has converged:
/// `gaitlab bench --compare`'s reference (test ContactSlide.*). rk3's trot-pattern stance slip
/// (mean over 5 s) with 1 / 2 / 10 / 20 / 50 / 100 updates: ANYmal B 55.5 / 35.3 / 20.9 / 20.3 /
/// 19.7 / 20.5 mm, Solo12 98.2 / 11.7 (20 and 50), HyQ 2.70 / 2.85 (20, 50 and 100); the fixed-step
/// plant converges to the same as its step shrinks (0.1 ms: 20.3, 12.0, 2.66 mm; ANYmal B at
/// 0.05 ms 19.6), so the ±0.5 mm left on ANYmal B is the statistic's own spread.
constexpr int kReferenceAnchorUpdates = 20;

/// All plant parameters together.
struct PlantParams {
  ContactParams contact;
  GroundParams ground;
  LimitParams limits;
  SimParams sim;
};

}  // namespace gaitlab
