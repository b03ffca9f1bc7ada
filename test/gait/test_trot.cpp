// The trot controller in closed loop on the Simbody plant (issue 3 §4): InvDyn against the
// passive rest scenario, trunk stabilisation from a rolled stance, phase-estimator lock, a 3 s
// trot at 1 m/s, the policy JSON round trip, bad input and determinism.
//
// References are taken from outside the code under test wherever possible: the rest scenario's
// contact forces come from the simulated compliant ground (not from statics), the total load
// from the URDF masses, the trunk roll and the joint limits straight from the plant and the
// URDF, the walked distance from the base position seen by the observer.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "gait/leg_kinematics.h"
#include "gait/robot_defaults.h"
#include "gait/trot_controller.h"
#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "lib/archive.h"
#include "plant/plant.h"
#include "plant/scenarios.h"
#include "plant/statics.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;
using SimTK::Vector;
using ModelPtr = std::shared_ptr<const RobotModel>;

using test_util::Hyq;
const Legs& HyqLegs() {
  static const Legs legs(*Hyq());
  return legs;
}

// Mass from the URDF bodies, not from the plant.
double UrdfMass(const RobotModel& m) {
  double s = 0;
  for (const BodySpec& b : m.bodies) s += b.mass;
  return s;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gaitlab_trot_" + std::to_string(::getpid()) + "_" + name;
}
void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ------------------------------------------------------------------------------------------
// 1. InvDyn in a static four-foot stance vs the rest scenario (`gaitlab contact rest`).

TEST(Trot, InvDynInAStaticFourFootStanceReproducesTheFootLoadsOfContactRestWithin2Percent) {
  const ModelPtr& model = Hyq();
  const PlantParams pp;  // defaults, as `gaitlab contact rest`
  const RestResult rest = RunRest(model, pp, 2.0);
  ASSERT_TRUE(rest.status.ok()) << rest.status.message;
  ASSERT_TRUE(rest.settled) << "base speed " << rest.base_speed;
  ASSERT_EQ(rest.feet.size(), model->feet.size());

  // Same posture, built independently: home pose on the ground, every foot in stance.
  Plant plant(model, pp);
  StandOnGround(plant, 0.0);
  const std::vector<bool> all(plant.NumFeet(), true);
  // The controller's InvDyn term (SolveStanceDynamics, udot = 0, no trunk wrench) and the
  // static solver must agree exactly: the latter is the former at rest.
  const StaticStance invdyn = SolveStanceDynamics(plant, Vector(plant.NumMobilities(), 0.0), all);
  const StaticStance stat = SolveStaticStance(plant, all);
  EXPECT_LT(invdyn.base_residual, 1e-6);

  const double mg = UrdfMass(*model) * pp.sim.gravity;
  double sum_fz = 0, sum_rest = 0;
  Vec3 moment_xy(0);  // sum f_z (p_foot - com) horizontal: zero at equilibrium
  const Vec3 com = plant.CenterOfMass();
  for (int f = 0; f < plant.NumFeet(); ++f) {
    ASSERT_EQ(rest.feet[f].link, model->feet[f].link);
    const double fz = invdyn.foot_forces[f][2];
    EXPECT_NEAR(stat.foot_forces[f][2], fz, 1e-9 * mg);
    const double fr = rest.feet[f].normal_force;
    std::printf("  [rest] %-12s InvDyn fz = %8.3f N   rest normal = %8.3f N   rel diff = %+.4f%%\n",
                model->feet[f].link.c_str(), fz, fr, 100 * (fz - fr) / fr);
    EXPECT_NEAR(fz, fr, 0.02 * fr) << model->feet[f].link;
    sum_fz += fz;
    sum_rest += fr;
    const Vec3 r = plant.FootPosition(f) - com;
    moment_xy[0] += fz * r[0];
    moment_xy[1] += fz * r[1];
  }
  std::printf("  [rest] m g = %.4f N  sum InvDyn fz = %.4f N  sum rest = %.4f N  COP - COM = (%.2e, %.2e) m\n",
              mg, sum_fz, sum_rest, moment_xy[0] / sum_fz, moment_xy[1] / sum_fz);
  EXPECT_NEAR(sum_fz, mg, 1e-6 * mg);
  EXPECT_NEAR(sum_rest, mg, 0.005 * mg);
  // The centre of pressure of the InvDyn loads lies under the centre of mass.
  EXPECT_NEAR(moment_xy[0] / sum_fz, 0, 1e-6);
  EXPECT_NEAR(moment_xy[1] / sum_fz, 0, 1e-6);
}

TEST(Trot, StanceForcesAreTheLeastSquaresFitWithMomentsInForceUnits) {
  // Two diagonal feet cannot push a moment about the line through them, so the base wrench is
  // met in the least-squares sense, with the moment rows divided by the moment length ℓ.
  // Checked against the weighted least squares written out here (pseudo-inverse of the
  // weighted rows), and with four feet, where the wrench is met exactly, ℓ must not matter.
  const ModelPtr& model = Hyq();
  Plant plant(model, PlantParams{});
  StandOnGround(plant, 0.0);
  const Vector udot(plant.NumMobilities(), 0.0);
  const SimTK::SpatialVec W(Vec3(3, -2, 1), Vec3(10, -5, 0));
  std::vector<bool> diagonal(plant.NumFeet(), false);
  diagonal[0] = diagonal[3] = true;  // lf, rh
  const Vector tau0 = plant.InverseDynamics(udot);
  const Vec3 p_GB = plant.BasePose().p();
  std::vector<StaticStance> fits;
  for (double l : {1.0, 0.3}) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
    Eigen::VectorXd b(6);
    for (int r = 0; r < 3; ++r) {
      b(r) = (tau0[r] + W[0][r]) / l;
      b(3 + r) = tau0[3 + r] + W[1][r];
    }
    int k = 0;
    for (int foot : {0, 3}) {
      const Vec3 r = plant.FootPosition(foot) - p_GB;
      const Eigen::Vector3d rv(r[0], r[1], r[2]);
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e(c) = 1;
        A.block<3, 1>(0, 3 * k + c) = rv.cross(e) / l;
        A(3 + c, 3 * k + c) = 1;
      }
      ++k;
    }
    const Eigen::VectorXd f = A.completeOrthogonalDecomposition().pseudoInverse() * b;
    const StaticStance st = SolveStanceDynamics(plant, udot, diagonal, W, l);
    k = 0;
    for (int foot : {0, 3}) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(st.foot_forces[foot][c], f(3 * k + c), 1e-8 * 850) << "l " << l;
      ++k;
    }
    fits.push_back(st);
  }
  // The trade-off differs with ℓ (the test would not see a solver that ignored it) ...
  double diff = 0;
  for (int foot : {0, 3}) diff = std::max(diff, (fits[0].foot_forces[foot] - fits[1].foot_forces[foot]).norm());
  EXPECT_GT(diff, 1.0);
  // ... and with all four feet it does not: the wrench is met exactly either way.
  const std::vector<bool> all(plant.NumFeet(), true);
  const StaticStance s1 = SolveStanceDynamics(plant, udot, all, W, 1.0), s2 = SolveStanceDynamics(plant, udot, all, W, 0.3);
  EXPECT_LT(s1.base_residual, 1e-8);
  EXPECT_LT(s2.base_residual, 1e-8);
  for (int foot = 0; foot < plant.NumFeet(); ++foot)
    EXPECT_LT((s1.foot_forces[foot] - s2.foot_forces[foot]).norm(), 1e-8 * 850);
}

// ------------------------------------------------------------------------------------------
// 2. Trunk stabilisation from a rolled four-foot stance.

struct RollRun {
  double roll0 = 0;         // rad, roll when the controller starts
  double roll_end = 0;      // rad, roll at t = duration
  double max_late = 0;      // rad, max |roll| over the last 0.3 s
  double first_below = -1;  // s, from when on |roll| stays below 0.02 rad (-1: not by the end)
  bool ok = true;
};

// HyQ stands in the controller's start posture and settles 0.3 s under the joint hold; the
// trunk is then rolled by `roll` about its own x axis with every foot kept where it stood (the
// legs re-solved by IK, all four feet still loaded), and the controller runs from t = 0.
RollRun RollRecovery(const TrotPolicy& policy, double roll, double duration = 1.0) {
  const ModelPtr& model = Hyq();
  const Legs& legs = HyqLegs();
  const PlantParams pp;
  Plant plant(model, pp);
  TrotController ctrl(model, policy, TrotParams{});
  const Vector start = ctrl.StartPosture(plant);
  const JointHold hold = StandOnGround(plant, 0.0, &start);
  for (int k = 0; k < 300; ++k) EXPECT_TRUE(plant.Step(hold.Torques(plant)).ok());
  std::array<Vec3, kNumLegs> feet_G;
  for (int i = 0; i < kNumLegs; ++i) feet_G[i] = plant.FootPosition(legs.Foot(i));
  const Transform X0 = plant.BasePose();
  const Transform X1(X0.R() * Rotation(roll, SimTK::XAxis), X0.p());
  Vector q = plant.JointPositions();
  for (int i = 0; i < kNumLegs; ++i) {
    const Vec3 p = ~X1 * feet_G[i];
    Eigen::Vector3d ql;
    const IkResult ik = legs.leg(i).Ik(Eigen::Vector3d(p[0], p[1], p[2]), &ql);
    EXPECT_TRUE(ik.ok()) << LegName(i) << " error " << ik.error;
    legs.Scatter(i, ql, &q);
  }
  plant.SetBasePose(X1);
  plant.SetJointPositions(q);
  plant.SetJointVelocities(Vector(plant.NumJoints(), 0.0));
  plant.SetBaseVelocity(SimTK::SpatialVec(Vec3(0), Vec3(0)));
  plant.ResetTime();
  for (int i = 0; i < kNumLegs; ++i)
    EXPECT_LT((plant.FootPosition(legs.Foot(i)) - feet_G[i]).norm(), 1e-9) << LegName(i);

  ctrl.Reset(plant);
  RollRun out;
  out.roll0 = plant.BaseRpy().roll;
  const int ticks = static_cast<int>(std::llround(duration / pp.sim.control_period));
  for (int k = 0; k < ticks; ++k) {
    if (!plant.Step(ctrl.Compute(plant)).ok()) {
      out.ok = false;
      break;
    }
    const double a = std::abs(plant.BaseRpy().roll);
    if (a >= 0.02) out.first_below = -1;
    else if (out.first_below < 0) out.first_below = plant.Time();
    if (k >= ticks - 300) out.max_late = std::max(out.max_late, a);
  }
  out.roll_end = plant.BaseRpy().roll;
  return out;
}

void PrintRoll(const char* what, const RollRun& r) {
  std::printf("  [roll] %-34s roll0 = %.4f  roll(1 s) = %+.5f  max|roll| over 0.7-1 s = %.5f  below 0.02 from t = %.3f s\n",
              what, r.roll0, r.roll_end, r.max_late, r.first_below);
}

// Standing: the WCPG with L = V = 0 and a 0.1 mm step height keeps the feet where they are.
TrotPolicy StandingPolicy() {
  TrotPolicy p = DefaultTrotPolicy(*Hyq(), HyqLegs(), 0.0);
  p.wcpg.H = 1e-4;
  p.wcpg.L = 0;
  p.wcpg.V = 0;
  return p;
}
TrotPolicy WithoutRollPd(TrotPolicy p) {
  p.gains.kp_roll = p.gains.kd_roll = 0;
  return p;
}
// Every joint stiffness and damping weight times `factor`.
TrotPolicy JointGainsTimes(TrotPolicy p, double factor) {
  for (int g = 0; g < kNumJointGroups; ++g) {
    std::vector<double> kp = p.gains.kp[g].weights(), kd = p.gains.kd[g].weights();
    for (double& w : kp) w *= factor;
    for (double& w : kd) w *= factor;
    p.gains.kp[g].set_weights(kp);
    p.gains.kd[g].set_weights(kd);
  }
  return p;
}

TEST(Trot, TrunkStabilisationBringsAnInitialTenthRadianRollBackBelow002RadWithinOneSecondWhileStanding) {
  const RollRun on = RollRecovery(StandingPolicy(), 0.1);
  PrintRoll("standing, default policy", on);
  ASSERT_TRUE(on.ok);
  EXPECT_NEAR(on.roll0, 0.1, 0.005);
  EXPECT_LT(std::abs(on.roll_end), 0.02);
  EXPECT_GE(on.first_below, 0);
  EXPECT_LE(on.first_below, 1.0);
  EXPECT_LT(on.max_late, 0.02);
  // For the record: at the default joint impedance the legs alone level the trunk as well.
  PrintRoll("standing, kp_roll = kd_roll = 0", RollRecovery(WithoutRollPd(StandingPolicy()), 0.1));
}

// With the joint impedance softened (x0.2) the legs alone level the trunk only slowly and with
// overshoot; the roll PD must then do the work: removing it leaves the recovery clearly worse.
// (A wrench applied with the wrong sign makes the PD-on run the worse one.)
TEST(Trot, TheTrunkRollPdIsWhatLevelsTheTrunkWhenTheJointImpedanceIsSoft) {
  const TrotPolicy soft = JointGainsTimes(StandingPolicy(), 0.2);
  const RollRun on = RollRecovery(soft, 0.1);
  const RollRun no = RollRecovery(WithoutRollPd(soft), 0.1);
  PrintRoll("standing, joints x0.2", on);
  PrintRoll("standing, joints x0.2, no roll PD", no);
  ASSERT_TRUE(on.ok && no.ok);
  EXPECT_LT(std::abs(on.roll_end), 0.02);
  EXPECT_GE(on.first_below, 0);
  EXPECT_LE(on.first_below, 1.0);
  EXPECT_GT(no.max_late, 3 * on.max_late);
  EXPECT_TRUE(no.first_below < 0 || no.first_below > on.first_below + 0.1)
      << "without the PD below 0.02 from " << no.first_below << " s, with it from " << on.first_below << " s";
}

TEST(Trot, TrunkStabilisationLevelsAnInitialTenthRadianRollWhileSteppingInPlace) {
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), HyqLegs(), 0.0);
  const RollRun on = RollRecovery(policy, 0.1);
  const RollRun no = RollRecovery(WithoutRollPd(policy), 0.1);
  PrintRoll("stepping in place, default policy", on);
  PrintRoll("stepping in place, no roll PD", no);
  ASSERT_TRUE(on.ok && no.ok);
  EXPECT_LT(std::abs(on.roll_end), 0.02);
  EXPECT_GE(on.first_below, 0);
  EXPECT_LE(on.first_below, 1.0);
  EXPECT_GT(no.max_late, 2 * on.max_late);
}

// ------------------------------------------------------------------------------------------
// 3. Phase estimator lock in the closed loop.

TEST(Trot, ThePhaseEstimatorLocksWithinThreeStridesInTheClosedLoop) {
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), HyqLegs(), 1.0);
  TrotRunOptions opt;
  opt.duration = 4.0;
  // The gait exists once the start-up ramp of step length and speed is over (TrotParams::
  // speed_ramp, 1 s): lock is judged three strides after that. During the ramp LF lands up to
  // 0.4 rad before its WCPG touch-down, and the estimator follows the measured touch-down.
  const double stride = 1 / policy.wcpg.f, t_lock = TrotParams{}.speed_ramp + 3 * stride;
  double sum_abs = 0, sum_sq = 0, max_abs = 0, max_first = 0, sum_signed = 0;
  int n = 0;
  std::vector<double> stride_abs(16, 0.0);  // mean |error| per stride, for the record
  std::vector<int> stride_n(16, 0);
  std::vector<double> td_lead;  // rad, WCPG phase of LF at its measured touch-downs, wrapped
  bool was_contact = true;
  const TrotSummary s = RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, opt,
                                [&](const Plant& plant, const TrotController& ctrl) {
                                  const TrotDiagnostics& d = ctrl.Diagnostics();
                                  const double e = std::abs(d.phase_error);
                                  const int k = static_cast<int>(plant.Time() / stride);
                                  if (k < 16) {
                                    stride_abs[k] += e;
                                    ++stride_n[k];
                                  }
                                  if (d.contact[0] && !was_contact)
                                    td_lead.push_back(std::remainder(d.wcpg_phase[0], 2 * M_PI));
                                  was_contact = d.contact[0];
                                  if (plant.Time() > t_lock) {
                                    sum_signed += d.phase_error;
                                    sum_abs += e;
                                    sum_sq += e * e;
                                    max_abs = std::max(max_abs, e);
                                    ++n;
                                  } else {
                                    max_first = std::max(max_first, e);
                                  }
                                });
  ASSERT_FALSE(s.fell);
  ASSERT_GT(n, 0);
  const double mean = sum_abs / n, rms = std::sqrt(sum_sq / n);
  std::printf("  [phase] f = %.3f Hz; over t > ramp + 3 strides = %.3f s: mean |e| = %.4f rad, rms = %.4f (summary %.4f), "
              "max = %.4f; max before = %.4f; estimated f = %.4f Hz\n  [phase] mean |e| per stride:",
              policy.wcpg.f, t_lock, mean, rms, s.phase_error_rms, max_abs, max_first, s.frequency);
  for (int k = 0; k < 16 && stride_n[k]; ++k) std::printf(" %.3f", stride_abs[k] / stride_n[k]);
  std::printf("\n  [phase] WCPG phase of LF at its measured touch-downs (rad):");
  for (double x : td_lead) std::printf(" %+.3f", x);
  std::printf("\n");
  // Locked: the estimator follows the measured touch-downs, so its phase leads the WCPG's by
  // what the feet lead their nominal touch-down (LF lands at WCPG phase −ℓ: error +ℓ), steadily.
  double lead = 0;
  int n_lead = 0;
  for (double x : td_lead) lead -= x, ++n_lead;  // touch-downs before t_lock included: all small
  lead /= std::max(1, n_lead);
  const double mean_signed = sum_signed / n;
  std::printf("  [phase] mean signed error %.4f rad, mean touch-down lead %.4f rad\n", mean_signed, lead);
  EXPECT_LT(mean, 0.1);
  EXPECT_NEAR(mean_signed, lead, 0.05);
  EXPECT_LT(rms - std::abs(mean_signed), 0.05);  // and steady about it
  EXPECT_NEAR(s.phase_error_rms, rms, 1e-9);
  EXPECT_NEAR(s.frequency, policy.wcpg.f, 0.05 * policy.wcpg.f);
}

// ------------------------------------------------------------------------------------------
// 4. A 3 s trot at 1 m/s.

TEST(Trot, AThreeSecondTrotAtOneMetrePerSecondDoesNotFallMovesForwardAndStaysWithinLimits) {
  const ModelPtr& model = Hyq();
  const TrotPolicy policy = DefaultTrotPolicy(*model, HyqLegs(), 1.0);
  TrotRunOptions opt;
  opt.duration = 3.0;
  double max_roll = 0, max_pitch = 0, max_lim = 0, max_tau = 0, x2 = 0, x3 = 0;
  long sat = 0, ticks = 0;
  const TrotSummary s = RunTrot(model, PlantParams{}, policy, TrotParams{}, opt,
                                [&](const Plant& plant, const TrotController&) {
                                  const Rpy r = plant.BaseRpy();
                                  max_roll = std::max(max_roll, std::abs(r.roll));
                                  max_pitch = std::max(max_pitch, std::abs(r.pitch));
                                  const Vector q = plant.JointPositions();
                                  for (int j = 0; j < plant.NumJoints(); ++j) {
                                    const BodySpec& b = plant.JointSpec(j);
                                    max_lim = std::max(max_lim, std::abs(2 * q[j] - b.lower - b.upper) / (b.upper - b.lower));
                                    const double t = std::abs(plant.AppliedTorques()[j]);
                                    max_tau = std::max(max_tau, t);
                                    sat += t >= b.effort - 1e-9;
                                  }
                                  ++ticks;
                                  const double x = plant.BasePose().p()[0];
                                  if (std::abs(plant.Time() - 2.0) < 1e-7) x2 = x;
                                  x3 = x;
                                });
  const double v_obs = x3 - x2;  // over [2, 3] s
  std::printf("  [trot] fell = %d  mean_speed = %.4f m/s (observer %.4f)  max roll = %.4f  max pitch = %.4f rad\n"
              "         joint_limit_fraction = %.4f (observer %.4f)  max torque HAA/HFE/KFE = %.1f/%.1f/%.1f Nm  "
              "saturated joint-ticks = %.3f%%  rtf = %.1f\n",
              int(s.fell), s.mean_speed, v_obs, s.max_roll, s.max_pitch, s.joint_limit_fraction, max_lim,
              s.max_torque[0], s.max_torque[1], s.max_torque[2], 100.0 * sat / (12.0 * ticks), s.rtf);
  ASSERT_FALSE(s.fell) << "fell at " << s.fall_time << " s: " << s.message;
  EXPECT_NEAR(s.sim_time, 3.0, 1e-9);
  EXPECT_GT(s.mean_speed, 0.5);
  EXPECT_GT(v_obs, 0.5);
  EXPECT_LT(max_roll, 0.2);
  EXPECT_LT(max_pitch, 0.2);
  EXPECT_DOUBLE_EQ(s.max_roll, max_roll);
  EXPECT_DOUBLE_EQ(s.max_pitch, max_pitch);
  EXPECT_LE(max_lim, 1.0);
  EXPECT_LE(s.joint_limit_fraction, 1.0);
  for (int g = 0; g < 3; ++g) EXPECT_LE(s.max_torque[g], 150.0) << JointGroupName(g);
  EXPECT_LE(max_tau, 150.0);
}

// The speed loop (TrotParams::speed_loop): an integral on the speed error leaves no steady
// shortfall, whatever the stride loses per step; without it the RCF default runs slow (the
// proportional term alone needs a standing error to push).  Its force, replayed here from the
// base velocity the plant reports at every tick (k ∫ (v_cmd − v) dt, clamped at the cap), is the
// controller's, stays within the cap and on average pushes forward; with a zero cap
// the run is bit for bit the run without the loop.
TEST(Trot, TheSpeedLoopLeavesNoSteadyShortfallAndItsForceIsTheCappedIntegral) {
  const ModelPtr& model = Hyq();
  const TrotPolicy policy = DefaultTrotPolicy(*model, HyqLegs(), 1.0);
  TrotRunOptions opt;
  opt.duration = 6.0;
  opt.settle_time = 3.0;
  TrotParams on;
  on.speed_loop = true;
  ASSERT_GT(on.speed_loop_time, 0);
  const double dt = PlantParams{}.sim.control_period;
  const double k = model->TotalMass() / kHyqMass * on.kd_speed / on.speed_loop_time;  // N/m
  const double cap = on.speed_loop_limit * model->TotalMass() * PlantParams{}.sim.gravity;  // N
  // The controller's tick k sees the state after step k − 1 (the settled start, at rest, for k = 0).
  double integral = 0, v_prev = 0, t = 0, max_diff = 0, max_force = 0, sum_force = 0;
  long n = 0;
  const TrotSummary s = RunTrot(model, PlantParams{}, policy, on, opt, [&](const Plant& plant, const TrotController& c) {
    const double v_cmd = policy.wcpg.V * std::min(1.0, t / on.speed_ramp);
    integral = std::clamp(integral + dt * (v_cmd - v_prev), -cap / k, cap / k);
    const double f = c.Diagnostics().speed_loop_force;
    max_diff = std::max(max_diff, std::abs(f - k * integral));
    max_force = std::max(max_force, std::abs(f));
    if (t >= opt.settle_time) sum_force += f, ++n;
    const Rotation R_GH(plant.BaseRpy().yaw, SimTK::ZAxis);
    v_prev = (~R_GH * plant.BaseVelocity()[1])[0];
    t += dt;
  });
  TrotParams off = on;
  off.speed_loop = false;
  const TrotSummary p = RunTrot(model, PlantParams{}, policy, off, opt);
  TrotParams zero_cap = on;
  zero_cap.speed_loop_limit = 0;
  const TrotSummary z = RunTrot(model, PlantParams{}, policy, zero_cap, opt);
  // The loop holds the task's speed (TrotRunOptions::target_speed), not the policy's V.
  TrotRunOptions slower = opt;
  slower.target_speed = 0.9 * policy.wcpg.V;
  const TrotSummary c = RunTrot(model, PlantParams{}, policy, on, slower);
  std::printf("  [speed loop] mean speed over [3, 6] s: %.4f m/s with the loop, %.4f without (command %.2f), "
              "%.4f commanded %.2f with V = %.2f; loop force mean %.1f N, max %.1f N (cap %.1f N), "
              "|f - replayed| <= %.2g N\n",
              s.mean_speed, p.mean_speed, policy.wcpg.V, c.mean_speed, slower.target_speed, policy.wcpg.V,
              sum_force / n, max_force, cap, max_diff);
  ASSERT_FALSE(c.fell);
  EXPECT_NEAR(c.mean_speed, slower.target_speed, 0.02 * slower.target_speed);
  ASSERT_FALSE(s.fell);
  ASSERT_FALSE(p.fell);
  EXPECT_NEAR(s.mean_speed, policy.wcpg.V, 0.02 * policy.wcpg.V);  // integral action: no steady error
  EXPECT_LT(p.mean_speed, 0.93 * policy.wcpg.V);  // the proportional term alone leaves a shortfall
  // The first tick sees the settled start's residual velocity (mm/s), which the observer cannot:
  // dt × 1 mm/s × k ≈ 6e-4 N.
  EXPECT_LT(max_diff, 1e-3);
  EXPECT_LE(max_force, cap * (1 + 1e-12));
  EXPECT_GT(sum_force / n, 0);  // the stride loses forward momentum; the loop makes it up
  EXPECT_EQ(z.mean_speed, p.mean_speed);
  EXPECT_EQ(z.energy, p.energy);
}

// ------------------------------------------------------------------------------------------
// 5. Policy JSON round trip.

TEST(Trot, APolicyJsonRoundTripGivesABitIdenticalRunSummary) {
  const ModelPtr& model = Hyq();
  // A policy whose numbers do not print short: every weight and WCPG value nudged off round.
  TrotPolicy p = DefaultTrotPolicy(*model, HyqLegs(), 1.0);
  p.wcpg.H *= 1 + 1.0 / 3e3;
  p.wcpg.f *= 1 - 1.0 / 7e3;
  p.wcpg.L = p.wcpg.V * p.wcpg.d / p.wcpg.f;
  for (int g = 0; g < kNumJointGroups; ++g) {
    std::vector<double> kp = p.gains.kp[g].weights(), kd = p.gains.kd[g].weights();
    for (size_t i = 0; i < kp.size(); ++i) {
      kp[i] *= 1 + std::sin(1.0 + i + g) / 97;
      kd[i] *= 1 + std::cos(2.0 + i + g) / 89;
    }
    p.gains.kp[g].set_weights(kp);
    p.gains.kd[g].set_weights(kd);
  }
  p.gains.kp_roll *= M_PI / 3;
  p.gains.kd_pitch *= std::sqrt(1.1);

  const std::string path = TempPath("policy.json");
  p.Save(path);
  // Loaded over different defaults: every value must come from the file.
  const TrotPolicy q = TrotPolicy::Load(path, DefaultTrotPolicy(*model, HyqLegs(), 0.5, 10));
  EXPECT_EQ(q.ToJsonValue(), p.ToJsonValue());
  EXPECT_EQ(q.gains.Flatten(), p.gains.Flatten());
  EXPECT_TRUE(SameBits(q.wcpg.H, p.wcpg.H) && SameBits(q.wcpg.f, p.wcpg.f) && SameBits(q.wcpg.L, p.wcpg.L));
  std::remove(path.c_str());

  TrotRunOptions opt;
  opt.duration = 1.0;
  opt.settle_time = 0.5;
  const TrotSummary a = RunTrot(model, PlantParams{}, p, TrotParams{}, opt);
  const TrotSummary b = RunTrot(model, PlantParams{}, q, TrotParams{}, opt);
  // The comparison sees a change of one part in 1e9 of H: it is not trivially equal.
  TrotPolicy r = p;
  r.wcpg.H *= 1 + 1e-9;
  const TrotSummary c = RunTrot(model, PlantParams{}, r, TrotParams{}, opt);
  std::printf("  [json] mean_speed original = %.17g  loaded = %.17g  H*(1+1e-9) = %.17g\n", a.mean_speed,
              b.mean_speed, c.mean_speed);
  ASSERT_FALSE(a.fell);
  EXPECT_GT(std::abs(a.mean_speed), 0.05);
  EXPECT_TRUE(SameBits(a.mean_speed, b.mean_speed));
  EXPECT_TRUE(SameBits(a.energy, b.energy));
  EXPECT_FALSE(SameBits(a.mean_speed, c.mean_speed));
}

// ------------------------------------------------------------------------------------------
// 6. Bad input.

std::string LoadErrorOf(const std::string& path, const std::string& name);
std::string LoadError(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  WriteText(path, text);
  return LoadErrorOf(path, name);
}
std::string LoadErrorOf(const std::string& path, const std::string& name) {
  static const TrotPolicy defaults;
  std::string what;
  try {
    const TrotPolicy p = TrotPolicy::Load(path, defaults);
    ADD_FAILURE() << name << " loaded, H = " << p.wcpg.H;
  } catch (const Error& e) {
    what = e.what();
  }
  std::remove(path.c_str());
  std::printf("  [bad] %s -> %s\n", name.c_str(), what.c_str());
  EXPECT_NE(what.find(path), std::string::npos) << "error does not name the file: " << what;
  return what;
}

TEST(Trot, LoadingAPolicyWithAnUnknownKeyOrABadStepHeightIsAnErrorNamingTheField) {
  EXPECT_NE(LoadError("top.json", R"({"wcpg": {"H": 0.1}, "gainz": {}})").find("'gainz'"), std::string::npos);
  EXPECT_NE(LoadError("wkey.json", R"({"wcpg": {"Hh": 0.1}})").find("wcpg.Hh"), std::string::npos);
  EXPECT_NE(LoadError("gkey.json", R"({"gains": {"kp_roll": 1, "kp_knee": 2}})").find("gains.kp_knee"),
            std::string::npos);
  const std::string neg = LoadError("neg.json", R"({"wcpg": {"H": -0.05}})");
  EXPECT_NE(neg.find("'wcpg'"), std::string::npos) << neg;
  EXPECT_NE(neg.find("H must be > 0"), std::string::npos) << neg;
  const std::string zero = LoadError("zero.json", R"({"wcpg": {"H": 0}})");
  EXPECT_NE(zero.find("H must be > 0"), std::string::npos) << zero;
  // JSON has no NaN: a NaN saved by a policy is written as null, which must not load.
  TrotPolicy nan_policy = DefaultTrotPolicy(*Hyq(), HyqLegs(), 1.0);
  nan_policy.wcpg.H = std::nan("");
  const std::string path = TempPath("nan_saved.json");
  nan_policy.Save(path);
  const std::string saved = LoadErrorOf(path, "saved NaN H");
  EXPECT_NE(saved.find("wcpg.H"), std::string::npos) << saved;
  // A NaN in a JSON value built in code names the field as well.
  Json j = {{"wcpg", {{"H", std::nan("")}}}};
  TrotPolicy t;
  try {
    t.FromJsonValue(j, "in-memory");
    ADD_FAILURE() << "NaN H accepted";
  } catch (const Error& e) {
    std::printf("  [bad] in-memory NaN H -> %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("wcpg.H"), std::string::npos) << e.what();
  }
  // Not JSON numbers (a bare NaN, an overflowing literal): parse errors naming the file.
  LoadError("nan_literal.json", R"({"wcpg": {"H": NaN}})");
  LoadError("overflow.json", R"({"wcpg": {"H": 1e999}})");
}

TEST(Trot, RunTrotWithANonPositiveDurationThrowsAGaitlabError) {
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), HyqLegs(), 1.0);
  for (double d : {0.0, -1.0, std::nan("")}) {
    TrotRunOptions opt;
    opt.duration = d;
    EXPECT_THROW(RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, opt), Error) << "duration " << d;
  }
}

// ------------------------------------------------------------------------------------------
// 7. Determinism.

void ExpectSameSummary(const TrotSummary& a, const TrotSummary& b) {
  const double fa[] = {a.commanded_speed, a.mean_speed, a.speed_error, a.distance, a.energy, a.cot,
                       a.pitch_roll_var, a.max_roll, a.max_pitch, a.max_torque[0], a.max_torque[1],
                       a.max_torque[2], a.torque_sq, a.joint_limit_fraction, a.joint_limit_cost, a.fall_time,
                       a.phase_error_rms, a.frequency, a.sim_time, a.standing_height};
  const double fb[] = {b.commanded_speed, b.mean_speed, b.speed_error, b.distance, b.energy, b.cot,
                       b.pitch_roll_var, b.max_roll, b.max_pitch, b.max_torque[0], b.max_torque[1],
                       b.max_torque[2], b.torque_sq, b.joint_limit_fraction, b.joint_limit_cost, b.fall_time,
                       b.phase_error_rms, b.frequency, b.sim_time, b.standing_height};
  for (size_t i = 0; i < sizeof fa / sizeof fa[0]; ++i)
    EXPECT_TRUE(SameBits(fa[i], fb[i])) << "field " << i << ": " << fa[i] << " vs " << fb[i];
  EXPECT_EQ(a.fell, b.fell);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
}

TEST(Trot, TwoRunsWithTheSameInputsGiveBitIdenticalSummaries) {
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), HyqLegs(), 1.0);
  TrotRunOptions opt;
  opt.duration = 1.5;
  opt.settle_time = 0.5;
  opt.seed = 5;
  const TrotSummary a = RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, opt);
  const TrotSummary b = RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, opt);
  ExpectSameSummary(a, b);
  // The seed reaches the run: another seed changes the figures.
  opt.seed = 6;
  const TrotSummary c = RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, opt);
  std::printf("  [det] seed 5: mean_speed = %.17g (twice), energy = %.17g;  seed 6: mean_speed = %.17g\n",
              a.mean_speed, a.energy, c.mean_speed);
  EXPECT_FALSE(SameBits(a.mean_speed, c.mean_speed) && SameBits(a.energy, c.energy));
}


// ------------------------------------------------------------------------------------------
// The scaling contract the tests above rely on (gait/trot_policy.h): "For HyQ every factor is
// 1", i.e. the default HyQ policy is the RCF profile itself (H 0.12 m, f 1.9 Hz at 1 m/s).

TEST(Trot, TheDefaultPolicyForHyqIsTheUnscaledRcfProfile) {
  const RobotScale s = ScaleFromHyq(*Hyq(), HyqLegs());
  std::printf("  [scale] HyQ: length %.4f frequency %.4f stiffness %.4f damping %.4f trunk %.4f\n", s.length,
              s.frequency, s.stiffness, s.damping, s.trunk);
  EXPECT_NEAR(s.length, 1, 1e-3);
  EXPECT_NEAR(s.frequency, 1, 1e-3);
  EXPECT_NEAR(s.stiffness, 1, 1e-3);
  EXPECT_NEAR(s.damping, 1, 1e-3);
  EXPECT_NEAR(s.trunk, 1, 1e-3);
  // The RCF running trot of HyQ at 1 m/s (Barasuol et al., "A reactive controller framework for
  // quadrupedal locomotion on challenging terrain", ICRA 2013; its running-trot profile at
  // 1 m/s): step height 0.12 m, step frequency 1.9 Hz, duty factor 0.40.  The step length then
  // follows from the stance relation L = V d / f (the foot moves back at the body speed while on
  // the ground for d / f seconds): 0.4 / 1.9 = 0.2105 m.
  const TrotPolicy p = DefaultTrotPolicy(*Hyq(), HyqLegs(), 1.0);
  EXPECT_NEAR(p.wcpg.H, 0.12, 1e-4);
  EXPECT_NEAR(p.wcpg.f, 1.9, 1e-3);
  EXPECT_NEAR(p.wcpg.d, 0.40, 1e-12);
  EXPECT_NEAR(p.wcpg.V, 1.0, 1e-12);
  EXPECT_NEAR(p.wcpg.EffectiveL(), 1.0 * 0.40 / 1.9, 1e-3 * 0.40 / 1.9);
  EXPECT_NEAR(p.wcpg.StanceSpeed(), 1.0, 1e-3);
}

// A run's summary crosses between MPI ranks whole (Archive in gait/trot_sim.h): after the round
// trip its JSON (SummaryToJson, a separate listing of the fields) is the same to the last digit,
// for a run that trots and for one that falls with a message; so are the fields it leaves out.
TEST(Trot, SummaryBytesRoundTripEveryField) {
  TrotRunOptions o;
  o.duration = 1.5;
  o.settle_time = 0.5;
  TrotSummary runs[2];
  runs[0] = RunTrot(test_util::Hyq(), PlantParams{}, DefaultTrotPolicy(*test_util::Hyq(), Legs(*test_util::Hyq()), 1.0),
                    TrotParams{}, o);
  runs[1] = runs[0];
  runs[1].fell = true, runs[1].fall_time = 0.7, runs[1].status = StepStatus::kDiverged, runs[1].message = "diverged";
  for (const TrotSummary& s : runs) {
    const TrotSummary back = FromBytes<TrotSummary>(ToBytes(s), "summary");
    EXPECT_EQ(SummaryToJson(back).dump(), SummaryToJson(s).dump());
    // and the fields the JSON leaves out
    EXPECT_EQ(back.torque_sq, s.torque_sq);
    EXPECT_EQ(back.joint_limit_cost, s.joint_limit_cost);
    EXPECT_EQ(back.wall_time, s.wall_time);
    EXPECT_EQ(back.standing_height, s.standing_height);
    EXPECT_EQ(back.weight, s.weight);
  }
  EXPECT_GT(runs[0].distance, 0.5) << "a real run, not a default summary";
}

}  // namespace
}  // namespace gaitlab
