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

/// Foot forces and joint torques that hold the current configuration still (udot = 0,
/// velocities as they are) with the given feet in stance: the minimum-norm ground forces that
/// balance the base (Coriolis and gravity through the whole tree) and the joint torques that
/// then follow from inverse dynamics.
StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance);

}  // namespace gaitlab
