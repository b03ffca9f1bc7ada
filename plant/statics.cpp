#include "plant/statics.h"

#include <Eigen/Dense>
#include <algorithm>

namespace gaitlab {

StaticStance SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                                 const SimTK::SpatialVec& W_base) {
  Require(int(stance.size()) == plant.NumFeet(), "SolveStanceDynamics: one stance flag per foot expected");
  Require(plant.Model().bodies[0].type == JointType::kFree, "SolveStanceDynamics needs a floating base");
  const int nb = 6;  // the free root's mobilities come first: angular (in G), then linear (in G)
  const SimTK::Vector tau0 = plant.InverseDynamics(udot);
  std::vector<int> feet;
  for (int i = 0; i < plant.NumFeet(); ++i)
    if (stance[i]) feet.push_back(i);
  StaticStance out;
  out.foot_forces.assign(plant.NumFeet(), SimTK::Vec3(0));
  Eigen::VectorXd target(nb);
  for (int r = 0; r < 3; ++r) {
    target(r) = tau0[r] + W_base[0][r];
    target(3 + r) = tau0[3 + r] + W_base[1][r];
  }
  std::vector<SimTK::Matrix> J(feet.size());
  if (!feet.empty()) {
    // Base rows: sum_i J_i,b^T f_i = target.
    Eigen::MatrixXd A(nb, 3 * feet.size());
    for (size_t k = 0; k < feet.size(); ++k) {
      J[k] = plant.FootJacobian(feet[k]);
      for (int r = 0; r < nb; ++r)
        for (int c = 0; c < 3; ++c) A(r, 3 * k + c) = J[k](c, r);
    }
    const Eigen::VectorXd f = A.completeOrthogonalDecomposition().solve(target);
    out.base_residual = (A * f - target).norm();
    for (size_t k = 0; k < feet.size(); ++k) out.foot_forces[feet[k]] = SimTK::Vec3(f(3 * k), f(3 * k + 1), f(3 * k + 2));
  } else {
    out.base_residual = target.norm();
  }
  out.joint_torques = SimTK::Vector(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) {
    const int u = plant.JointU(j);
    double t = tau0[u];
    for (size_t k = 0; k < feet.size(); ++k) {
      const SimTK::Vec3& f = out.foot_forces[feet[k]];
      t -= J[k](0, u) * f[0] + J[k](1, u) * f[1] + J[k](2, u) * f[2];
    }
    out.joint_torques[j] = t;
  }
  return out;
}

StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance) {
  Require(!std::none_of(stance.begin(), stance.end(), [](bool b) { return b; }), "SolveStaticStance: no stance foot");
  return SolveStanceDynamics(plant, SimTK::Vector(plant.NumMobilities(), 0.0), stance);
}

}  // namespace gaitlab
