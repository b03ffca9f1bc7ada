// Parameter groups of the plant: contact, ground, joint limits, simulation.
//
// Tuning guide
// ------------
// * Penetration too deep / robot sinks: raise contact.stiffness (E*, Pa). Static penetration of
//   a sphere of radius R under load F is d = (3F / (4 E* sqrt(R)))^(2/3). HyQ (84.8 kg, feet
//   R = 0.02175 m, ~208 N per foot standing) at the default E* = 1e7 Pa: d = 2.3 mm.
//   Stiffer ground shortens the contact time constant; with the default fixed 1 ms step keep
//   E* <= ~5e7 Pa for HyQ-sized robots, or lower sim.step.
// * Bounces too lively: raise contact.dissipation (Hunt-Crossley c, s/m; restitution ~ 1 - c v).
// * Feet creep while they should stick: lower contact.stick_length (the elastic anchor's
//   deflection at full friction is mu * stick_length). Feet chatter: raise it or
//   contact.tangential_time.
// * Simulation slow: the default (semi_explicit_euler, sim.step = 0.5 ms) is the fastest
//   configuration that stays stable through touch-downs; sim.step = 1 ms doubles the speed
//   but lets a light shank chatter (see plant.h). Error-controlled integrators (rk3, rkm) are
//   for accuracy checks.
#pragma once

#include <cmath>
#include <string>

#include "lib/config.h"

namespace gaitlab {

/// Foot-ground contact: Hertz / Hunt-Crossley normal force and an elastic-anchor stick-slip
/// Coulomb friction model (no mu*F/v_t regularisation stiffness).
struct ContactParams {
  std::string model = "elastic_anchor";  ///< elastic_anchor (gaitlab's, see contact.h) |
                                         ///< smooth_sphere (Simbody SmoothSphereHalfSpaceForce) |
                                         ///< hunt_crossley (Simbody CompliantContactSubsystem)
  double stiffness = 1.0e7;          ///< Pa, effective Hertz modulus E* of the foot-ground pair;
                                     ///< F = (4/3) E* sqrt(R) d^(3/2)
  double dissipation = 1.0;          ///< s/m, Hunt-Crossley c: F *= (1 + 1.5 c d_dot)
  double static_friction = 1.0;      ///< mu_s: a sticking contact holds up to mu_s F_n
  double dynamic_friction = 0.8;     ///< mu_d: a sliding contact pulls with mu_d F_n
  double transition_velocity = 0.01; ///< m/s, a sliding contact sticks again below this slip speed
  double stick_length = 1.0e-3;      ///< m, elastic anchor compliance: tangential stiffness is
                                     ///< F_n / stick_length (full friction at mu * stick_length)
  double tangential_time = 1.0e-3;   ///< s, tangential damping = stiffness * tangential_time

  template <class V>
  void VisitFields(V& v) {
    v("model", model, "elastic_anchor | smooth_sphere | hunt_crossley (Simbody's, regularised friction)");
    v("stiffness", stiffness, "Pa, effective Hertz modulus E*: F = 4/3 E* sqrt(R) d^1.5");
    v("dissipation", dissipation, "s/m, Hunt-Crossley dissipation c");
    v("static_friction", static_friction, "static friction coefficient mu_s");
    v("dynamic_friction", dynamic_friction, "dynamic friction coefficient mu_d (<= mu_s)");
    v("transition_velocity", transition_velocity, "m/s, slip speed below which sliding sticks again");
    v("stick_length", stick_length, "m, elastic anchor: tangential stiffness = F_n / stick_length");
    v("tangential_time", tangential_time, "s, tangential damping / stiffness ratio");
  }
  bool IsValid(std::string* why) const;
};

/// The ground: a half-space whose surface passes through (0, 0, height) and rises along +x
/// with the slope angle (a rotation about the y axis).
struct GroundParams {
  double height = 0.0;  ///< m, surface height at x = y = 0
  double slope = 0.0;   ///< rad, inclination about y (surface z = height + x tan(slope))
  template <class V>
  void VisitFields(V& v) {
    v("height", height, "m, ground height at the origin");
    v("slope", slope, "rad, ground inclination about y (rises along +x)");
  }
  bool IsValid(std::string* why) const;
};

/// Joint-limit stops and torque saturation.
struct LimitParams {
  double stop_stiffness = 1.0e4;  ///< Nm/rad (N/m), compliant stop beyond the URDF limits
  double stop_damping = 10.0;     ///< Nm s/rad (N s/m), damping inside a limit stop (linear: a
                                  ///< penetration-scaled Hunt-Crossley term is unstable at 0.5 ms)
  bool saturate_effort = true;    ///< clamp commanded torques to the URDF effort limits
  template <class V>
  void VisitFields(V& v) {
    v("stop_stiffness", stop_stiffness, "Nm/rad, joint-limit stop stiffness");
    v("stop_damping", stop_damping, "Nm s/rad, damping inside a joint-limit stop");
    v("saturate_effort", saturate_effort, "clamp commanded torques to URDF effort limits");
  }
  bool IsValid(std::string* why) const;
};

/// Time stepping. The controller runs every control_period with torques held in between.
struct SimParams {
  double control_period = 1.0e-3;  ///< s, controller tick (torques held between ticks)
  std::string integrator = "semi_explicit_euler";  ///< semi_explicit_euler (gaitlab's, fixed step) |
                                   ///< simbody_semi_explicit_euler | semi_explicit_euler2 | explicit_euler |
                                   ///< rk2 | rk3 | rkm | rkf | verlet | cpodes
  double accuracy = 1.0e-3;        ///< relative accuracy of error-controlled integrators
  double step = 0.5e-3;            ///< s, fixed step of fixed-step integrators (<= control_period);
                                   ///< for error-controlled ones the largest step allowed
  double gravity = 9.81;           ///< m/s^2, along -z
  template <class V>
  void VisitFields(V& v) {
    v("control_period", control_period, "s, control tick; torques held between ticks");
    v("integrator", integrator,
      "semi_explicit_euler|simbody_semi_explicit_euler|semi_explicit_euler2|explicit_euler|rk2|rk3|rkm|rkf|"
      "verlet|cpodes");
    v("accuracy", accuracy, "relative accuracy of error-controlled integrators");
    v("step", step, "s, fixed step (fixed-step integrators) or maximum step");
    v("gravity", gravity, "m/s^2, gravity magnitude along -z");
  }
  bool IsValid(std::string* why) const;
  bool IsFixedStep() const;
};

/// All plant parameters together.
struct PlantParams {
  ContactParams contact;
  GroundParams ground;
  LimitParams limits;
  SimParams sim;
};

}  // namespace gaitlab
