#include "plant/statics.h"

#include <Eigen/Dense>

namespace gaitlab {

StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance) {
  Require(int(stance.size()) == plant.NumFeet(), "SolveStaticStance: one stance flag per foot expected");
  Require(plant.Model().bodies[0].type == JointType::kFree, "SolveStaticStance needs a floating base");
  const int nu = plant.NumMobilities();
  const int nb = 6;  // the free root's mobilities come first
  const SimTK::Vector h = plant.BiasForces();
  std::vector<int> feet;
  for (int i = 0; i < plant.NumFeet(); ++i)
    if (stance[i]) feet.push_back(i);
  Require(!feet.empty(), "SolveStaticStance: no stance foot");
  // Base rows: h_b = sum_i J_i,b^T f_i.
  Eigen::MatrixXd A(nb, 3 * feet.size());
  std::vector<SimTK::Matrix> J(feet.size());
  for (size_t k = 0; k < feet.size(); ++k) {
    J[k] = plant.FootJacobian(feet[k]);
    for (int r = 0; r < nb; ++r)
      for (int c = 0; c < 3; ++c) A(r, 3 * k + c) = J[k](c, r);
  }
  Eigen::VectorXd hb(nb);
  for (int r = 0; r < nb; ++r) hb(r) = h[r];
  const Eigen::VectorXd f = A.completeOrthogonalDecomposition().solve(hb);
  StaticStance out;
  out.base_residual = (A * f - hb).norm();
  out.foot_forces.assign(plant.NumFeet(), SimTK::Vec3(0));
  for (size_t k = 0; k < feet.size(); ++k) out.foot_forces[feet[k]] = SimTK::Vec3(f(3 * k), f(3 * k + 1), f(3 * k + 2));
  const SimTK::Vector tau = plant.InverseDynamics(SimTK::Vector(nu, 0.0), out.foot_forces);
  out.joint_torques = SimTK::Vector(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) out.joint_torques[j] = tau[plant.JointU(j)];
  return out;
}

}  // namespace gaitlab
