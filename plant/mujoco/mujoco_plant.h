// The same robot in MuJoCo, for `gaitlab bench --compare mujoco` and for checking gaitlab's
// URDF loader against an independent one. Built only when Debian's libmujoco-dev is found
// (GAITLAB_HAVE_MUJOCO); nothing else in gaitlab needs it.
//
// The URDF goes through MuJoCo's own URDF compiler (visual and collision geometry stripped,
// fixed joints fused as gaitlab lumps them), then the compiled model is given what a URDF cannot
// say: a free joint on the root, gaitlab's foot spheres, a ground plane with gaitlab's static
// friction coefficient, the step and the semi-implicit Euler integrator. Joint torques go in
// through qfrc_applied, clamped to the same effort limits as gaitlab's plant.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "plant/bench.h"
#include "plant/params.h"
#include "plant/robot_model.h"

struct mjModel_;
struct mjData_;

namespace gaitlab {

class MujocoPlant {
 public:
  /// Loads model.source (a URDF file) through MuJoCo's URDF compiler. Throws gaitlab::Error
  /// naming the file or MuJoCo's message when it cannot.
  MujocoPlant(const RobotModel& model, const PlantParams& params, double step);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  static std::string Version();  ///< MuJoCo's version string

  int NumJoints() const { return int(joint_dof_.size()); }
  double TotalMass() const;
  double Time() const;
  /// Contact softness: MuJoCo's solref (time constant s, damping ratio) on the feet and ground.
  void SetContactTimeConstant(double timeconst, double dampratio = 1.0);

  /// Base pose (position, quaternion w x y z) and joint positions (gaitlab's joint order); zero
  /// velocities; time 0.
  void SetState(const Eigen::Vector3d& base_p, const Eigen::Vector4d& base_quat, const SimTK::Vector& q);
  SimTK::Vector JointPositions() const;
  SimTK::Vector JointVelocities() const;
  Eigen::Vector3d BasePosition() const;
  /// Roll and pitch of the base (rad), from its rotation matrix.
  Eigen::Vector2d BaseRollPitch() const;
  /// One step with these joint torques (clamped to the effort limits).
  void Step(const SimTK::Vector& tau);

  /// Joint-space mass matrix (base held still) and the joint torques gravity exerts, in gaitlab's
  /// joint order, at the current configuration: what any correct loader of the URDF must agree on.
  Eigen::MatrixXd JointMassMatrix() const;
  Eigen::VectorXd JointGravityTorques() const;
  /// Mean penetration of the feet that touch the ground (m), and how many do.
  double MeanFootPenetration(int* touching = nullptr) const;

 private:
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  std::vector<int> joint_qpos_, joint_dof_;  ///< per gaitlab joint
  std::vector<double> effort_;
  std::vector<int> foot_geoms_;
  int floor_geom_ = -1;
};

/// MuJoCo's run of gaitlab's trot pattern (bench.h) at `step`, its contact time constant set so
/// that its standing foot penetration matches gaitlab's (bisection), its wall time that of the
/// mj_step calls alone (as gaitlab's bench times Plant::Step alone).
struct MujocoFigures {
  std::string version;
  double step = 0;
  double timeconst = 0;            ///< s, MuJoCo solref time constant found
  double target_penetration = 0;   ///< m, gaitlab's mean standing foot penetration
  double penetration = 0;          ///< m, MuJoCo's with that time constant
  double sim_time = 0, wall_time = 0, rtf = 0;
  bool fell = false;               ///< trunk below half its height or tilted beyond 1 rad
};
MujocoFigures MujocoTrotPattern(std::shared_ptr<const RobotModel> model, const PlantParams& params,
                                double duration, double step = 0.001, double frequency = 2.0, double lift = 0.08);

}  // namespace gaitlab
