// gaitlab's URDF loader against MuJoCo's (an independent implementation): the same robot's
// total mass, joint-space mass matrix and gravity torques at the same configuration; and
// MuJoCo's run of gaitlab's trot pattern (bench --compare mujoco). Built without MuJoCo, the
// suite holds one skipped test that says so.
#include <gtest/gtest.h>

#ifdef GAITLAB_HAVE_MUJOCO

#include <Eigen/Dense>
#include <random>

#include "plant/mujoco/mujoco_plant.h"
#include "plant/plant.h"
#include "plant/robot_profile.h"
#include "test_util.h"

namespace gaitlab {
namespace {

std::shared_ptr<const RobotModel> Shipped(const std::string& name) {
  const std::string dir = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/" + name + "/";
  const RobotProfile p = LoadProfile(dir + "profile.yaml");
  RobotModel m = LoadUrdf(dir + name + ".urdf", ProfileModelOptions(p));
  ApplyProfile(p, &m);
  return std::make_shared<const RobotModel>(std::move(m));
}

class MujocoAgrees : public ::testing::TestWithParam<std::string> {};

TEST_P(MujocoAgrees, MassMatrixAndGravityTorquesAtRandomPoses) {
  const auto model = Shipped(GetParam());
  const PlantParams params;
  Plant plant(model, params);
  MujocoPlant mj(*model, params, 1e-3);
  ASSERT_EQ(mj.NumJoints(), plant.NumJoints());
  // MuJoCo bounds massless links at 1e-6 kg.
  EXPECT_NEAR(mj.TotalMass(), plant.TotalMass(), 1e-5 + 1e-9 * plant.TotalMass());

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 4; ++trial) {
    SimTK::Vector q(plant.NumJoints());
    for (int j = 0; j < q.size(); ++j) q[j] = model->home_pose[j] + (trial ? u(rng) : 0.0);
    // A tilted base high above the ground: gravity torques depend on the orientation, and no
    // foot touches.
    const SimTK::Rotation R(SimTK::BodyRotationSequence, 0.3 * u(rng), SimTK::XAxis, 0.3 * u(rng), SimTK::YAxis,
                            u(rng), SimTK::ZAxis);
    const SimTK::Vec3 p(0.1, -0.2, 5.0);
    plant.SetJointPositions(q);
    plant.SetJointVelocities(SimTK::Vector(plant.NumJoints(), 0.0));
    plant.SetBasePose(SimTK::Transform(R, p));
    plant.SetBaseVelocity(SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    const SimTK::Quaternion quat(R);
    mj.SetState(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Vector4d(quat[0], quat[1], quat[2], quat[3]), q);

    const SimTK::Matrix M = plant.MassMatrix();
    const SimTK::Vector udot = plant.ForwardDynamics(SimTK::Vector(plant.Matter().getNumMobilities(), 0.0));
    const SimTK::Vector g = M * udot;  // generalized gravity forces: M udot = g at rest, no torques
    const int n = plant.NumJoints();
    Eigen::MatrixXd Ms(n, n);
    Eigen::VectorXd gs(n);
    for (int i = 0; i < n; ++i) {
      gs[i] = g[plant.JointU(i)];
      for (int k = 0; k < n; ++k) Ms(i, k) = M(plant.JointU(i), plant.JointU(k));
    }
    const Eigen::MatrixXd Mm = mj.JointMassMatrix();
    const Eigen::VectorXd gm = mj.JointGravityTorques();
    // MuJoCo diagonalises each body's inertia iteratively (diaginertia + quat): the two agree to
    // a few 1e-6 relative; a wrong frame, axis or lumping would be off by tens of percent.
    EXPECT_LT((Mm - Ms).norm(), 5e-5 * Ms.norm()) << GetParam() << " trial " << trial << "\nSimbody\n"
                                                  << Ms << "\nMuJoCo\n" << Mm;
    EXPECT_LT((gm - gs).norm(), 5e-5 * gs.norm() + 1e-9) << GetParam() << " trial " << trial << "\nSimbody "
                                                         << gs.transpose() << "\nMuJoCo  " << gm.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, MujocoAgrees, ::testing::Values("hyq", "anymal_b", "solo12"));

TEST(MujocoTrotPattern, HyqStandsAtGaitlabsPenetrationAndKeepsUpTheTrotPattern) {
  const MujocoFigures f = MujocoTrotPattern(test_util::Hyq(), PlantParams(), 2.0);
  EXPECT_NEAR(f.penetration, f.target_penetration, 0.02 * f.target_penetration);
  // gaitlab's standing depth is Hertz's under a quarter of the weight, give or take the load's
  // split between the legs.
  const double weight = test_util::Hyq()->TotalMass() * PlantParams().sim.gravity;
  const double hertz = test_util::HertzPenetration(weight / 4, PlantParams().contact.stiffness,
                                                   test_util::Hyq()->feet[0].radius);
  EXPECT_NEAR(f.target_penetration, hertz, 0.15 * hertz);
  EXPECT_FALSE(f.fell);
  EXPECT_DOUBLE_EQ(f.sim_time, 2.0);
  EXPECT_GT(f.rtf, 0);
}

}  // namespace
}  // namespace gaitlab

#else

TEST(Mujoco, NotBuilt) { GTEST_SKIP() << "gaitlab was built without MuJoCo (optional: scripts/setup.sh --with mujoco)"; }

#endif
