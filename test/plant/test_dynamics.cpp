// Plant dynamics queries: cross-checks between algorithms (mass matrix vs inverse dynamics vs
// forward dynamics, bias at rest vs gravity through the COM Jacobians, the velocity bias vs the
// power of the mass-matrix rate, foot Jacobian vs finite
// differences), round trips (ID∘FD), and a two-link pendulum against the manipulator equations
// written out by hand.
#include "plant/plant.h"

#include "plant/scenarios.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace gaitlab {
namespace {

using SimTK::Matrix;
using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::Transform;
using SimTK::Vec3;
using SimTK::Vector;

const std::string kHyq = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/hyq/hyq.urdf";
const std::string kAnymal = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/anymal_b/anymal_b.urdf";
const std::string kSolo = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/solo12/solo12.urdf";

std::shared_ptr<const RobotModel> Load(const std::string& path, bool fixed_base = false) {
  ModelOptions opt;
  opt.fixed_base = fixed_base;
  return std::make_shared<const RobotModel>(LoadUrdf(path, opt));
}

PlantParams InTheAir() {
  PlantParams p;
  p.ground.height = -10;  // far below: no contact at any pose used here
  return p;
}

double Uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// A random state: base pose and twist (floating base only), joints anywhere in their limits
// (±π where unlimited), joint rates up to 3 rad/s.
void SetRandomState(Plant* plant, std::mt19937& rng) {
  if (plant->Model().bodies[0].type == JointType::kFree) {
    const SimTK::Quaternion quat(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
    plant->SetBasePose(Transform(Rotation(quat), Vec3(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, 0, 1))));
  }
  Vector q(plant->NumJoints()), qd(plant->NumJoints());
  for (int j = 0; j < plant->NumJoints(); ++j) {
    const BodySpec& b = plant->JointSpec(j);
    q[j] = Uniform(rng, std::max(b.lower, -SimTK::Pi), std::min(b.upper, SimTK::Pi));
    qd[j] = Uniform(rng, -3, 3);
  }
  plant->SetJointPositions(q);
  plant->SetJointVelocities(qd);
  if (plant->Model().bodies[0].type == JointType::kFree)
    plant->SetBaseVelocity(SpatialVec(Vec3(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1)),
                                      Vec3(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1))));
}

Vector RandomVector(std::mt19937& rng, int n, double scale) {
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = Uniform(rng, -scale, scale);
  return v;
}

std::vector<Vec3> RandomFootForces(std::mt19937& rng, int feet) {
  std::vector<Vec3> f;
  for (int i = 0; i < feet; ++i) f.emplace_back(Uniform(rng, -100, 100), Uniform(rng, -100, 100), Uniform(rng, 0, 400));
  return f;
}

double MaxAbsDiff(const Vector& a, const Vector& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (int i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

Eigen::MatrixXd ToEigen(const Matrix& M) {
  Eigen::MatrixXd E(M.nrow(), M.ncol());
  for (int r = 0; r < M.nrow(); ++r)
    for (int c = 0; c < M.ncol(); ++c) E(r, c) = M(r, c);
  return E;
}

// Plant::ForwardDynamics realizes only to Velocity, but Simbody's forward dynamics reads the
// articulated-body inertias of the Dynamics stage, so on a freshly set state it throws (the
// test ForwardDynamicsWorksRightAfterTheStateIsSet below). The other tests realize first, so
// that they check the numbers rather than that bug.
Vector FD(const Plant& plant, const Vector& tau, const std::vector<Vec3>& feet = {}) {
  plant.System().realize(plant.State(), SimTK::Stage::Dynamics);
  return plant.ForwardDynamics(tau, feet);
}

// ---------------------------------------------------------------------------------------------
TEST(Dynamics, ForwardDynamicsWorksRightAfterTheStateIsSet) {
  Plant plant(Load(kHyq), InTheAir());
  std::mt19937 rng(1);
  SetRandomState(&plant, rng);
  const Vector tau = RandomVector(rng, plant.NumMobilities(), 20);
  Vector udot;
  EXPECT_NO_THROW(udot = plant.ForwardDynamics(tau)) << "ForwardDynamics on a state realized only to Velocity";
  if (udot.size() == plant.NumMobilities()) {
    EXPECT_LT(MaxAbsDiff(udot, FD(plant, tau)), 1e-12);
  }
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefiniteAtRandomStates) {
  std::mt19937 rng(2);
  for (const std::string& path : {kHyq, kAnymal, kSolo}) {
    for (bool fixed : {false, true}) {
      Plant plant(Load(path, fixed), InTheAir());
      for (int trial = 0; trial < 20; ++trial) {
        SetRandomState(&plant, rng);
        const Eigen::MatrixXd M = ToEigen(plant.MassMatrix());
        ASSERT_EQ(M.rows(), plant.NumMobilities());
        EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12 * M.cwiseAbs().maxCoeff()) << path;
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose())).eigenvalues();
        EXPECT_GT(ev.minCoeff(), 0.0) << path << (fixed ? " fixed" : " floating");
        EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success) << path;
      }
    }
  }
}

TEST(Dynamics, FloatingBaseMassMatrixCarriesTheTotalMassOnItsTranslations) {
  std::mt19937 rng(3);
  Plant plant(Load(kHyq), InTheAir());
  for (int trial = 0; trial < 5; ++trial) {
    SetRandomState(&plant, rng);
    const Matrix M = plant.MassMatrix();
    for (int r = 3; r < 6; ++r)
      for (int c = 3; c < 6; ++c) EXPECT_NEAR(M(r, c), r == c ? 84.756 : 0.0, 1e-10);
  }
}

TEST(Dynamics, MassMatrixGivesTheKineticEnergy) {
  std::mt19937 rng(4);
  Plant plant(Load(kHyq), InTheAir());
  for (int trial = 0; trial < 10; ++trial) {
    SetRandomState(&plant, rng);
    const Vector& u = plant.State().getU();
    const Matrix M = plant.MassMatrix();
    const double ke = 0.5 * (~u * (M * u));
    plant.System().realize(plant.State(), SimTK::Stage::Velocity);
    EXPECT_NEAR(ke, plant.Matter().calcKineticEnergy(plant.State()), 1e-10 * std::max(1.0, ke));
  }
}

TEST(Dynamics, InverseDynamicsOfForwardDynamicsReturnsTheTorquesAtRandomStates) {
  std::mt19937 rng(5);
  for (bool fixed : {false, true}) {
    Plant plant(Load(kHyq, fixed), InTheAir());
    for (int trial = 0; trial < 30; ++trial) {
      SetRandomState(&plant, rng);
      const Vector tau = RandomVector(rng, plant.NumMobilities(), 100);
      const bool with_feet = trial % 2 == 1;
      const std::vector<Vec3> feet = with_feet ? RandomFootForces(rng, plant.NumFeet()) : std::vector<Vec3>{};
      const Vector udot = FD(plant, tau, feet);
      EXPECT_LT(MaxAbsDiff(plant.InverseDynamics(udot, feet), tau), 1e-8)
          << (fixed ? "fixed" : "floating") << (with_feet ? ", foot forces" : "");
    }
  }
}

TEST(Dynamics, ForwardDynamicsOfInverseDynamicsReturnsTheAccelerations) {
  std::mt19937 rng(6);
  Plant plant(Load(kAnymal), InTheAir());
  for (int trial = 0; trial < 20; ++trial) {
    SetRandomState(&plant, rng);
    const Vector udot = RandomVector(rng, plant.NumMobilities(), 10);
    const std::vector<Vec3> feet = RandomFootForces(rng, plant.NumFeet());
    EXPECT_LT(MaxAbsDiff(FD(plant, plant.InverseDynamics(udot, feet), feet), udot), 1e-8);
  }
}

TEST(Dynamics, MassMatrixTimesAccelerationPlusBiasEqualsTheTorques) {
  std::mt19937 rng(7);
  Plant plant(Load(kHyq), InTheAir());
  for (int trial = 0; trial < 20; ++trial) {
    SetRandomState(&plant, rng);
    const Vector tau = RandomVector(rng, plant.NumMobilities(), 100);
    const Vector udot = FD(plant, tau);
    const Vector lhs = plant.MassMatrix() * udot + plant.BiasForces();
    EXPECT_LT(MaxAbsDiff(lhs, tau), 1e-8);
    // and with any udot: ID(udot) = M udot + h (calcM against the recursive residual)
    const Vector a = RandomVector(rng, plant.NumMobilities(), 10);
    EXPECT_LT(MaxAbsDiff(plant.InverseDynamics(a), plant.MassMatrix() * a + plant.BiasForces()), 1e-9);
  }
}

// The velocity part of the bias, c(q, u) = h(q, u) - h(q, 0), does no net work on the kinetic
// energy T = 1/2 u^T M(q) u: with no gravity and no torque M udot = -c, and T is conserved, so
// 0 = dT/dt = u^T M udot + 1/2 u^T Mdot u, i.e.  u^T c = 1/2 u^T Mdot u.  Mdot is taken here by
// central differences of MassMatrix() along the motion (joint angles advanced by qdot dt, the
// base turned by omega dt; M does not depend on the base position): an expectation built from
// the mass matrix alone, independent of the recursive inverse dynamics that computes h.
TEST(Dynamics, VelocityPartOfTheBiasHasThePowerOfTheMassMatrixRate) {
  std::mt19937 rng(8);
  for (bool fixed : {false, true}) {
    Plant plant(Load(kHyq, fixed), InTheAir());
    for (int trial = 0; trial < 10; ++trial) {
      SetRandomState(&plant, rng);
      const Vector u = plant.State().getU();
      const Vector q = plant.JointPositions(), qd = plant.JointVelocities();
      const Transform X_GB = plant.BasePose();
      const Vec3 w_GB = plant.BaseVelocity()[0];
      const Vector h = plant.BiasForces();
      plant.SetJointVelocities(Vector(plant.NumJoints(), 0.0));
      if (!fixed) plant.SetBaseVelocity(SpatialVec(Vec3(0), Vec3(0)));
      const Vector c = h - plant.BiasForces();
      auto mass_at = [&](double dt) {
        plant.SetJointPositions(q + dt * qd);
        if (!fixed)
          plant.SetBasePose(Transform(Rotation(w_GB.norm() * dt, SimTK::UnitVec3(w_GB)) * X_GB.R(), X_GB.p()));
        return plant.MassMatrix();
      };
      const double dt = 1e-5;
      const Matrix Mdot = (mass_at(dt) - mass_at(-dt)) / (2 * dt);
      double power = 0, expected = 0, scale = 0;
      for (int i = 0; i < u.size(); ++i) {
        power += u[i] * c[i];
        for (int k = 0; k < u.size(); ++k) {
          expected += 0.5 * u[i] * Mdot(i, k) * u[k];
          scale += std::abs(0.5 * u[i] * Mdot(i, k) * u[k]);
        }
      }
      EXPECT_NEAR(power, expected, 1e-7 * scale) << (fixed ? "fixed" : "floating") << " base, trial " << trial;
      EXPECT_GT(scale, 0.1);  // the identity is not trivially 0 = 0
    }
  }
}

// At u = 0 the bias is gravity alone: h = -Σ_i J_iᵀ m_i g = Σ_i m_i 9.81 (row z of J_i)ᵀ, with J_i the
// station Jacobian of body i's mass centre.
TEST(Dynamics, BiasAtRestIsGravityThroughTheComJacobians) {
  std::mt19937 rng(9);
  for (bool fixed : {false, true}) {
    Plant plant(Load(kHyq, fixed), InTheAir());
    for (int trial = 0; trial < 10; ++trial) {
      SetRandomState(&plant, rng);
      plant.SetJointVelocities(Vector(plant.NumJoints(), 0.0));
      if (!fixed) plant.SetBaseVelocity(SpatialVec(Vec3(0), Vec3(0)));
      plant.System().realize(plant.State(), SimTK::Stage::Position);
      Vector expected(plant.NumMobilities(), 0.0);
      for (size_t i = 0; i < plant.Model().bodies.size(); ++i) {
        const BodySpec& b = plant.Model().bodies[i];
        Matrix J;
        plant.Matter().calcStationJacobian(plant.State(), plant.Body(int(i)).getMobilizedBodyIndex(), b.com_B, J);
        for (int k = 0; k < plant.NumMobilities(); ++k) expected[k] += b.mass * 9.81 * J(2, k);
      }
      EXPECT_LT(MaxAbsDiff(plant.BiasForces(), expected), 1e-10);
    }
  }
}

TEST(Dynamics, VelocityPartOfTheBiasIsQuadraticInTheVelocities) {
  std::mt19937 rng(10);
  Plant plant(Load(kHyq, true), InTheAir());
  for (int trial = 0; trial < 10; ++trial) {
    SetRandomState(&plant, rng);
    const Vector qd = plant.JointVelocities();
    const Vector h1 = plant.BiasForces();
    plant.SetJointVelocities(2.0 * qd);
    const Vector h2 = plant.BiasForces();
    plant.SetJointVelocities(-1.0 * qd);
    const Vector hm = plant.BiasForces();
    plant.SetJointVelocities(Vector(plant.NumJoints(), 0.0));
    const Vector h0 = plant.BiasForces();
    EXPECT_LT(MaxAbsDiff(h2 - h0, 4.0 * (h1 - h0)), 1e-9);
    EXPECT_LT(MaxAbsDiff(hm, h1), 1e-9);
  }
}

TEST(Dynamics, FootForcesEnterInverseDynamicsThroughTheFootJacobianTranspose) {
  std::mt19937 rng(11);
  Plant plant(Load(kHyq), InTheAir());
  for (int trial = 0; trial < 10; ++trial) {
    SetRandomState(&plant, rng);
    const Vector udot = RandomVector(rng, plant.NumMobilities(), 5);
    const std::vector<Vec3> feet = RandomFootForces(rng, plant.NumFeet());
    Vector expected = plant.InverseDynamics(udot);
    for (int f = 0; f < plant.NumFeet(); ++f) {
      const Matrix J = plant.FootJacobian(f);
      for (int k = 0; k < plant.NumMobilities(); ++k)
        for (int r = 0; r < 3; ++r) expected[k] -= J(r, k) * feet[f][r];
    }
    EXPECT_LT(MaxAbsDiff(plant.InverseDynamics(udot, feet), expected), 1e-9);
  }
}

// Column k of the foot Jacobian against central differences of FootPosition: joints by their
// angle, the base by a translation along G's axes (u 3..5) and a rotation about G's axes through
// the base origin (u 0..2; the free joint's u is (angular, linear) velocity in G).
TEST(Dynamics, FootJacobianEqualsFiniteDifferencesOfFootPosition) {
  std::mt19937 rng(12);
  Plant plant(Load(kHyq), InTheAir());
  const double eps = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    SetRandomState(&plant, rng);
    const Transform X0 = plant.BasePose();
    const Vector q0 = plant.JointPositions();
    for (int f = 0; f < plant.NumFeet(); ++f) {
      const Matrix J = plant.FootJacobian(f);
      ASSERT_EQ(J.nrow(), 3);
      ASSERT_EQ(J.ncol(), 18);
      auto expect_column = [&](int k, const Vec3& plus, const Vec3& minus, const char* what) {
        const Vec3 d = (plus - minus) / (2 * eps);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(J(r, k), d[r], 1e-7) << what << " column " << k << " foot " << f;
      };
      for (int j = 0; j < plant.NumJoints(); ++j) {
        Vector q = q0;
        q[j] += eps;
        plant.SetJointPositions(q);
        const Vec3 p = plant.FootPosition(f);
        q[j] -= 2 * eps;
        plant.SetJointPositions(q);
        const Vec3 m = plant.FootPosition(f);
        expect_column(plant.JointU(j), p, m, "joint");
      }
      plant.SetJointPositions(q0);
      for (int a = 0; a < 3; ++a) {
        const SimTK::CoordinateAxis axis(a);
        plant.SetBasePose(Transform(Rotation(eps, axis) * X0.R(), X0.p()));
        const Vec3 pr = plant.FootPosition(f);
        plant.SetBasePose(Transform(Rotation(-eps, axis) * X0.R(), X0.p()));
        const Vec3 mr = plant.FootPosition(f);
        expect_column(a, pr, mr, "base rotation");
        Vec3 dp(0);
        dp[a] = eps;
        plant.SetBasePose(Transform(X0.R(), X0.p() + dp));
        const Vec3 pt = plant.FootPosition(f);
        plant.SetBasePose(Transform(X0.R(), X0.p() - dp));
        const Vec3 mt = plant.FootPosition(f);
        expect_column(3 + a, pt, mt, "base translation");
      }
      plant.SetBasePose(X0);
    }
  }
}

TEST(Dynamics, FootVelocityIsTheFootJacobianTimesTheMobilities) {
  std::mt19937 rng(13);
  Plant plant(Load(kHyq), InTheAir());
  for (int trial = 0; trial < 10; ++trial) {
    SetRandomState(&plant, rng);
    for (int f = 0; f < plant.NumFeet(); ++f) {
      const Vector v = plant.FootJacobian(f) * plant.State().getU();
      const Vec3 w = plant.FootVelocity(f);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(v[r], w[r], 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Two-link pendulum hanging from a welded base, both joints about +y, angles from the downward
// vertical. Link i: mass m_i, COM c_i below its joint, inertia I_i about the joint axis through
// its COM; the elbow is l1 below the shoulder. With h = m2 l1 c2 sin q2:
//   M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2)
//   M12 = I2 + m2 (c2² + l1 c2 cos q2),   M22 = I2 + m2 c2²
//   C1 = -h (2 q̇1 q̇2 + q̇2²),             C2 = h q̇1²
//   G1 = g (m1 c1 + m2 l1) sin q1 + g m2 c2 sin(q1 + q2),   G2 = g m2 c2 sin(q1 + q2)
//   τ = M q̈ + C + G
// ---------------------------------------------------------------------------------------------
struct Pendulum {
  double m1 = 1.3, c1 = 0.25, I1 = 0.03, l1 = 0.6;
  double m2 = 0.7, c2 = 0.3, I2 = 0.012;
  double g = 9.81;

  std::string Urdf() const {
    auto s = [](double x) { return std::to_string(x); };
    const std::string lim = "<axis xyz=\"0 1 0\"/><limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"50\"/>";
    return "<robot name=\"pendulum\">"
           "<link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
           "<link name=\"upper\"><inertial><origin xyz=\"0 0 -" + s(c1) + "\"/><mass value=\"" + s(m1) +
           "\"/><inertia ixx=\"0.02\" iyy=\"" + s(I1) + "\" izz=\"0.015\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
           "<link name=\"lower\"><inertial><origin xyz=\"0 0 -" + s(c2) + "\"/><mass value=\"" + s(m2) +
           "\"/><inertia ixx=\"0.01\" iyy=\"" + s(I2) + "\" izz=\"0.005\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
           "<joint name=\"shoulder\" type=\"revolute\"><parent link=\"base\"/><child link=\"upper\"/>" + lim + "</joint>"
           "<joint name=\"elbow\" type=\"revolute\"><parent link=\"upper\"/><child link=\"lower\"/><origin xyz=\"0 0 -" + s(l1) +
           "\"/>" + lim + "</joint></robot>";
  }
  void Mass(double q2, double* M11, double* M12, double* M22) const {
    *M11 = I1 + I2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q2));
    *M12 = I2 + m2 * (c2 * c2 + l1 * c2 * std::cos(q2));
    *M22 = I2 + m2 * c2 * c2;
  }
  void Bias(double q1, double q2, double qd1, double qd2, double* b1, double* b2) const {
    const double h = m2 * l1 * c2 * std::sin(q2);
    *b1 = -h * (2 * qd1 * qd2 + qd2 * qd2) + g * (m1 * c1 + m2 * l1) * std::sin(q1) + g * m2 * c2 * std::sin(q1 + q2);
    *b2 = h * qd1 * qd1 + g * m2 * c2 * std::sin(q1 + q2);
  }
};

std::shared_ptr<const RobotModel> PendulumModel(const Pendulum& p) {
  ModelOptions opt;
  opt.fixed_base = true;
  return std::make_shared<const RobotModel>(ParseUrdf(p.Urdf(), "pendulum.urdf", opt));
}

TEST(Dynamics, TwoLinkPendulumInverseDynamicsMatchesTheManipulatorEquations) {
  const Pendulum P;
  Plant plant(PendulumModel(P), InTheAir());
  ASSERT_EQ(plant.NumMobilities(), 2);
  const int u1 = plant.JointU(plant.JointIndex("shoulder")), u2 = plant.JointU(plant.JointIndex("elbow"));
  std::mt19937 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    const double q1 = Uniform(rng, -3, 3), q2 = Uniform(rng, -3, 3);
    const double qd1 = Uniform(rng, -5, 5), qd2 = Uniform(rng, -5, 5);
    const double qdd1 = Uniform(rng, -20, 20), qdd2 = Uniform(rng, -20, 20);
    Vector q(2), qd(2), udot(2);
    q[plant.JointIndex("shoulder")] = q1;
    q[plant.JointIndex("elbow")] = q2;
    qd[plant.JointIndex("shoulder")] = qd1;
    qd[plant.JointIndex("elbow")] = qd2;
    udot[u1] = qdd1;
    udot[u2] = qdd2;
    plant.SetJointPositions(q);
    plant.SetJointVelocities(qd);
    double M11, M12, M22, b1, b2;
    P.Mass(q2, &M11, &M12, &M22);
    P.Bias(q1, q2, qd1, qd2, &b1, &b2);
    const Vector tau = plant.InverseDynamics(udot);
    EXPECT_NEAR(tau[u1], M11 * qdd1 + M12 * qdd2 + b1, 1e-10) << "q " << q1 << " " << q2;
    EXPECT_NEAR(tau[u2], M12 * qdd1 + M22 * qdd2 + b2, 1e-10) << "q " << q1 << " " << q2;
    const Matrix M = plant.MassMatrix();
    EXPECT_NEAR(M(u1, u1), M11, 1e-12);
    EXPECT_NEAR(M(u1, u2), M12, 1e-12);
    EXPECT_NEAR(M(u2, u2), M22, 1e-12);
  }
}

TEST(Dynamics, TwoLinkPendulumForwardDynamicsSolvesTheManipulatorEquations) {
  const Pendulum P;
  Plant plant(PendulumModel(P), InTheAir());
  const int u1 = plant.JointU(plant.JointIndex("shoulder")), u2 = plant.JointU(plant.JointIndex("elbow"));
  std::mt19937 rng(15);
  for (int trial = 0; trial < 50; ++trial) {
    const double q1 = Uniform(rng, -3, 3), q2 = Uniform(rng, -3, 3);
    const double qd1 = Uniform(rng, -5, 5), qd2 = Uniform(rng, -5, 5);
    const double t1 = Uniform(rng, -10, 10), t2 = Uniform(rng, -10, 10);
    Vector q(2), qd(2), tau(2);
    q[plant.JointIndex("shoulder")] = q1;
    q[plant.JointIndex("elbow")] = q2;
    qd[plant.JointIndex("shoulder")] = qd1;
    qd[plant.JointIndex("elbow")] = qd2;
    tau[u1] = t1;
    tau[u2] = t2;
    plant.SetJointPositions(q);
    plant.SetJointVelocities(qd);
    double M11, M12, M22, b1, b2;
    P.Mass(q2, &M11, &M12, &M22);
    P.Bias(q1, q2, qd1, qd2, &b1, &b2);
    const double det = M11 * M22 - M12 * M12, r1 = t1 - b1, r2 = t2 - b2;
    const Vector udot = FD(plant, tau);
    EXPECT_NEAR(udot[u1], (M22 * r1 - M12 * r2) / det, 1e-9);
    EXPECT_NEAR(udot[u2], (M11 * r2 - M12 * r1) / det, 1e-9);
  }
}

TEST(Dynamics, HangingPendulumAtRestNeedsNoTorqueAndHorizontalNeedsTheGravityMoment) {
  const Pendulum P;
  Plant plant(PendulumModel(P), InTheAir());
  const int u1 = plant.JointU(plant.JointIndex("shoulder")), u2 = plant.JointU(plant.JointIndex("elbow"));
  Vector tau = plant.InverseDynamics(Vector(2, 0.0));
  EXPECT_NEAR(tau[u1], 0, 1e-12);
  EXPECT_NEAR(tau[u2], 0, 1e-12);
  // Straight out along -x (q1 = +90° about +y): the shoulder holds g (m1 c1 + m2 (l1 + c2)).
  Vector q(2, 0.0);
  q[plant.JointIndex("shoulder")] = SimTK::Pi / 2;
  plant.SetJointPositions(q);
  tau = plant.InverseDynamics(Vector(2, 0.0));
  EXPECT_NEAR(tau[u1], 9.81 * (1.3 * 0.25 + 0.7 * (0.6 + 0.3)), 1e-10);
  EXPECT_NEAR(tau[u2], 9.81 * 0.7 * 0.3, 1e-10);
}

// ---------------------------------------------------------------------------------------------
TEST(Dynamics, MechanicalPowerIsTheSumOfAbsoluteJointPowersWithSaturatedTorques) {
  Plant plant(Load(kHyq, true), InTheAir());
  EXPECT_EQ(plant.MechanicalPower(), 0.0);  // nothing applied yet
  std::mt19937 rng(16);
  Vector q(plant.NumJoints()), qd(plant.NumJoints()), tau(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) {
    const BodySpec& b = plant.JointSpec(j);
    q[j] = 0.5 * (b.lower + b.upper);
    qd[j] = Uniform(rng, -2, 2);
    tau[j] = (j % 3 == 0) ? (j % 2 ? 400.0 : -400.0) : Uniform(rng, -100, 100);  // some beyond 150 Nm
  }
  plant.SetJointPositions(q);
  plant.SetJointVelocities(qd);
  ASSERT_TRUE(plant.Step(tau).ok());
  const Vector applied = plant.AppliedTorques();
  const Vector v = plant.JointVelocities();
  double expected = 0;
  for (int j = 0; j < plant.NumJoints(); ++j) {
    const double t = std::clamp(tau[j], -150.0, 150.0);  // URDF effort limit of every HyQ joint
    EXPECT_EQ(applied[j], t) << plant.JointName(j);
    expected += std::abs(t * v[j]);
  }
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(plant.MechanicalPower(), expected, 1e-12 * expected);
}

// The plant keeps what the control loop asks twice of one state (each foot's contact sample, the
// trunk's angles) until the state changes, and its next step's anchor update reuses the samples.
// So a plant asked every tick and one never asked must step to the same state bit for bit, and
// the answers after a step or a state change must be those of a plant that never answered before.
// HyQ dropped from 2 cm with a sideways push: touch-downs, sliding and sticking feet.
TEST(Dynamics, QueriesOfAStateAreReusedUntilItChangesAndNeverChangeTheMotion) {
  Plant asked(Load(kHyq), PlantParams{}), quiet(Load(kHyq), PlantParams{});
  const JointHold hold_asked = StandOnGround(asked, 0.02), hold_quiet = StandOnGround(quiet, 0.02);
  const SpatialVec push(Vec3(0.5, 0, 0), Vec3(0.3, 0.8, 0));
  asked.SetBaseVelocity(push);
  quiet.SetBaseVelocity(push);
  double most_force = 0;
  for (int k = 0; k < 600; ++k) {
    for (int f = 0; f < asked.NumFeet(); ++f) most_force = std::max(most_force, asked.FootContact(f).normal_force);
    (void)asked.BaseRpy();
    ASSERT_TRUE(asked.Step(hold_asked.Torques(asked)).ok());
    ASSERT_TRUE(quiet.Step(hold_quiet.Torques(quiet)).ok());
  }
  EXPECT_GT(most_force, 100.0);  // the feet did carry the robot
  const Vector &qa = asked.State().getQ(), &qq = quiet.State().getQ();
  const Vector &ua = asked.State().getU(), &uq = quiet.State().getU();
  for (int i = 0; i < qa.size(); ++i) ASSERT_EQ(qa[i], qq[i]) << "q " << i;
  for (int i = 0; i < ua.size(); ++i) ASSERT_EQ(ua[i], uq[i]) << "u " << i;
  // After the steps: the asked plant's answers are this state's (quiet answers for the first time).
  auto expect_same_answers = [](const Plant& a, const Plant& b) {
    for (int f = 0; f < a.NumFeet(); ++f) {
      const ContactSample ca = a.FootContact(f), cb = b.FootContact(f);
      EXPECT_EQ(ca.in_contact, cb.in_contact) << "foot " << f;
      EXPECT_EQ(ca.penetration, cb.penetration) << "foot " << f;
      EXPECT_EQ(ca.force_G, cb.force_G) << "foot " << f;
    }
    EXPECT_EQ(a.BaseRpy().roll, b.BaseRpy().roll);
    EXPECT_EQ(a.BaseRpy().pitch, b.BaseRpy().pitch);
    EXPECT_EQ(a.BaseRpy().yaw, b.BaseRpy().yaw);
  };
  expect_same_answers(asked, quiet);
  // A state set from outside: the asked plant forgets; a third plant set the same way has never
  // answered anything.
  Plant fresh(Load(kHyq), PlantParams{});
  const Transform X(Rotation(0.1, SimTK::XAxis), asked.BasePose().p());
  const SpatialVec V = asked.BaseVelocity();
  Vector q = asked.JointPositions();
  for (int j = 0; j < q.size(); ++j) q[j] += 0.05;
  const Vector qd = asked.JointVelocities();
  for (Plant* p : {&asked, &fresh}) {
    p->SetJointPositions(q);
    p->SetJointVelocities(qd);
    p->SetBasePose(X);
    p->SetBaseVelocity(V);
  }
  expect_same_answers(asked, fresh);
  EXPECT_GT(std::abs(asked.BaseRpy().roll - quiet.BaseRpy().roll), 0.05);
}

TEST(Dynamics, QueriesRejectWronglySizedArguments) {
  Plant plant(Load(kHyq), InTheAir());
  EXPECT_THROW(plant.InverseDynamics(Vector(12, 0.0)), Error);
  EXPECT_THROW(plant.ForwardDynamics(Vector(12, 0.0)), Error);
  EXPECT_THROW(plant.InverseDynamics(Vector(18, 0.0), std::vector<Vec3>(3, Vec3(0))), Error);
  EXPECT_THROW(plant.SetJointPositions(Vector(11, 0.0)), Error);
  EXPECT_THROW(plant.JointIndex("no_such_joint"), Error);
}

}  // namespace
}  // namespace gaitlab
