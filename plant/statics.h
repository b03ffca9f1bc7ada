// Static equilibrium of a floating-base robot on chosen stance feet.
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
/// (minimum norm) such that the base's rows of M udot + h - sum J_i^T f_i equal the wrench
/// `W_base` we want to apply to the base (moment about the base origin, force; both in G;
/// zero = the base moves exactly with udot), and the joint torques that then follow.
/// This is how the controller's InvDyn term is computed: the trunk's load (and any trunk
/// stabilisation wrench) is distributed over the stance feet and mapped through the foot
/// Jacobians, and the legs' own dynamics come from Simbody.
StaticStance SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                                 const SimTK::SpatialVec& W_base = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));

/// Foot forces and joint torques that hold the current configuration still (udot = 0,
/// velocities as they are) with the given feet in stance: the minimum-norm ground forces that
/// balance the base (Coriolis and gravity through the whole tree) and the joint torques that
/// then follow from inverse dynamics.
StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance);

}  // namespace gaitlab
