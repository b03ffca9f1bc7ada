// Floating-base inverse dynamics and static equilibrium on chosen stance feet: queries of the
// plant's dynamics model. They stay in plant/ because the passive scenarios and benchmarks
// (scenarios.h, bench.h) need them with no controller; the trot controller uses
// SolveStanceDynamics as the dynamics model behind its InvDyn term (gait/trot_controller.h).
#pragma once

#include <vector>

#include "plant/plant.h"

namespace gaitlab {

struct StaticStance {
  std::vector<SimTK::Vec3> foot_forces;  ///< N, ground-on-foot force per foot (zero if not in stance)
  SimTK::Vector joint_torques;           ///< Nm per joint holding the posture
  double base_residual = 0;              ///< norm of the unbalanced base wrench (N, Nm)
};

/// Floating-base inverse dynamics with the base carried by the stance feet: the ground forces f_i
/// (minimum norm) whose generalized force on the base's rows is sum J_i,b^T f_i =
/// (M udot + h)_b + W_base, i.e. they move the base with udot and push it in addition with the
/// wrench `W_base` (moment about the base origin, force; both in G), and the joint torques
/// that then follow. Evaluated at the plant's current state: one InverseDynamics pass, the base
/// rows from the feet's positions ([r x f; f]) and one Jacobian-transpose pass for the joints.
/// When the base wrench cannot be met exactly (two feet cannot push a moment about the line
/// through them) the forces are the least-squares fit of the six base rows, with the three moment
/// rows divided by `moment_length` (m) so that all six are forces: the trade-off between a
/// moment and a force error is then the same for a robot and its scaled copy when
/// `moment_length` scales with it (the trot controller's TrotParams::wrench_length).
StaticStance SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                                 const SimTK::SpatialVec& W_base = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)),
                                 double moment_length = 1.0);

/// The intermediate vectors of SolveStanceDynamics, kept by a caller that solves every tick.
struct StanceScratch {
  SimTK::Vector tau0, jtf;
  std::vector<int> feet;
};
/// The same into *out, with *scratch reused: no allocation per call once both are sized (the
/// controller's per-tick form); the same numbers as the returning form.
void SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                         const SimTK::SpatialVec& W_base, double moment_length, StaticStance* out,
                         StanceScratch* scratch);

/// Foot forces and joint torques that hold the current configuration still (udot = 0,
/// velocities as they are) with the given feet in stance: the minimum-norm ground forces that
/// balance the base (Coriolis and gravity through the whole tree) and the joint torques that
/// then follow from inverse dynamics.
StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance);

}  // namespace gaitlab
