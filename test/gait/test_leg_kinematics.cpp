// Leg kinematics: Fk against the Simbody plant, IK∘FK round trips over the reachable workspace
// of HyQ and ANYmal B, the Jacobian against finite differences and the plant's station
// Jacobian, joint rates/accelerations against a finite-differenced foot trajectory, clamping
// of unreachable targets and joint limits, leg ordering, and the errors for unsuitable legs.
// Every reference here comes from the plant (Simbody) or from finite differences, never from
// the code under test.
#include "gait/leg_kinematics.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "plant/plant.h"

#include "../alloc_counter.h"

namespace gaitlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Eigen::Matrix3d;
using Eigen::Vector3d;
using ModelPtr = std::shared_ptr<const RobotModel>;

struct Robot {
  std::string name;
  ModelPtr model;
};

const Robot& Hyq() {
  static const Robot r{"HyQ", std::make_shared<const RobotModel>(LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/hyq/hyq.urdf"))};
  return r;
}
const Robot& Anymal() {
  static const Robot r{"ANYmal B", std::make_shared<const RobotModel>(
                                       LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/anymal_b/anymal_b.urdf"))};
  return r;
}
std::vector<Robot> Robots() { return {Hyq(), Anymal()}; }

// The same robot with every joint limit removed (the geometric workspace only).
ModelPtr WithoutLimits(const RobotModel& m) {
  auto copy = std::make_shared<RobotModel>(m);
  for (auto& b : copy->bodies) {
    b.lower = -SimTK::Infinity;
    b.upper = SimTK::Infinity;
  }
  return copy;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

Vector3d ToEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Vector HomePose(const RobotModel& m) {
  SimTK::Vector q(static_cast<int>(m.home_pose.size()));
  for (int j = 0; j < q.size(); ++j) q[j] = m.home_pose[j];
  return q;
}

// A joint vector drawn uniformly within the limits, inside the 2π window about the home pose.
SimTK::Vector RandomPose(const RobotModel& m, std::mt19937& rng) {
  const std::vector<int> jb = m.JointBodies();
  SimTK::Vector q(static_cast<int>(jb.size()));
  for (int j = 0; j < q.size(); ++j) {
    const BodySpec& b = m.bodies[jb[j]];
    const double lo = std::max(b.lower, m.home_pose[j] - kPi + 1e-6);
    const double hi = std::min(b.upper, m.home_pose[j] + kPi - 1e-6);
    q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

// A plant with its base at the identity pose, so G = B.
std::unique_ptr<Plant> MakePlant(const ModelPtr& model) {
  auto plant = std::make_unique<Plant>(model, PlantParams{});
  plant->SetBasePose(SimTK::Transform());
  return plant;
}

// Where the plant puts one leg's joints and foot (all in G = B), for branch tests.
struct PlantLeg {
  Vector3d haa, hfe, kfe, foot;  // joint origins (points on the axes) and the foot centre
  Vector3d n_haa, n_hfe;         // current joint axes
  // sign and size of the knee bend: ((kfe − hfe) × (foot − kfe))·n_hfe / (|t| |s|)
  double sin_knee = 0;
  double hip_height = 0;  // (foot − haa)·(n_haa × n_hfe): side of the HAA axis the leg hangs on
  double reach = 0;       // |foot − haa|
};

PlantLeg MeasureLeg(const Plant& plant, const LegKinematics& leg) {
  const RobotModel& m = plant.Model();
  PlantLeg out;
  out.foot = ToEigen(plant.FootPosition(leg.Foot()));  // realizes Position
  const std::vector<int> jb = m.JointBodies();
  Vector3d o[3], n[3];
  for (int k = 0; k < 3; ++k) {
    const int body = jb[leg.JointIndices()[k]];
    const SimTK::MobilizedBody& mb = plant.Body(body);
    o[k] = ToEigen(mb.getBodyOriginLocation(plant.State()));
    n[k] = ToEigen(mb.getBodyRotation(plant.State()) * SimTK::Vec3(m.bodies[body].axis_J));
  }
  out.haa = o[0];
  out.hfe = o[1];
  out.kfe = o[2];
  out.n_haa = n[0];
  out.n_hfe = n[1];
  auto perp = [&](const Vector3d& v) { return Vector3d(v - v.dot(n[1]) * n[1]); };
  const Vector3d t = perp(o[2] - o[1]), s = perp(out.foot - o[2]);
  out.sin_knee = t.cross(s).dot(n[1]) / (t.norm() * s.norm());
  out.hip_height = (out.foot - o[0]).dot(n[0].cross(n[1]));
  out.reach = (out.foot - o[0]).norm();
  return out;
}

double Sign(double x) { return x >= 0 ? 1.0 : -1.0; }

double SmallestSingularValue(const Matrix3d& J) {
  const Eigen::JacobiSVD<Matrix3d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3d sv = svd.singularValues();
  return sv.minCoeff();
}

// ---------------------------------------------------------------------------------------------

TEST(LegKinematics, FkEqualsThePlantFootPositionInTheBaseFrameForEveryLegOfHyqAndAnymal) {
  for (const Robot& robot : Robots()) {
    auto plant = MakePlant(robot.model);
    const Legs legs(*robot.model);
    std::mt19937 rng(7);
    double worst = 0;
    for (int sample = 0; sample < 200; ++sample) {
      const SimTK::Vector q = RandomPose(*robot.model, rng);
      plant->SetJointPositions(q);
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const Vector3d p_plant = ToEigen(plant->FootPosition(legs.Foot(leg)));
        const Vector3d p_fk = legs.leg(leg).Fk(legs.Gather(leg, q));
        worst = std::max(worst, (p_fk - p_plant).norm());
      }
    }
    EXPECT_LT(worst, 1e-12) << robot.name;
    std::printf("[ %s ] max |Fk - Plant::FootPosition| = %.3g m\n", robot.name.c_str(), worst);
  }
}

TEST(LegKinematics, IkOfFkReturnsTheFootPositionAndTheJointAnglesOverTheReachableWorkspace) {
  for (const Robot& robot : Robots()) {
    auto plant = MakePlant(robot.model);
    const Legs legs(*robot.model);
    // The branch each leg is built for, as the plant sees it at the home pose.
    plant->SetJointPositions(HomePose(*robot.model));
    std::array<PlantLeg, kNumLegs> home;
    for (int leg = 0; leg < kNumLegs; ++leg) home[leg] = MeasureLeg(*plant, legs.leg(leg));

    std::mt19937 rng(11);
    double worst_p = 0, worst_q = 0;
    int tested_p = 0, tested_q = 0;
    for (int sample = 0; sample < 1500; ++sample) {
      const SimTK::Vector q = RandomPose(*robot.model, rng);
      plant->SetJointPositions(q);
      SimTK::Vector q_ik = q;
      std::array<Vector3d, kNumLegs> target;
      std::array<bool, kNumLegs> use{};
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const PlantLeg m = MeasureLeg(*plant, legs.leg(leg));
        target[leg] = m.foot;
        // Every foot position the leg reaches hanging on its home side of the HAA axis, the
        // stretched and folded knee and either knee direction included, must come back...
        use[leg] = Sign(m.hip_height) == Sign(home[leg].hip_height) && std::abs(m.hip_height) > 1e-4 * m.reach;
        if (!use[leg]) continue;
        ++tested_p;
        Vector3d q_leg;
        const IkResult res = legs.leg(leg).Ik(m.foot, &q_leg);
        EXPECT_TRUE(res.reachable) << robot.name << " " << LegName(leg);
        EXPECT_FALSE(res.clamped) << robot.name << " " << LegName(leg);
        EXPECT_LT(res.error, 1e-9);
        legs.Scatter(leg, q_leg, &q_ik);
        // ...and with the leg's own knee direction, away from singular configurations (knee
        // stretched or folded, foot near the HAA axis), so must the joint angles.
        if (Sign(m.sin_knee) == Sign(home[leg].sin_knee) && std::abs(m.sin_knee) > 0.05 &&
            std::abs(m.hip_height) > 0.05 * m.reach) {
          ++tested_q;
          const Vector3d q_ref = legs.Gather(leg, q);
          for (int k = 0; k < 3; ++k) worst_q = std::max(worst_q, std::abs(q_leg[k] - q_ref[k]));
        }
      }
      plant->SetJointPositions(q_ik);  // the independent FK of the IK's answer
      for (int leg = 0; leg < kNumLegs; ++leg)
        if (use[leg]) worst_p = std::max(worst_p, (ToEigen(plant->FootPosition(legs.Foot(leg))) - target[leg]).norm());
    }
    EXPECT_GT(tested_q, 1000) << robot.name;
    EXPECT_LT(worst_p, 1e-9) << robot.name;
    EXPECT_LT(worst_q, 1e-9) << robot.name;
    std::printf("[ %s ] %d leg samples: max |FK(IK(p)) - p| = %.3g m; %d on the knee branch: "
                "max |q_ik - q| = %.3g rad\n",
                robot.name.c_str(), tested_p, worst_p, tested_q, worst_q);
  }
}

TEST(LegKinematics, HyqFrontKneesBendBackwardAndHindKneesForward) {
  for (const Robot& robot : Robots()) {
    auto plant = MakePlant(robot.model);
    const Legs legs(*robot.model);
    SimTK::Vector q = HomePose(*robot.model);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      Vector3d q_leg;
      // The home foot returns the home pose (for HyQ: KFE < 0 front, > 0 hind, notes §1.2)...
      ASSERT_TRUE(legs.leg(leg).Ik(legs.HomeFoot(leg), &q_leg).ok());
      EXPECT_LT((q_leg - legs.leg(leg).HomeJoints()).cwiseAbs().maxCoeff(), 1e-9) << robot.name << " " << LegName(leg);
      // ...and a foot 5 cm higher (a deeper crouch) keeps the knee on the same side: behind the
      // hip–foot line for the front legs, ahead of it for the hind legs.
      ASSERT_TRUE(legs.leg(leg).Ik(legs.HomeFoot(leg) + Vector3d(0, 0, 0.05), &q_leg).ok())
          << robot.name << " " << LegName(leg);
      legs.Scatter(leg, q_leg, &q);
    }
    plant->SetJointPositions(q);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const PlantLeg m = MeasureLeg(*plant, legs.leg(leg));
      // (foot − hip) × (knee − hip) along +y: positive when the knee is behind (−x) a downward line.
      const double side = (m.foot - m.hfe).cross(m.kfe - m.hfe).dot(Vector3d::UnitY());
      const bool front = leg < 2;
      EXPECT_EQ(side > 0, front) << robot.name << " " << LegName(leg);
    }
  }
  const Legs hyq(*Hyq().model);
  EXPECT_LT(hyq.leg(0).HomeJoints()[2], 0);  // LF KFE
  EXPECT_GT(hyq.leg(3).HomeJoints()[2], 0);  // RH KFE
}

TEST(LegKinematics, TheOtherKneeDirectionReachesTheSameFootWithTheKneeFlipped) {
  const RobotModel& m = *Hyq().model;
  const Legs legs(m);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegKinematics& normal = legs.leg(leg);
    const LegKinematics flipped(*WithoutLimits(m), normal.Foot(), -normal.Geometry().knee);
    const Vector3d target = normal.HomeFoot();
    Vector3d q_flip;
    const IkResult res = flipped.Ik(target, &q_flip);
    EXPECT_TRUE(res.ok());
    EXPECT_LT((flipped.Fk(q_flip) - target).norm(), 1e-9);
    // The knee angle changes sign (HyQ's KFE is straight at 0), the foot does not move.
    EXPECT_LT(q_flip[2] * normal.HomeJoints()[2], 0) << LegName(leg);
  }
}

TEST(LegKinematics, JacobianEqualsCentralFiniteDifferencesOfFkAndThePlantStationJacobian) {
  for (const Robot& robot : Robots()) {
    auto plant = MakePlant(robot.model);
    const Legs legs(*robot.model);
    std::mt19937 rng(3);
    double worst_fd = 0, worst_plant = 0;
    for (int sample = 0; sample < 50; ++sample) {
      const SimTK::Vector q = RandomPose(*robot.model, rng);
      plant->SetJointPositions(q);
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const LegKinematics& k = legs.leg(leg);
        const Vector3d ql = legs.Gather(leg, q);
        const Matrix3d J = k.Jacobian(ql);
        const double h = 1e-6;
        for (int c = 0; c < 3; ++c) {
          Vector3d qp = ql, qm = ql;
          qp[c] += h;
          qm[c] -= h;
          const Vector3d fd = (k.Fk(qp) - k.Fk(qm)) / (2 * h);
          worst_fd = std::max(worst_fd, (J.col(c) - fd).norm());
        }
        const SimTK::Matrix Jp = plant->FootJacobian(legs.Foot(leg));
        for (int c = 0; c < 3; ++c) {
          const int u = plant->JointU(legs.Joints(leg)[c]);
          for (int r = 0; r < 3; ++r) worst_plant = std::max(worst_plant, std::abs(J(r, c) - Jp(r, u)));
        }
      }
    }
    EXPECT_LT(worst_fd, 1e-8) << robot.name;
    EXPECT_LT(worst_plant, 1e-12) << robot.name;
  }
}

TEST(LegKinematics, JointRatesAndAccelerationsReproduceTheFootVelocityAndAccelerationOfATrajectory) {
  for (const Robot& robot : Robots()) {
    const Legs legs(*robot.model);
    double worst_qd = 0, worst_qdd = 0, worst_jdot = 0;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegKinematics& k = legs.leg(leg);
      // A smooth joint trajectory about a crouched stance (the home foot 8 cm higher).
      Vector3d qc;
      ASSERT_TRUE(k.Ik(legs.HomeFoot(leg) + Vector3d(0, 0, 0.08), &qc).ok()) << robot.name << LegName(leg);
      const Vector3d amp(0.15, 0.25, 0.3), omega(2 * kPi * 1.0, 2 * kPi * 1.3, 2 * kPi * 0.7),
          phase(0.3, 1.1, -0.4);
      auto q_of = [&](double t) {
        Vector3d q;
        for (int i = 0; i < 3; ++i) q[i] = qc[i] + amp[i] * std::sin(omega[i] * t + phase[i]);
        return q;
      };
      auto qd_of = [&](double t) {
        Vector3d q;
        for (int i = 0; i < 3; ++i) q[i] = amp[i] * omega[i] * std::cos(omega[i] * t + phase[i]);
        return q;
      };
      auto qdd_of = [&](double t) {
        Vector3d q;
        for (int i = 0; i < 3; ++i) q[i] = -amp[i] * omega[i] * omega[i] * std::sin(omega[i] * t + phase[i]);
        return q;
      };
      const double h = 1e-3;  // s; fourth-order central differences of the foot path
      for (double t = 0; t < 1.5; t += 0.05) {
        const Vector3d pm2 = k.Fk(q_of(t - 2 * h)), pm1 = k.Fk(q_of(t - h)), p0 = k.Fk(q_of(t)),
                       pp1 = k.Fk(q_of(t + h)), pp2 = k.Fk(q_of(t + 2 * h));
        const Vector3d v = (-pp2 + 8 * pp1 - 8 * pm1 + pm2) / (12 * h);
        const Vector3d a = (-pp2 + 16 * pp1 - 30 * p0 + 16 * pm1 - pm2) / (12 * h * h);
        const Vector3d q = q_of(t), qd = qd_of(t);
        worst_qd = std::max(worst_qd, (k.JointRates(q, v) - qd).cwiseAbs().maxCoeff());
        worst_qdd = std::max(worst_qdd, (k.JointAccelerations(q, qd, a) - qdd_of(t)).cwiseAbs().maxCoeff());
        worst_jdot = std::max(worst_jdot, (k.FootAcceleration(q, qd, qdd_of(t)) - a).norm());
        // The combined call of the controller is the same arithmetic as the two calls.
        Vector3d qd2, qdd2;
        k.JointRatesAndAccelerations(q, v, a, &qd2, &qdd2);
        const Vector3d qd1 = k.JointRates(q, v);
        EXPECT_EQ(qd2, qd1) << robot.name << LegName(leg) << " t = " << t;
        EXPECT_EQ(qdd2, k.JointAccelerations(q, qd1, a)) << robot.name << LegName(leg) << " t = " << t;
        // And IK with the rates at its answer (the controller's per-leg call) is IK then the rates.
        const Vector3d target = p0 + Vector3d(0.01, -0.01, 0.02);
        Vector3d q_ik, qd3, qdd3, q_sep;
        const IkResult r3 = k.IkRatesAndAccelerations(target, v, a, &q_ik, &qd3, &qdd3);
        const IkResult r1 = k.Ik(target, &q_sep);
        Vector3d qd4, qdd4;
        k.JointRatesAndAccelerations(q_sep, v, a, &qd4, &qdd4);
        EXPECT_EQ(q_ik, q_sep);
        EXPECT_EQ(r3.error, r1.error);
        EXPECT_EQ(r3.reachable, r1.reachable);
        EXPECT_EQ(r3.clamped, r1.clamped);
        EXPECT_EQ(qd3, qd4);
        EXPECT_EQ(qdd3, qdd4);
      }
    }
    EXPECT_LT(worst_qd, 1e-7) << robot.name;
    EXPECT_LT(worst_qdd, 1e-6) << robot.name;
    EXPECT_LT(worst_jdot, 1e-6) << robot.name;
    std::printf("[ %s ] max joint-rate error %.3g rad/s, joint-acceleration error %.3g rad/s^2\n",
                robot.name.c_str(), worst_qd, worst_qdd);
  }
}

TEST(LegKinematics, TargetsTooFarOrTooCloseAreMovedOntoTheWorkspaceBoundaryAndFlagged) {
  for (const Robot& robot : Robots()) {
    const ModelPtr free = WithoutLimits(*robot.model);  // the geometric boundary only
    auto plant = MakePlant(free);
    const Legs legs(*free);
    plant->SetJointPositions(HomePose(*free));
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegKinematics& k = legs.leg(leg);
      const PlantLeg m = MeasureLeg(*plant, k);
      // Centre of the leg plane's circle: the foot projected onto the HFE axis line.
      const Vector3d c = m.hfe + (m.foot - m.hfe).dot(m.n_hfe) * m.n_hfe;
      const Vector3d out = (m.foot - c).normalized();
      const double too_close = 0.3 * k.Geometry().min_reach;
      for (const Vector3d& target : {Vector3d(c + 3 * (m.foot - c)), Vector3d(c + too_close * out)}) {
        Vector3d q;
        const IkResult res = k.Ik(target, &q);
        EXPECT_FALSE(res.reachable) << robot.name << " " << LegName(leg);
        EXPECT_FALSE(res.clamped);
        const Vector3d p = k.Fk(q);
        EXPECT_NEAR(res.error, (p - target).norm(), 1e-12);
        EXPECT_GT(res.error, 1e-3);
        // On the boundary: the knee is stretched or folded, so J is singular...
        EXPECT_LT(SmallestSingularValue(k.Jacobian(q)), 1e-9) << robot.name << " " << LegName(leg);
        // ...and the foot lies on the ray from the circle's centre through the target.
        EXPECT_LT((p - c).cross(target - c).norm(), 1e-9 * (target - c).norm());
        EXPECT_GT((p - c).dot(target - c), 0);
      }
    }
    // A target on the HAA axis (inside the hip, |b_y| > 0 for ANYmal) is flagged, q finite.
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegKinematics& k = legs.leg(leg);
      Vector3d q;
      const IkResult res = k.Ik(k.Geometry().p_BHaa + 0.05 * k.Geometry().axis_haa, &q);
      EXPECT_TRUE(q.allFinite());
      if (std::abs(k.Geometry().lateral_offset) > 1e-3) {
        EXPECT_FALSE(res.reachable) << robot.name << " " << LegName(leg);
      }
    }
  }
}

TEST(LegKinematics, AnglesOutsideTheJointLimitsAreClampedIntoThemAndFlagged) {
  const Legs legs(*Hyq().model);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegKinematics& k = legs.leg(leg);
    // Below the hip with the knee nearly straight (ψ ≈ 0.2 rad): reachable, but past HyQ's
    // KFE limit (|KFE| ≥ 20°).  At q = 0 HyQ's leg hangs straight down.
    const Vector3d hfe = k.Geometry().p_BHfe;
    const Vector3d target = hfe + 0.995 * (k.Fk(Vector3d::Zero()) - hfe);
    Vector3d q;
    const IkResult res = k.Ik(target, &q);
    EXPECT_TRUE(res.reachable) << LegName(leg);
    EXPECT_TRUE(res.clamped) << LegName(leg);
    EXPECT_NEAR(res.error, (k.Fk(q) - target).norm(), 1e-12);
    EXPECT_GT(res.error, 1e-4);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(q[i], k.Lower()[i]);
      EXPECT_LE(q[i], k.Upper()[i]);
    }
    const double to_limit = std::min(std::abs(q[2] - k.Lower()[2]), std::abs(q[2] - k.Upper()[2]));
    EXPECT_LT(to_limit, 1e-12) << "KFE of " << LegName(leg) << " should sit at its limit";
  }
}

TEST(Legs, HyqLegsAreOrderedLfRfLhRhByNameAndMapToThePlantJoints) {
  auto plant = MakePlant(Hyq().model);
  const Legs legs(*Hyq().model);
  const char* const kPrefix[kNumLegs] = {"lf", "rf", "lh", "rh"};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const std::string p = kPrefix[leg];
    EXPECT_EQ(legs.leg(leg).FootLink(), p + "_foot");
    const char* const kJoint[3] = {"_haa_joint", "_hfe_joint", "_kfe_joint"};
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(legs.Joints(leg)[k], plant->JointIndex(p + kJoint[k]));
      EXPECT_EQ(legs.leg(leg).JointNames()[k], p + kJoint[k]);
    }
    EXPECT_EQ(Hyq().model->feet[legs.Foot(leg)].link, p + "_foot");
  }
  const Legs anymal(*Anymal().model);
  const char* const kAnymal[kNumLegs] = {"LF", "RF", "LH", "RH"};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_EQ(anymal.leg(leg).FootLink(), std::string(kAnymal[leg]) + "_FOOT");
    EXPECT_EQ(anymal.leg(leg).JointNames()[2], std::string(kAnymal[leg]) + "_KFE");
  }
}

TEST(Legs, HomeFootPositionsAreThePlantFeetAtTheHomePose) {
  for (const Robot& robot : Robots()) {
    auto plant = MakePlant(robot.model);
    const Legs legs(*robot.model);
    plant->SetJointPositions(HomePose(*robot.model));
    for (int leg = 0; leg < kNumLegs; ++leg)
      EXPECT_LT((legs.HomeFoot(leg) - ToEigen(plant->FootPosition(legs.Foot(leg)))).norm(), 1e-12);
  }
  // HyQ (0.341 m shank): feet at (±0.3674, ±0.3233, −0.5739) in the trunk frame (notes §1.6).
  const Legs hyq(*Hyq().model);
  const double sx[kNumLegs] = {1, 1, -1, -1}, sy[kNumLegs] = {1, -1, 1, -1};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_NEAR(hyq.HomeFoot(leg)[0], sx[leg] * 0.3674, 5e-4) << LegName(leg);
    EXPECT_NEAR(hyq.HomeFoot(leg)[1], sy[leg] * 0.3233, 5e-4) << LegName(leg);
    EXPECT_NEAR(hyq.HomeFoot(leg)[2], -0.5739, 5e-4) << LegName(leg);
  }
}

// ---- small inline robots ----------------------------------------------------------------------

std::string Link(const std::string& name, const std::string& extra = "") {
  return "<link name=\"" + name + "\"><inertial><mass value=\"1\"/>"
         "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>" +
         extra + "</link>\n";
}
std::string Joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& xyz, const std::string& axis,
                  const std::string& rpy = "0 0 0") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" +
         child + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"10\"/></joint>\n";
}
const std::string kSphere = "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision>";

TEST(LegKinematics, ALegWithTwoJointsIsAnErrorThatNamesTheFoot) {
  const std::string xml = "<robot name=\"biped\">" + Link("body") + Link("thigh") + Link("shank") +
                          Link("toe", kSphere) + Joint("hip", "revolute", "body", "thigh", "0.2 0.1 0", "0 1 0") +
                          Joint("knee", "revolute", "thigh", "shank", "0 0 -0.3", "0 1 0") +
                          Joint("ankle", "fixed", "shank", "toe", "0 0 -0.3", "0 1 0") + "</robot>";
  const RobotModel m = ParseUrdf(xml, "two_joint.urdf");
  try {
    LegKinematics leg(m, 0);
    FAIL() << "no error for a two-joint leg";
  } catch (const Error& e) {
    EXPECT_TRUE(Contains(e.what(), "'toe'")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "2 joint")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "two_joint.urdf")) << e.what();
  }
  EXPECT_THROW(Legs legs(m), Error);  // one foot, not four
}

TEST(LegKinematics, AKneeAxisNotParallelToTheHipIsAnErrorThatNamesTheJoint) {
  const std::string xml = "<robot name=\"odd\">" + Link("body") + Link("hip") + Link("thigh") + Link("shank") +
                          Link("toe", kSphere) + Joint("haa", "revolute", "body", "hip", "0.3 0.2 0", "1 0 0") +
                          Joint("hfe", "revolute", "hip", "thigh", "0 0.05 0", "0 1 0") +
                          Joint("kfe", "revolute", "thigh", "shank", "0 0 -0.3", "1 0 0") +
                          Joint("ankle", "fixed", "shank", "toe", "0 0 -0.3", "0 1 0") + "</robot>";
  const RobotModel m = ParseUrdf(xml, "odd.urdf");
  try {
    LegKinematics leg(m, 0);
    FAIL() << "no error for a knee axis perpendicular to the hip";
  } catch (const Error& e) {
    EXPECT_TRUE(Contains(e.what(), "'kfe'")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "'toe'")) << e.what();
  }
}

TEST(LegKinematics, SlightlySkewedUrdfAxesStillGiveAnExactRoundTrip) {
  // HFE origin turned 0.5 mrad about z (as a URDF that rounds π/2 would): HAA is then not
  // exactly ⟂ HFE, and the lateral and knee offsets make the closed form approximate.
  const std::string xml = "<robot name=\"skewed\">" + Link("body") + Link("hip") + Link("thigh") + Link("shank") +
                          Link("toe", kSphere) + Joint("haa", "revolute", "body", "hip", "0.3 0.2 0", "1 0 0") +
                          Joint("hfe", "revolute", "hip", "thigh", "0.05 0.08 0", "0 1 0", "0 0 0.0005") +
                          Joint("kfe", "revolute", "thigh", "shank", "0 0.03 -0.3", "0 1 0") +
                          Joint("ankle", "fixed", "shank", "toe", "0.04 -0.01 -0.3", "0 1 0") +
                          "<gaitlab><home joint=\"hfe\" position=\"0.6\"/><home joint=\"kfe\" position=\"-1.2\"/>"
                          "</gaitlab></robot>";
  const ModelPtr m = std::make_shared<const RobotModel>(ParseUrdf(xml, "skewed.urdf"));
  const LegKinematics leg(*m, 0);
  auto plant = MakePlant(m);
  std::mt19937 rng(5);
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Vector3d q0(std::uniform_real_distribution<double>(-0.4, 0.4)(rng),
                      std::uniform_real_distribution<double>(0.2, 1.0)(rng),
                      std::uniform_real_distribution<double>(-1.8, -0.6)(rng));
    plant->SetJointPositions(SimTK::Vector(3, q0.data()));
    const Vector3d target = ToEigen(plant->FootPosition(0));
    Vector3d q;
    EXPECT_TRUE(leg.Ik(target, &q).ok());
    plant->SetJointPositions(SimTK::Vector(3, q.data()));
    worst = std::max(worst, (ToEigen(plant->FootPosition(0)) - target).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(LegKinematics, FkJacobianIkAndJointRatesDoNotAllocate) {
  const Legs legs(*Anymal().model);
  const LegKinematics& k = legs.leg(2);
  const Vector3d target = legs.HomeFoot(2) + Vector3d(0.03, -0.01, 0.06);
  Vector3d q, acc = Vector3d::Zero();
  const long before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    const IkResult res = k.Ik(target + Vector3d(0, 0, 1e-4 * i), &q);
    acc += k.Fk(q) + k.Jacobian(q).col(1) + k.JointRates(q, Vector3d(0.1, 0.2, -0.3)) +
           k.JointAccelerations(q, Vector3d(1, -2, 3), Vector3d(0.5, 0, 1)) + Vector3d::Constant(res.error);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(acc.allFinite());
}

}  // namespace
}  // namespace gaitlab
