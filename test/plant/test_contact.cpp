// Foot-ground contact against closed forms (issue 2 §5): Hertz penetration at rest, Hunt-Crossley
// restitution and energy loss in a drop, Coulomb stick and slide on an incline, the free-fall
// parabola with no contact force, and divergence reported as a status.
//
// Expected numbers come from the physics, computed here from the test's own inputs (masses and
// radii written in the inline URDFs, E*, mu, g): never from what the plant printed.
#include <algorithm>
#include <cmath>
#include <memory>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "plant/plant.h"
#include "plant/scenarios.h"
#include "test/plant/sled_run.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using SimTK::Vec3;
using SimTK::Vector;
using test_util::RunSled;
using test_util::SlopeRun;
using test_util::kGravity;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Rest
// ---------------------------------------------------------------------------------------------

// A 2 kg ball of radius 5 cm left on the ground until it is still: the contact force carries
// its weight, and the centre sits at the Hertz depth d = (3 m g / (4 E sqrt(R)))^(2/3), measured
// from the geometry (centre height), not from the contact model's own penetration figure.
TEST(ContactRest, BallSinksToTheHertzDepthAndCarriesItsWeight) {
  const double m = 2.0, R = 0.05;
  const auto model = test_util::Model(test_util::BallUrdf(m, R), "ball");
  for (double E : {1.0e6, 1.0e7}) {
    for (double ground : {0.0, 0.1}) {
      PlantParams p = test_util::PlantParamsUnderTest();
      p.contact.stiffness = E;
      p.ground.height = ground;
      Plant plant(model, p);
      plant.PlaceOnGround(0.0);
      const StepResult r = plant.Run(Vector(0), 2.0);
      ASSERT_TRUE(r.ok()) << r.message;
      const double d_expected = test_util::HertzPenetration(m * kGravity, E, R);
      const double d = R - (plant.FootPosition(0)[2] - ground);
      const double fn = plant.FootContact(0).normal_force;
      std::printf("[measured] ball E=%g ground=%g: d=%.6e m (Hertz %.6e, %+.4f%%), Fn=%.6f N (mg %.6f, %+.4f%%)\n",
                  E, ground, d, d_expected, 100 * (d / d_expected - 1), fn, m * kGravity,
                  100 * (fn / (m * kGravity) - 1));
      EXPECT_NEAR(d, d_expected, 0.01 * d_expected) << "E = " << E << ", ground = " << ground;
      EXPECT_NEAR(fn, m * kGravity, 0.005 * m * kGravity) << "E = " << E << ", ground = " << ground;
      EXPECT_LT(plant.BaseVelocity()[1].norm(), 1e-4);
    }
  }
}

// The `rest` scenario on the same ball reports the same closed-form numbers.
TEST(ContactRest, RestScenarioOnABallReportsHertzDepthAndWeight) {
  const double m = 2.0, R = 0.05;
  const PlantParams p = test_util::PlantParamsUnderTest();
  const RestResult r = RunRest(test_util::Model(test_util::BallUrdf(m, R), "ball"), p, 2.0);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(r.feet.size(), 1u);
  const double d_expected = test_util::HertzPenetration(m * kGravity, p.contact.stiffness, R);
  std::printf("[measured] RunRest ball: d=%.6e m (Hertz %.6e, %+.4f%%), sum Fn=%.6f N (mg %.6f)\n",
              r.feet[0].penetration, d_expected, 100 * (r.feet[0].penetration / d_expected - 1),
              r.total_normal_force, m * kGravity);
  EXPECT_NEAR(r.weight, m * kGravity, 1e-9);
  EXPECT_NEAR(r.total_normal_force, m * kGravity, 0.005 * m * kGravity);
  EXPECT_NEAR(r.feet[0].penetration, d_expected, 0.01 * d_expected);
  EXPECT_TRUE(r.settled);
}

// HyQ standing in its home posture: the four feet together carry the weight (mass summed from
// the URDF text), and each foot sits at the Hertz depth of its own load.
TEST(ContactRest, HyqFeetCarryTheWeightAtTheHertzDepthOfTheirOwnLoad) {
  const PlantParams p = test_util::PlantParamsUnderTest();
  const double weight = test_util::UrdfMassSum(test_util::HyqPath()) * kGravity;
  const RestResult r = RunRest(test_util::Hyq(), p, 2.0);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(r.feet.size(), 4u);
  std::printf("[measured] RunRest HyQ: sum Fn=%.4f N, mg=%.4f N (%+.4f%%), settled=%d\n", r.total_normal_force,
              weight, 100 * (r.total_normal_force / weight - 1), int(r.settled));
  EXPECT_NEAR(r.total_normal_force, weight, 0.005 * weight);
  const double R = 0.02175;  // data/robots/hyq/hyq.urdf foot spheres
  for (const FootLoad& f : r.feet) {
    const double d_expected = test_util::HertzPenetration(f.normal_force, p.contact.stiffness, R);
    std::printf("[measured]   %s: Fn=%.3f N, d=%.6e m (Hertz %.6e, %+.4f%%)\n", f.link.c_str(), f.normal_force,
                f.penetration, d_expected, 100 * (f.penetration / d_expected - 1));
    EXPECT_GT(f.normal_force, 0.2 * weight / 4) << f.link;
    EXPECT_NEAR(f.penetration, d_expected, 0.01 * d_expected) << f.link;
  }
  EXPECT_TRUE(r.settled);
}

// ---------------------------------------------------------------------------------------------
// Drop
// ---------------------------------------------------------------------------------------------

// Hunt-Crossley restitution without gravity during the contact. With a = 1.5 c, the contact
// ODE m x'' = -k x^1.5 (1 + a x') separates as m x' dx' / (1 + a x') = -k x^1.5 dx, whose
// integral over the whole contact (x from 0 back to 0) vanishes:
//     F(v_in) = F(-v_out),  F(y) = y / a - ln(1 + a y) / a^2,
// i.e. with u = a v_in and e = v_out / v_in:  u - ln(1 + u) = -u e - ln(1 - u e).
// Expanding to second order gives e = 1 - (2/3) u = 1 - c v_in: the "1 - c v" rule of thumb.
double HuntCrossleyRestitution(double c, double v_in) {
  const double u = 1.5 * c * v_in;
  const double target = u - std::log1p(u);
  double lo = 0, hi = 1;  // w = u e in (0, 1); -w - ln(1 - w) increases from 0 to infinity
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (lo + hi);
    (-w - std::log1p(-w) < target ? lo : hi) = w;
  }
  return 0.5 * (lo + hi) / u;
}

struct DropRun {
  double restitution = 0;         // sqrt(first apex clearance / drop clearance)
  double max_energy_rise = 0;     // J, largest rise of TotalEnergy between two ticks
  double energy_lost = 0;         // J, first minus last energy
  StepResult status;
};

// Drops the ball from rest with `h0` m of clearance and follows it through the first bounce.
DropRun DropBall(const std::shared_ptr<const RobotModel>& model, const PlantParams& p, double h0, double R,
                 double duration) {
  Plant plant(model, p);
  plant.PlaceOnGround(h0);
  DropRun out;
  const double e0 = plant.TotalEnergy();
  double e_prev = e0, apex = -1;
  bool touched = false, left = false;
  const int ticks = int(std::lround(duration / p.sim.control_period));
  for (int k = 0; k < ticks; ++k) {
    out.status = plant.Step(Vector(0));
    if (!out.status.ok()) return out;
    const double e = plant.TotalEnergy();
    out.max_energy_rise = std::max(out.max_energy_rise, e - e_prev);
    e_prev = e;
    const double clearance = plant.FootPosition(0)[2] - R;
    if (clearance < 0) touched = true;
    if (touched && clearance > 0) left = true;
    if (left) apex = std::max(apex, clearance);
  }
  out.energy_lost = e0 - e_prev;
  out.restitution = apex > 0 ? std::sqrt(apex / h0) : 0;
  return out;
}

// Without gravity (sim.gravity = 0) a ball thrown at the ground at v_in flies at constant
// speed before and after the contact, so e = v_out / v_in is read from the velocity once it
// has left, and the closed form above is exact. "rkm" at accuracy 1e-8 is the reference
// integrator, so that integration error does not blur the comparison.
double ThrownBallRestitution(const std::shared_ptr<const RobotModel>& model, double c, double v_in, double R) {
  PlantParams p = test_util::PlantParamsUnderTest();
  p.contact.dissipation = c;
  p.sim.gravity = 0;
  p.sim.integrator = "rkm";
  p.sim.accuracy = 1e-8;
  Plant plant(model, p);
  plant.PlaceOnGround(0.002);
  plant.SetBaseVelocity(SimTK::SpatialVec(Vec3(0), Vec3(0, 0, -v_in)));
  bool touched = false;
  for (int k = 0; k < 100; ++k) {  // 2 ms of flight, a ~7 ms contact
    if (!plant.Step(Vector(0)).ok()) return -1;
    const double clearance = plant.FootPosition(0)[2] - R;
    if (clearance < 0) touched = true;
    if (touched && clearance > 1e-4) return plant.BaseVelocity()[1][2] / v_in;
  }
  return -1;  // never came back
}

// Thrown at 1 m/s, the ball comes back slower the more dissipative the contact, by exactly the
// Hunt-Crossley closed form (within 1% of the lost fraction 1 - e).
TEST(ContactDrop, RestitutionMatchesTheHuntCrossleyClosedForm) {
  const double R = 0.05, v_in = 1.0;
  const auto model = test_util::Model(test_util::BallUrdf(1.0, R), "ball");
  double previous = 1.0;
  for (double c : {0.2, 0.5, 1.0, 2.0}) {
    const double e = ThrownBallRestitution(model, c, v_in, R);
    const double e_expected = HuntCrossleyRestitution(c, v_in);
    std::printf("[measured] thrown c=%.1f s/m: e=%.6f (Hunt-Crossley %.6f, (1-e) error %+.4f%%; 1-cv %.3f)\n", c, e,
                e_expected, 100 * ((1 - e) / (1 - e_expected) - 1), 1 - c * v_in);
    EXPECT_GT(e, 0.0) << "c = " << c;
    EXPECT_LT(e, previous) << "c = " << c;
    EXPECT_NEAR(1 - e, 1 - e_expected, 0.01 * (1 - e_expected)) << "c = " << c;
    previous = e;
  }
}

// For small c v the lost fraction is (1 - e) = c v (1 - c v + ...): the ratio (1 - e) / (c v)
// tends to 1 and lies within 2 c v of it.
TEST(ContactDrop, RestitutionIsOneMinusCvForSmallCv) {
  const double R = 0.05, v_in = 1.0;
  const auto model = test_util::Model(test_util::BallUrdf(1.0, R), "ball");
  double previous_gap = 1.0;
  for (double c : {0.05, 0.02}) {
    const double e = ThrownBallRestitution(model, c, v_in, R);
    const double alpha = (1 - e) / (c * v_in);
    std::printf("[measured] thrown c=%.2f s/m: e=%.6f, (1-e)/(c v)=%.4f\n", c, e, alpha);
    EXPECT_LT(e, 1.0) << "c = " << c;
    EXPECT_NEAR(alpha, 1.0, 2 * c * v_in) << "c = " << c;
    EXPECT_LT(std::abs(alpha - 1), previous_gap) << "c = " << c;
    previous_gap = std::abs(alpha - 1);
  }
}

// Dropped from rest 5 cm above the ground (impact at sqrt(2 g h) = 0.99 m/s) under gravity,
// the first apex after the bounce is lower than the drop and the lower the more dissipative
// the contact. (Gravity acts during the ~7 ms contact, an impulse m g T ~ 7% of the impact
// momentum, so the gravity-free closed form is not used here.)
TEST(ContactDrop, DroppedBallReboundsLowerAsDissipationGrows) {
  const double m = 1.0, R = 0.05, h0 = 0.05;
  const auto model = test_util::Model(test_util::BallUrdf(m, R), "ball");
  double previous = 1.0;
  for (double c : {0.2, 0.5, 1.0, 2.0}) {
    PlantParams p = test_util::PlantParamsUnderTest();
    p.contact.dissipation = c;
    p.sim.integrator = "rkm";
    p.sim.accuracy = 1e-8;
    const DropRun r = DropBall(model, p, h0, R, 0.25);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    std::printf("[measured] drop c=%.1f s/m: e=%.5f (gravity-free closed form %.5f)\n", c, r.restitution,
                HuntCrossleyRestitution(c, std::sqrt(2 * kGravity * h0)));
    EXPECT_GT(r.restitution, 0.0) << "c = " << c;
    EXPECT_LT(r.restitution, previous) << "c = " << c;
    previous = r.restitution;
  }
}

// The `drop` scenario under the production integrator shows the same ordering.
TEST(ContactDrop, DropScenarioRestitutionIsBelowOneAndFallsWithDissipation) {
  const auto model = test_util::Model(test_util::BallUrdf(1.0, 0.05), "ball");
  double previous = 1.0;
  for (double c : {0.2, 0.5, 1.0, 2.0}) {
    PlantParams p = test_util::PlantParamsUnderTest();
    p.contact.dissipation = c;
    const DropResult r = RunDrop(model, p, 0.05, 0.3);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    ASSERT_FALSE(r.apex_heights.empty()) << "c = " << c;
    std::printf("[measured] RunDrop c=%.1f s/m: restitution %.5f\n", c, r.restitution);
    EXPECT_GT(r.restitution, 0.0) << "c = " << c;
    EXPECT_LT(r.restitution, previous) << "c = " << c;
    previous = r.restitution;
  }
}

// Mechanical energy (kinetic + gravity + Hertz potential) can only fall: the Hunt-Crossley term
// dissipates 1.5 c k d^1.5 d_dot^2 >= 0 and nothing else does work. Checked tick by tick with
// "rkm" at accuracy 1e-9: the default semi-explicit (symplectic) Euler keeps energy bounded but
// lets it oscillate by O(h) from step to step during a contact, so "never increases" would test
// its truncation error, not the physics; an error-controlled integrator keeps the per-tick
// error far below the 1e-6 J tolerance (the ball starts with m g h = 0.49 J).
TEST(ContactDrop, MechanicalEnergyNeverIncreasesThroughBounces) {
  const double m = 1.0, R = 0.05, h0 = 0.05;
  const auto model = test_util::Model(test_util::BallUrdf(m, R), "ball");
  for (double c : {0.0, 0.5, 2.0}) {
    PlantParams p = test_util::PlantParamsUnderTest();
    p.contact.dissipation = c;
    p.sim.integrator = "rkm";
    p.sim.accuracy = 1e-9;
    const DropRun r = DropBall(model, p, h0, R, 0.6);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    std::printf("[measured] energy c=%.1f s/m: largest rise per tick %.3e J, lost %.6f J of %.6f J\n", c,
                r.max_energy_rise, r.energy_lost, m * kGravity * h0);
    EXPECT_LT(r.max_energy_rise, 1e-6) << "c = " << c;
    if (c == 0) {
      EXPECT_NEAR(r.energy_lost, 0, 1e-6);  // elastic: conserved
    } else {
      EXPECT_GT(r.energy_lost, 0.01 * m * kGravity * h0) << "c = " << c;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Slope
// ---------------------------------------------------------------------------------------------

// Below the friction angle (0.8 atan(mu_s) = 36 deg with mu_s = 1) static friction holds the
// sled released at rest: it creeps less than 1 mm in 2 s. (The elastic-anchor friction model
// of contact.h lets a sticking contact deflect by tan(theta) stick_length = 0.73 mm under this
// load; that deflection is part of the creep measured here.)
// Released at rest in static equilibrium below the friction angle, the sled sticks: static
// friction holds the whole load, nothing moves beyond numerical noise.
TEST(ContactSlope, SledReleasedInEquilibriumSticksBelowTheFrictionAngle) {
  const ContactParams c;
  for (double frac : {0.5, 0.8, 0.95}) {
    const double theta = frac * std::atan(c.static_friction);
    const SlopeRun r = RunSled(theta, 2.0, 1.0, /*equilibrium=*/true);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    std::printf("[measured] slope %.2f deg (%.2f atan mu_s), released in equilibrium: creep %.4e m in 2 s\n",
                theta * 180 / kPi, frac, r.creep);
    EXPECT_LT(std::abs(r.creep), 1e-3);
  }
}

// Released in "equilibrium" above the friction angle there is none: the static solution needs
// more than mu_s F_n, and the sled slides with the Coulomb acceleration.
TEST(ContactSlope, SledReleasedAboveTheFrictionAngleSlidesWithCoulombAcceleration) {
  const ContactParams c;
  const double theta = std::atan(c.static_friction) + 5 * kPi / 180;
  const SlopeRun r = RunSled(theta, 1.0, 0.2, /*equilibrium=*/true);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const double expected = 9.81 * (std::sin(theta) - c.dynamic_friction * std::cos(theta));
  EXPECT_NEAR(r.acceleration, expected, 0.03 * expected);
}

// Known limitation, outside the suite: dropped in at zero penetration (anchors unloaded) at
// 0.8 atan(mu_s) the sled moves ~1.4 mm in 2 s while the contact rings; test/adhoc/
// slope_drop_in.cpp measures and explains it. Released in equilibrium it sticks (above).

// Once it has come to rest below the friction angle the sled stays put: over the 2 s after a
// 1 s settle its centre of mass moves less than 0.1 mm. (A regularised Coulomb law, F = mu F_n
// v / v_t below v_t, would creep at ~ v_t tan(theta) / mu = 7 mm/s here.)
TEST(ContactSlope, SettledSledDoesNotCreepBelowTheFrictionAngle) {
  const ContactParams c;
  const double theta = 0.8 * std::atan(c.static_friction);
  PlantParams p = test_util::PlantParamsUnderTest();
  p.ground.slope = theta;
  Plant plant(test_util::Model(test_util::SledUrdf(10.0, 0.15, 0.10, 0.02, theta), "sled"), p);
  plant.PlaceOnGround(0.0);
  const Vec3 down(-std::cos(theta), 0, -std::sin(theta));
  ASSERT_TRUE(plant.Run(Vector(0), 1.0).ok());
  const Vec3 settled = plant.CenterOfMass();
  ASSERT_TRUE(plant.Run(Vector(0), 2.0).ok());
  const double creep = ~(plant.CenterOfMass() - settled) * down;
  std::printf("[measured] slope %.2f deg: creep %.3e m from 1 s to 3 s\n", theta * 180 / kPi, creep);
  EXPECT_LT(std::abs(creep), 1e-4);
}

// Above it (atan(mu_s) + 5 deg = 50 deg) the sled slides down with the inclined-plane
// acceleration g (sin theta - mu_d cos theta) = 2.47 m/s^2 (mu_d = 0.8), within 3%.
TEST(ContactSlope, SledSlidesAboveTheFrictionAngleWithCoulombAcceleration) {
  const ContactParams c;
  const double theta = std::atan(c.static_friction) + 5 * kPi / 180;
  const double a_expected = kGravity * (std::sin(theta) - c.dynamic_friction * std::cos(theta));
  const SlopeRun r = RunSled(theta, 1.0, 0.2);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  std::printf("[measured] slope %.2f deg: a=%.5f m/s^2 (closed form %.5f, %+.3f%%), slid %.4f m\n",
              theta * 180 / kPi, r.acceleration, a_expected, 100 * (r.acceleration / a_expected - 1), r.creep);
  EXPECT_NEAR(r.acceleration, a_expected, 0.03 * a_expected);
  EXPECT_GT(r.creep, 0.5 * 0.5 * a_expected * 0.8 * 0.8);  // well on its way down
}

struct Slide {
  double distance = 0;  // m, of the centre of mass
  double path = 0;      // m, its path length (the integral of |v| over the ticks)
  double final_speed = 0;
};
// The 10 kg sled pressed onto flat ground with `press` N more than its weight, at rest in static
// equilibrium.
std::unique_ptr<Plant> PressedSled(const PlantParams& p, double press) {
  auto plant = std::make_unique<Plant>(test_util::Model(test_util::SledUrdf(10.0, 0.15, 0.10, 0.02, 0.0), "sled"), p);
  plant->SetBaseExternalForce(Vec3(0, 0, -press));
  plant->PlaceOnGround(0.0);
  SettleAtStaticEquilibrium(*plant);
  return plant;
}

Slide SledSlide(const PlantParams& p, double v0, double press, double duration) {
  const std::unique_ptr<Plant> sled = PressedSled(p, press);
  Plant& plant = *sled;
  const Vec3 start = plant.CenterOfMass();
  plant.SetBaseVelocity(SimTK::SpatialVec(Vec3(0), Vec3(v0, 0, 0)));
  Slide out;
  const int ticks = int(std::lround(duration / p.sim.control_period));
  for (int k = 0; k < ticks; ++k) {
    EXPECT_TRUE(plant.Step(Vector(0)).ok());
    out.path += std::abs(plant.BaseVelocity()[1][0]) * p.sim.control_period;
  }
  out.distance = plant.CenterOfMass()[0] - start[0];
  out.final_speed = std::abs(plant.BaseVelocity()[1][0]);
  return out;
}

// A 10 kg sled pressed onto flat ground with 2000 N more than its weight, released in static
// equilibrium and launched at v0 = 1 m/s, decelerates at mu F_n / m = 168 m/s^2: it stops after
// between v0^2 / (2 a_s) (static friction all the way, 2.4 mm) and v0^2 / (2 a_d) = 3.0 mm plus the
// anchor springs' stretch in each direction (2 mu_s stick_length = 2 mm). Its slip crosses the
// anchor's transition speed (1 cm/s) in 0.06 ms, far less than a tick: an error-controlled
// integrator that moves the anchors only at the ends of each 1 ms tick misses that window and the
// contact slides back and forth for good; with sim.anchor_updates = kReferenceAnchorUpdates per
// tick it sticks, as the fixed-step plant (anchors updated every step) does.
TEST(ContactSlide, APressedSledStopsAndSticksWhenTheAnchorsKeepUpWithItsSlip) {
  const ContactParams c;
  const double v0 = 1.0, press = 2000.0, g = kGravity + press / 10.0;
  const double shortest = v0 * v0 / (2 * c.static_friction * g);
  const double longest = v0 * v0 / (2 * c.dynamic_friction * g) + 2 * c.static_friction * c.stick_length;
  PlantParams rk3 = test_util::PlantParamsUnderTest();
  rk3.sim.integrator = "rk3";
  rk3.sim.step = 0.5e-3;
  rk3.contact.stick_on_reversal = false;  // on by default
  const Slide lagging = SledSlide(rk3, v0, press, 0.3);
  rk3.sim.anchor_updates = kReferenceAnchorUpdates;
  const Slide kept_up = SledSlide(rk3, v0, press, 0.3);
  const Slide fixed_step = SledSlide(test_util::PlantParamsUnderTest(), v0, press, 0.3);
  // Once per tick again, but the reversal between two updates counts as the slip passing below
  // the transition speed (contact.stick_on_reversal).
  rk3.sim.anchor_updates = 1;
  rk3.contact.stick_on_reversal = true;
  const Slide reversal = SledSlide(rk3, v0, press, 0.3);
  const char* names[] = {"rk3, anchors once per tick", "rk3, anchors 20 per tick", "fixed-step plant",
                         "rk3, once per tick, stick on reversal"};
  int i = 0;
  for (const Slide* r : {&lagging, &kept_up, &fixed_step, &reversal})
    std::printf("[measured] %s: stopped after %.3f mm (path %.3f mm), speed at 0.3 s %.1e m/s\n", names[i++],
                1e3 * r->distance, 1e3 * r->path, r->final_speed);
  EXPECT_GT(lagging.final_speed, 1e-3);  // why the reference needs the option
  for (const Slide* r : {&kept_up, &fixed_step, &reversal}) {
    EXPECT_LT(r->final_speed, 1e-6);
    EXPECT_GT(r->distance, shortest);
    EXPECT_LT(r->distance, longest);
  }
}

// sim.sliding_substeps: the implicit 1 ms plant (the default) takes that many steps in a tick
// that starts with an anchor sliding and one otherwise (touch-down ticks are not split here). The
// pressed sled of the test above slides for its first ~6 ms (v0 / 168 m/s^2) and then sticks, with
// contact.stick_on_reversal and without it: the sub-steps' kicks follow the step-size changes
// (plant.cpp, StepOwn), and a kick of the full step after each change once made this sled slide
// back and forth for good without the rule. Stuck, the sled rings on its
// anchor springs as the physics says: k_t = F_n / stick_length over a quarter of its mass per
// foot, damping ratio c_t / (2 sqrt(k_t m)) = 0.23, so its speed decays as exp(-105 t / s) and
// is below 1e-6 m/s only after ~0.15 s; 300 ticks leave it well below.
struct SplitTicks {
  int split = 0, single = 0, last_split = -1;
  double final_speed = 0;
};
SplitTicks SledTicks(const PlantParams& p, int ticks) {
  const std::unique_ptr<Plant> sled = PressedSled(p, 2000.0);
  Plant& plant = *sled;
  plant.SetBaseVelocity(SimTK::SpatialVec(Vec3(0), Vec3(1.0, 0, 0)));
  const int n = p.sim.sliding_substeps;
  SplitTicks out;
  for (int k = 0; k < ticks; ++k) {
    const long before = plant.NumSteps();
    EXPECT_TRUE(plant.Step(Vector(0)).ok());
    const long steps = plant.NumSteps() - before;
    EXPECT_TRUE(steps == 1 || steps == n) << "tick " << k << ": " << steps << " steps";
    if (steps == n && n > 1) {
      ++out.split;
      out.last_split = k;
    } else {
      ++out.single;
    }
  }
  out.final_speed = std::abs(plant.BaseVelocity()[1][0]);
  return out;
}

TEST(ContactSlide, TicksThatStartSlidingAreSplitIntoTheSlidingSubsteps) {
  PlantParams p;
  ASSERT_TRUE(p.sim.implicit_contact && p.sim.IsFixedStep());
  p.sim.touchdown_substeps = 1;
  p.sim.sliding_substeps = 3;
  p.contact.stick_on_reversal = true;
  const int ticks = 300;
  const SplitTicks r = SledTicks(p, ticks);
  std::printf("[measured] stick on reversal: %d ticks split in 3 (the last at tick %d), %d single; speed %.1e m/s\n",
              r.split, r.last_split, r.single, r.final_speed);
  EXPECT_GE(r.split, 2);        // launched sliding: split from the tick after the first update
  EXPECT_LE(r.last_split, 20);  // stopped within the Coulomb time (6 ms) and a few ticks of ringing
  EXPECT_LT(r.final_speed, 1e-6);
  p.contact.stick_on_reversal = false;
  const SplitTicks without = SledTicks(p, ticks);
  std::printf("[measured] without: %d ticks split (the last at tick %d), speed %.1e m/s\n", without.split,
              without.last_split, without.final_speed);
  EXPECT_GE(without.split, 2);
  EXPECT_LE(without.last_split, 20);
  EXPECT_LT(without.final_speed, 1e-6);
  p.sim.sliding_substeps = 1;  // and by default every tick is one step
  const SplitTicks plain = SledTicks(p, ticks);
  EXPECT_EQ(plain.single, ticks);
}

// The `slope` scenario on the same sled reports the sticking regime ...
// RunSlope releases the sample in static equilibrium (SettleAtStaticEquilibrium).
TEST(ContactSlope, SlopeScenarioReportsStickingBelowTheFrictionAngle) {
  const ContactParams c;
  PlantParams p = test_util::PlantParamsUnderTest();
  p.ground.slope = 0.8 * std::atan(c.static_friction);
  const SlopeResult r =
      RunSlope(test_util::Model(test_util::SledUrdf(10.0, 0.15, 0.10, 0.02, 0.0), "sled"), p, 2.0);  // RunSlope tilts it
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  std::printf("[measured] RunSlope %.2f deg: slide %.4e m, a %.4e m/s^2\n", r.angle * 180 / kPi, r.slide_distance,
              r.mean_acceleration);
  EXPECT_LT(std::abs(r.slide_distance), 1e-3);
}

// ... and the Coulomb sliding regime.
TEST(ContactSlope, SlopeScenarioReportsCoulombSlidingAboveTheFrictionAngle) {
  const ContactParams c;
  PlantParams p = test_util::PlantParamsUnderTest();
  p.ground.slope = std::atan(c.static_friction) + 5 * kPi / 180;
  const double a_expected = kGravity * (std::sin(p.ground.slope) - c.dynamic_friction * std::cos(p.ground.slope));
  const SlopeResult r =
      RunSlope(test_util::Model(test_util::SledUrdf(10.0, 0.15, 0.10, 0.02, 0.0), "sled"), p, 1.0);  // RunSlope tilts it
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  std::printf("[measured] RunSlope %.2f deg: a %.5f m/s^2 (closed form %.5f, %+.3f%%)\n", r.angle * 180 / kPi,
              r.mean_acceleration, a_expected, 100 * (r.mean_acceleration / a_expected - 1));
  EXPECT_NEAR(r.mean_acceleration, a_expected, 0.03 * a_expected);
  EXPECT_GT(r.slide_distance, 0.5 * a_expected * 0.8 * 0.8 * 0.5);
}

// ---------------------------------------------------------------------------------------------
// Free fall
// ---------------------------------------------------------------------------------------------

// Above the ground nothing but gravity acts: no contact force, and the height follows
// z0 - g t^2 / 2. Checked with "rkm", a 4th-order method that integrates a constant
// acceleration exactly (only rounding remains). The default fixed-step semi-explicit Euler
// (u += h g, then z += h u) lands below the parabola by g h t / 2 instead: see the next test.
TEST(ContactFreeFall, BallFollowsTheParabolaWithNoContactForce) {
  const double R = 0.05, h0 = 1.0;
  PlantParams p = test_util::PlantParamsUnderTest();
  p.sim.integrator = "rkm";
  Plant plant(test_util::Model(test_util::BallUrdf(1.0, R), "ball"), p);
  plant.PlaceOnGround(h0);
  const double z0 = plant.FootPosition(0)[2];
  double worst = 0;
  for (int k = 0; k < 400; ++k) {  // 0.4 s: falls 0.78 m of its 1 m clearance
    ASSERT_TRUE(plant.Step(Vector(0)).ok());
    const double t = plant.Time();
    const ContactSample c = plant.FootContact(0);
    ASSERT_FALSE(c.in_contact) << "t = " << t;
    ASSERT_EQ(c.normal_force, 0.0) << "t = " << t;
    ASSERT_EQ(c.force_G.norm(), 0.0) << "t = " << t;
    worst = std::max(worst, std::abs(plant.FootPosition(0)[2] - (z0 - 0.5 * kGravity * t * t)));
  }
  std::printf("[measured] free fall rkm: largest |z - parabola| %.3e m over 0.4 s\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// The production integrator's known O(h) bias, worked by hand: after n steps of size h,
// u_n = -g n h and z_n = z0 - g h^2 n (n + 1) / 2 = z0 - g t^2 / 2 - g h t / 2.
TEST(ContactFreeFall, DefaultEulerLagsTheParabolaByHalfGHT) {
  const double R = 0.05;
  const PlantParams p = test_util::PlantParamsUnderTest();
  Plant plant(test_util::Model(test_util::BallUrdf(1.0, R), "ball"), p);
  plant.PlaceOnGround(1.0);
  const double z0 = plant.FootPosition(0)[2], h = p.sim.step;
  ASSERT_TRUE(plant.Run(Vector(0), 0.4).ok());
  const double t = plant.Time();
  const double z = plant.FootPosition(0)[2];
  std::printf("[measured] free fall default Euler: z - parabola = %.6e m (expected -g h t/2 = %.6e)\n",
              z - (z0 - 0.5 * kGravity * t * t), -0.5 * kGravity * h * t);
  EXPECT_NEAR(z, z0 - 0.5 * kGravity * t * t - 0.5 * kGravity * h * t, 1e-9);
}

// HyQ dropped from its home posture, joints unactuated: uniform gravity needs no internal
// forces, so its centre of mass falls on the parabola and no foot feels the ground.
TEST(ContactFreeFall, HyqCentreOfMassFollowsTheParabolaWithNoFootForce) {
  PlantParams p = test_util::PlantParamsUnderTest();
  p.sim.integrator = "rkm";
  Plant plant(test_util::Hyq(), p);
  StandOnGround(plant, 0.5);
  const double z0 = plant.CenterOfMass()[2];
  double worst = 0;
  for (int k = 0; k < 250; ++k) {  // 0.25 s: falls 0.31 m of its 0.5 m clearance
    ASSERT_TRUE(plant.Step(Vector(plant.NumJoints(), 0.0)).ok());
    const double t = plant.Time();
    for (int f = 0; f < plant.NumFeet(); ++f) {
      const ContactSample c = plant.FootContact(f);
      ASSERT_FALSE(c.in_contact) << "foot " << f << ", t = " << t;
      ASSERT_EQ(c.force_G.norm(), 0.0) << "foot " << f << ", t = " << t;
    }
    worst = std::max(worst, std::abs(plant.CenterOfMass()[2] - (z0 - 0.5 * kGravity * t * t)));
  }
  std::printf("[measured] free fall HyQ rkm: largest |z_com - parabola| %.3e m over 0.25 s\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Divergence is a status
// ---------------------------------------------------------------------------------------------

// An absurd ground (E* = 1e12 Pa, a million times too stiff for a 0.5 ms explicit step) makes
// the integration blow up; the plant says so in its step result instead of throwing or
// crashing. (On the explicit step: the default implicit contact keeps even this bounded.)
TEST(ContactDivergence, AbsurdlyStiffGroundGivesANonOkStatusNotACrash) {
  PlantParams p;
  p.contact.stiffness = 1e12;
  p.sim.implicit_contact = false;
  p.sim.step = 0.5e-3;
  {
    Plant plant(test_util::Hyq(), p);
    const JointHold hold = StandOnGround(plant, 0.0);
    StepResult r;
    int k = 0;
    EXPECT_NO_THROW({
      for (; k < 1000 && r.ok(); ++k) r = plant.Step(hold.Torques(plant));
    });
    std::printf("[measured] HyQ on E*=1e12: status %s after %d ticks: %s\n", StepStatusName(r.status), k,
                r.message.c_str());
    EXPECT_FALSE(r.ok());
  }
  {
    Plant plant(test_util::Model(test_util::BallUrdf(1.0, 0.05), "ball"), p);
    plant.PlaceOnGround(0.05);
    StepResult r;
    int k = 0;
    EXPECT_NO_THROW({
      for (; k < 1000 && r.ok(); ++k) r = plant.Step(Vector(0));
    });
    std::printf("[measured] ball dropped on E*=1e12: status %s after %d ticks: %s\n", StepStatusName(r.status), k,
                r.message.c_str());
    EXPECT_FALSE(r.ok());
  }
}

}  // namespace
}  // namespace gaitlab
