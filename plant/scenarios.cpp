#include "plant/scenarios.h"

#include <algorithm>
#include <cmath>

namespace gaitlab {

using SimTK::Vec3;
using SimTK::Vector;

Vector JointHold::Torques(const Plant& plant) const { return Torques(plant.JointPositions(), plant.JointVelocities()); }

Vector JointHold::Torques(const Vector& q, const Vector& qd) const {
  Vector tau(q.size());
  for (int j = 0; j < q.size(); ++j) tau[j] = tau_ff[j] + kp[j] * (q_ref[j] - q[j]) - kd[j] * qd[j];
  return tau;
}

void ScaledHoldGains(const Plant& plant, double* kp, double* kd) {
  // Mean distance from each foot to the origin of the first moving body on its chain.
  double l = 0;
  int n = 0;
  for (int f = 0; f < plant.NumFeet(); ++f) {
    int b = plant.Model().feet[f].body;
    while (b > 0 && plant.Model().bodies[b].parent > 0) b = plant.Model().bodies[b].parent;
    if (b <= 0) continue;
    const Vec3 p_foot = plant.FootPosition(f);  // realizes Position
    l += (p_foot - plant.Body(b).getBodyOriginLocation(plant.State())).norm();
    ++n;
  }
  if (n == 0) l = 0.5;
  else l /= n;
  *kp = 0.5 * plant.TotalMass() * plant.Params().sim.gravity * l;
  *kd = *kp / 40.0;
}

JointHold StandOnGround(Plant& plant, double clearance, const Vector* posture) {
  Vector q(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) q[j] = posture ? (*posture)[j] : plant.Model().home_pose[j];
  plant.SetJointPositions(q);
  plant.SetJointVelocities(Vector(plant.NumJoints(), 0.0));
  plant.SetBaseVelocity(SimTK::SpatialVec(Vec3(0), Vec3(0)));
  plant.PlaceOnGround(clearance);
  JointHold hold;
  hold.q_ref = q;
  double kp, kd;
  ScaledHoldGains(plant, &kp, &kd);
  hold.kp = Vector(plant.NumJoints(), kp);
  hold.kd = Vector(plant.NumJoints(), kd);
  hold.tau_ff = Vector(plant.NumJoints(), 0.0);
  if (plant.NumJoints() > 0 && plant.NumFeet() > 0)
    hold.tau_ff = SolveStaticStance(plant, std::vector<bool>(plant.NumFeet(), true)).joint_torques;
  return hold;
}

namespace {
double LowestClearance(const Plant& plant) {
  double lowest = SimTK::Infinity;
  for (int f = 0; f < plant.NumFeet(); ++f)
    lowest = std::min(lowest, plant.HeightAboveGround(plant.FootPosition(f)) - plant.Model().feet[f].radius);
  return lowest;
}
int Ticks(const Plant& plant, double duration) {
  return TickCount(duration, plant.Params().sim.control_period, "scenario duration");
}
}  // namespace

void SettleAtStaticEquilibrium(Plant& plant) {
  const int nf = plant.NumFeet();
  const StaticStance st = SolveStaticStance(plant, std::vector<bool>(nf, true));
  // Sink by the mean Hertz depth of the static normal loads (one rigid offset along the normal).
  const ContactParams& c = plant.Params().contact;
  double depth = 0;
  int n = 0;
  const Vec3 normal = plant.GroundNormal(plant.BasePose().p());
  for (int f = 0; f < nf; ++f) {
    const double fn = ~st.foot_forces[f] * normal;
    if (fn <= 0) continue;
    const double k = (4.0 / 3.0) * c.stiffness * std::sqrt(plant.Model().feet[f].radius);
    depth += std::pow(fn / k, 2.0 / 3.0);
    ++n;
  }
  if (n > 0) {
    plant.PlaceOnGround(0.0);
    SimTK::Transform X = plant.BasePose();
    X.updP() -= (depth / n) * normal;
    plant.SetBasePose(X);
  }
  for (int f = 0; f < nf; ++f) plant.PreloadContact(f, st.foot_forces[f]);
}

RestResult RunRest(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration) {
  Plant plant(std::move(model), params);
  const JointHold hold = StandOnGround(plant, 0.0);
  RestResult out;
  out.weight = plant.Weight();
  const int ticks = Ticks(plant, duration);
  double z_half = 0, t_half = 0;
  for (int k = 0; k < ticks; ++k) {
    out.status = plant.Step(hold.Torques(plant));
    if (!out.status.ok()) return out;
    if (k == ticks / 2) {
      z_half = plant.BasePose().p()[2];
      t_half = plant.Time();
    }
  }
  bool sliding = false;
  for (int f = 0; f < plant.NumFeet(); ++f) {
    const ContactSample c = plant.FootContact(f);
    out.feet.push_back({plant.Model().feet[f].link, c.normal_force, std::max(0.0, c.penetration)});
    out.total_normal_force += c.normal_force;
    sliding |= c.in_contact && c.slip_velocity_G.norm() > 1e-3;
  }
  out.base_speed = plant.BaseVelocity()[1].norm();
  out.height_drift = plant.Time() > t_half ? (plant.BasePose().p()[2] - z_half) / (plant.Time() - t_half) : 0;
  out.settled = out.base_speed < 1e-3 && !sliding;
  return out;
}

DropResult RunDrop(std::shared_ptr<const RobotModel> model, const PlantParams& params, double height,
                   double duration) {
  Require(std::isfinite(height) && height > 0 && height <= 100,
          "drop height must be a finite number in (0, 100] m, not " + std::to_string(height));
  Plant plant(std::move(model), params);
  const JointHold hold = StandOnGround(plant, height);
  DropResult out;
  const int ticks = Ticks(plant, duration);
  double prev_h = LowestClearance(plant), prev_dh = 0;
  double energy = plant.TotalEnergy();
  bool touched = false;
  const bool passive = plant.NumJoints() == 0;
  for (int k = 0; k < ticks; ++k) {
    out.status = plant.Step(passive ? Vector(0) : hold.Torques(plant));
    if (!out.status.ok()) return out;
    const double h = LowestClearance(plant);
    const double e = plant.TotalEnergy();
    out.max_energy_increase = std::max(out.max_energy_increase, e - energy);
    energy = e;
    if (h < 0) touched = true;
    const double dh = h - prev_h;
    if (touched && prev_dh > 0 && dh <= 0 && prev_h > 1e-5) out.apex_heights.push_back(prev_h);
    prev_h = h;
    prev_dh = dh;
  }
  if (!out.apex_heights.empty() && height > 0) out.restitution = std::sqrt(out.apex_heights[0] / height);
  return out;
}

SlopeResult RunSlope(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration) {
  Plant plant(std::move(model), params);
  JointHold hold = StandOnGround(plant, 0.0);
  // Tilt the base with the ground (surface rises along +x: rotate by -slope about y), so that
  // all feet touch, then hold that posture against gravity on the slope.
  plant.SetBasePose(SimTK::Transform(SimTK::Rotation(-params.ground.slope, SimTK::YAxis), plant.BasePose().p()));
  plant.PlaceOnGround(0.0);
  if (plant.NumJoints() > 0) hold.tau_ff = SolveStaticStance(plant, std::vector<bool>(plant.NumFeet(), true)).joint_torques;
  SettleAtStaticEquilibrium(plant);
  SlopeResult out;
  out.angle = params.ground.slope;
  const Vec3 down(-std::cos(out.angle), 0, -std::sin(out.angle));
  const Vec3 start = plant.CenterOfMass();
  const int ticks = Ticks(plant, duration);
  // Least-squares slope of v(t) down the slope after 0.1 s.
  double st = 0, sv = 0, stt = 0, stv = 0;
  int n = 0;
  const bool passive = plant.NumJoints() == 0;
  for (int k = 0; k < ticks; ++k) {
    out.status = plant.Step(passive ? Vector(0) : hold.Torques(plant));
    if (!out.status.ok()) return out;
    if (plant.Time() < 0.1) continue;
    const double v = ~plant.BaseVelocity()[1] * down, t = plant.Time();
    st += t; sv += v; stt += t * t; stv += t * v; ++n;
  }
  out.slide_distance = ~(plant.CenterOfMass() - start) * down;
  if (n > 1) out.mean_acceleration = (n * stv - st * sv) / (n * stt - st * st);
  return out;
}

}  // namespace gaitlab
