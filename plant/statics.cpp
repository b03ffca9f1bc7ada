#include "plant/statics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace gaitlab {

namespace {

// Base rows: sum_i J_i,b^T f_i = target, with the free base's J_i,b^T f = [r_i x f; f]
// (r_i from the base origin to foot i; its mobilities are the angular and the linear
// velocity of the base origin, both in G).
// The moment rows in force units (divided by moment_length), for the least-squares fit.
template <class Matrix, class Forces>
void SolveBaseRows(const Plant& plant, const std::vector<int>& feet, Eigen::Matrix<double, 6, 1> target,
                   double moment_length, StaticStance* out) {
  target.head<3>() /= moment_length;
  const SimTK::Vec3 p_GB = plant.BasePose().p();
  Matrix A = Matrix::Zero(6, 3 * feet.size());
  for (size_t k = 0; k < feet.size(); ++k) {
    const SimTK::Vec3 r = plant.FootPosition(feet[k]) - p_GB;
    const SimTK::Mat33 rx = SimTK::crossMat(r);
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c) A(a, 3 * k + c) = rx(a, c) / moment_length;
      A(3 + a, 3 * k + a) = 1;
    }
  }
  const Forces f = A.completeOrthogonalDecomposition().solve(target);
  Eigen::Matrix<double, 6, 1> residual = A * f - target;
  residual.head<3>() *= moment_length;  // back to N m and N
  out->base_residual = residual.norm();
  for (size_t k = 0; k < feet.size(); ++k)
    out->foot_forces[feet[k]] = SimTK::Vec3(f(3 * k), f(3 * k + 1), f(3 * k + 2));
}

}  // namespace

StaticStance SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                                 const SimTK::SpatialVec& W_base, double moment_length) {
  StaticStance out;
  StanceScratch scratch;
  SolveStanceDynamics(plant, udot, stance, W_base, moment_length, &out, &scratch);
  return out;
}

void SolveStanceDynamics(const Plant& plant, const SimTK::Vector& udot, const std::vector<bool>& stance,
                         const SimTK::SpatialVec& W_base, double moment_length, StaticStance* out,
                         StanceScratch* scratch) {
  Require(int(stance.size()) == plant.NumFeet(), "SolveStanceDynamics: one stance flag per foot expected");
  Require(plant.Model().bodies[0].type == JointType::kFree, "SolveStanceDynamics needs a floating base");
  Require(std::isfinite(moment_length) && moment_length > 0, "SolveStanceDynamics: moment_length must be > 0 m");
  // The free root's six mobilities come first: angular (in G), then linear (in G).
  SimTK::Vector& tau0 = scratch->tau0;
  plant.InverseDynamics(udot, {}, &tau0);
  std::vector<int>& feet = scratch->feet;
  feet.clear();
  for (int i = 0; i < plant.NumFeet(); ++i)
    if (stance[i]) feet.push_back(i);
  out->base_residual = 0;
  out->foot_forces.assign(plant.NumFeet(), SimTK::Vec3(0));
  // Up to four stance feet the least-squares system and its decomposition live on the stack.
  using Matrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 12>;
  using Forces = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;
  const double* t0 = VectorData(tau0);
  Eigen::Matrix<double, 6, 1> target;
  for (int r = 0; r < 3; ++r) {
    target(r) = t0[r] + W_base[0][r];
    target(3 + r) = t0[3 + r] + W_base[1][r];
  }
  if (feet.size() > 4) {
    SolveBaseRows<Eigen::MatrixXd, Eigen::VectorXd>(plant, feet, target, moment_length, out);
  } else if (!feet.empty()) {
    SolveBaseRows<Matrix, Forces>(plant, feet, target, moment_length, out);
  } else {
    out->base_residual = target.norm();
  }
  // Joint rows: tau = (M udot + h) - sum_i J_i^T f_i, the second term in one transpose pass.
  const int nj = plant.NumJoints();
  if (out->joint_torques.size() != nj) out->joint_torques.resize(nj);
  double* tau = VectorData(out->joint_torques);
  if (feet.empty()) {
    for (int j = 0; j < nj; ++j) tau[j] = t0[plant.JointU(j)];
    return;
  }
  plant.FootForcesToGeneralized(out->foot_forces, &scratch->jtf);
  const double* jtf = VectorData(scratch->jtf);
  for (int j = 0; j < nj; ++j) {
    const int u = plant.JointU(j);
    tau[j] = t0[u] - jtf[u];
  }
}

StaticStance SolveStaticStance(const Plant& plant, const std::vector<bool>& stance) {
  Require(!std::none_of(stance.begin(), stance.end(), [](bool b) { return b; }), "SolveStaticStance: no stance foot");
  return SolveStanceDynamics(plant, SimTK::Vector(plant.NumMobilities(), 0.0), stance);
}

}  // namespace gaitlab
