#include "gait/robot_defaults.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "lib/error.h"
#include "lib/math.h"

namespace gaitlab {

namespace {

// The semi-explicit Euler step's stability measure (header notes) at step h: the larger of the
// normal and tangential contact oscillators' (a + b/2) / 2 (explicit contact) or b / (4 + 2a)
// (implicit damping), and the knee stop's; 1 at the stability bound.
double StabilityCriterion(const RobotMeasures& m, const ContactParams& c, const LimitParams& limits, double radius,
                          double h, bool implicit_contact, bool implicit_stiffness) {
  const double F = m.foot_load;
  const double depth = std::pow(3 * F / (4 * c.stiffness * std::sqrt(radius)), 2.0 / 3.0);
  const double normal_damping = 1.5 * c.dissipation * F;
  const double normal_stiffness = 1.5 * F / depth;
  const double tangential_stiffness = F / c.stick_length;
  const double tangential_damping = tangential_stiffness * c.tangential_time;
  const double ms = m.lightest_segment;
  auto measure = [&](double damping, double stiffness) {
    const double a = h * damping / ms, b = h * h * stiffness / ms;
    // Explicit: stable iff a < 2 and a + b/2 < 2; the damping implicit, the spring explicit:
    // iff b < 4 + 2a; both implicit: always (header notes).
    if (!implicit_contact) return (a + b / 2) / 2;
    return implicit_stiffness ? 0.0 : b / (4 + 2 * a);
  };
  // The knee in its compliant limit stop: the shank's moment about the knee against the stop.
  const double ki = m.lightest_segment * m.shank_length * m.shank_length;
  const double stop = (h * (limits.stop_damping + m.knee_damping) / ki + h * h * limits.stop_stiffness / ki / 2) / 2;
  return std::max({measure(normal_damping, normal_stiffness), measure(tangential_damping, tangential_stiffness), stop});
}

// The mass the distal segment of a leg puts behind its foot: its moment of inertia about the knee
// axis over the squared knee-to-foot distance (the apparent mass for a push across the shank).
double ApparentFootMass(const RobotModel& model, const LegKinematics& leg) {
  const int body = model.JointBodies()[leg.JointIndices()[2]];
  const BodySpec& b = model.bodies[body];
  // The child link's frame is the joint frame, so the knee axis passes through B's origin.
  const SimTK::Vec3 a = SimTK::Vec3(b.axis_J);
  const SimTK::Vec3 r = b.com_B - (~b.com_B * a) * a;
  const double inertia = ~a * (b.inertia_com_B * a) + b.mass * (~r * r);
  const double l = leg.Geometry().shank_length;
  return inertia / (l * l);
}

// The measure a step may reach: a 25% margin below the bound for touch-down load peaks.
constexpr double kStabilityLimit = 0.8;

}  // namespace


double RobotDefaults::SpeedAtFroude(double froude) const {
  return std::sqrt(froude * measures.gravity * measures.hip_height);
}

double RobotDefaults::Froude(double speed) const { return speed * speed / (measures.gravity * measures.hip_height); }

namespace {
// The largest round step (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8 × 10^k) not above x.
double RoundStepDown(double x) {
  static const double kSeries[] = {1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8};
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  double best = decade;
  for (double s : kSeries)
    if (s * decade <= x * (1 + 1e-12)) best = s * decade;
  return best;
}
}  // namespace

std::vector<double> RobotDefaults::TableSpeeds() const {
  const double step = RoundStepDown(SpeedAtFroude(kMaxDefaultFroude) / 8);
  std::vector<double> v;
  for (int i = 1; i <= 8; ++i) v.push_back(std::round(i * step * 1e9) / 1e9);
  return v;
}

std::vector<double> RobotDefaults::EvaluationSpeeds() const {
  const double step = TableSpeeds()[0];
  std::vector<double> v;
  for (double k : {1.6, 3.6, 5.2, 7.2}) v.push_back(std::round(k * step * 1e9) / 1e9);
  return v;
}

RobotDefaults DeriveDefaults(const RobotModel& model, const Legs& legs, const PlantParams& base) {
  RobotDefaults d;
  RobotMeasures& m = d.measures;
  m.mass = model.TotalMass();
  m.gravity = base.sim.gravity;
  const auto start = StartFootPositions(legs);
  double radius = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumLegs; ++i) centroid += start[i] / kNumLegs;
  m.lightest_segment = SimTK::Infinity;
  for (int i = 0; i < kNumLegs; ++i) {
    const LegKinematics& leg = legs.leg(i);
    const LegGeometry& g = leg.Geometry();
    m.leg_height += (g.p_BHaa.z() - start[i].z()) / kNumLegs;
    m.half_width += std::abs(start[i].y() - centroid.y()) / kNumLegs;
    m.half_length += std::abs(start[i].x() - centroid.x()) / kNumLegs;
    m.leg_length += g.max_reach / kNumLegs;
    radius += model.feet[leg.Foot()].radius / kNumLegs;
    m.knee[i] = g.knee;
    const double ms = ApparentFootMass(model, leg);
    if (ms < m.lightest_segment) {
      m.lightest_segment = ms;
      m.shank_length = g.shank_length;
      m.knee_damping = model.bodies[model.JointBodies()[leg.JointIndices()[2]]].damping;
      m.lightest_link = model.bodies[model.JointBodies()[leg.JointIndices()[2]]].link;
    }
  }
  Require(m.leg_height > 0, model.name + ": the feet are not below the hips at the start posture");
  m.hip_height = m.leg_height + radius;
  m.foot_load = m.mass * m.gravity / 2;
  const SimTK::Mat33& I = model.bodies[0].inertia_com_B;
  Eigen::Matrix3d Ie;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ie(r, c) = 0.5 * (I(r, c) + I(c, r));
  m.trunk_inertia = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ie).eigenvalues();
  m.trunk_inertia_z = Ie(2, 2);

  d.scale = ScaleFromHyq(model, legs);
  const double lambda = d.scale.length;
  const double mu = m.mass / kHyqMass;
  const double time = std::sqrt(lambda), rate = 1 / time;
  const double yaw = m.trunk_inertia_z / kRefTrunkInertiaZ;
  auto r3 = RoundSignificant3;

  TrotParams& t = d.trot;
  t.speed_ramp = r3(t.speed_ramp * time);
  t.speed_loop_time = r3(t.speed_loop_time * time);
  t.kp_height = r3(t.kp_height / lambda);
  t.kd_height = r3(t.kd_height * rate);
  t.kd_speed = r3(t.kd_speed * rate);
  t.kp_yaw = r3(t.kp_yaw * yaw / lambda);
  t.kd_yaw = r3(t.kd_yaw * yaw * rate);
  t.wrench_length = r3(t.wrench_length * m.leg_height / kRefLegHeight);
  t.contact_force = r3(t.contact_force * mu);
  PhaseEstimatorParams& e = t.estimator;
  e.f_min = r3(e.f_min * rate);
  e.f_max = r3(e.f_max * rate);
  e.phase_gain = r3(e.phase_gain * rate);
  e.freq_gain = r3(e.freq_gain * rate * rate);
  e.learn_rate = r3(e.learn_rate * rate);
  e.pull_gain = r3(e.pull_gain * rate);
  e.amplitude_time = r3(e.amplitude_time * time);

  PlantParams& p = d.plant;
  p = base;
  // The same Hertz depth relative to the hip height, the same restitution at impact speeds
  // ∝ √(g h), the anchor's deflection ∝ l and its time ∝ √(l/g).
  p.contact.stiffness = base.contact.stiffness * r3(mu * std::sqrt(kRefFootRadius / radius) *
                                                    std::pow(kRefHipHeight / m.hip_height, 1.5));
  p.contact.dissipation = base.contact.dissipation * r3(std::sqrt(kRefHipHeight / m.hip_height));
  p.contact.stick_length = base.contact.stick_length * r3(lambda);
  p.contact.tangential_time = base.contact.tangential_time * r3(time);
  p.limits.stop_stiffness = r3(base.limits.stop_stiffness * mu * lambda);
  p.limits.stop_damping = r3(base.limits.stop_damping * mu * lambda * time);
  // The stable step: halve the default step until the criterion holds (at most 2^-8).
  const bool implicit = p.sim.implicit_contact && p.contact.model == "elastic_anchor" &&
                        FindIntegrator(p.sim.integrator)->kind == IntegratorKind::kSemiExplicitEuler;
  if (p.sim.IsFixedStep()) {
    double h = p.sim.step;
    for (int k = 0; k < 8 && StabilityCriterion(m, p.contact, p.limits, radius, h, implicit,
                                                p.sim.implicit_stiffness) > kStabilityLimit;
         ++k)
      h /= 2;
    p.sim.step = h;
  }
  d.stability = StabilityCriterion(m, p.contact, p.limits, radius, p.sim.step, implicit, p.sim.implicit_stiffness);
  return d;
}

Json RobotDefaults::ToJsonValue() const {
  Json j;
  const RobotMeasures& m = measures;
  j["measures"] = {{"mass", m.mass}, {"gravity", m.gravity}, {"leg_height", m.leg_height},
                   {"hip_height", m.hip_height}, {"half_width", m.half_width}, {"half_length", m.half_length},
                   {"leg_length", m.leg_length},
                   {"trunk_inertia", {m.trunk_inertia[0], m.trunk_inertia[1], m.trunk_inertia[2]}},
                   {"trunk_inertia_z", m.trunk_inertia_z}, {"lightest_segment", m.lightest_segment},
                   {"lightest_link", m.lightest_link}, {"foot_load", m.foot_load}};
  j["scale"] = {{"length", scale.length}, {"frequency", scale.frequency}, {"stiffness", scale.stiffness},
                {"damping", scale.damping}, {"trunk", scale.trunk}};
  TrotParams tp = trot;
  j["trot"] = ToJson(tp);
  PhaseEstimatorParams ep = trot.estimator;
  j["estimator"] = ToJson(ep);
  LimitParams lp = plant.limits;
  j["limits"] = ToJson(lp);
  j["sim_step"] = plant.sim.step;
  j["stability"] = stability;
  j["table_speeds"] = TableSpeeds();
  j["evaluation_speeds"] = EvaluationSpeeds();
  j["froude"] = {{"0.02", SpeedAtFroude(0.02)}, {"0.1", SpeedAtFroude(0.1)}, {"0.3", SpeedAtFroude(0.3)},
                 {"top_of_table", Froude(TableSpeeds().back())}};
  return j;
}

}  // namespace gaitlab
