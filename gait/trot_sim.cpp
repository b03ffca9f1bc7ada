#include "gait/trot_sim.h"

#include <chrono>
#include <cmath>
#include <fstream>

#include "lib/random.h"
#include "plant/scenarios.h"

namespace gaitlab {

using SimTK::Vec3;
using SimTK::Vector;

namespace {
struct Running {  // mean and variance
  double n = 0, sum = 0, sum2 = 0;
  void Add(double x) { n += 1; sum += x; sum2 += x * x; }
  double Var() const { return n > 1 ? std::max(0.0, sum2 / n - (sum / n) * (sum / n)) : 0; }
};
}  // namespace

TrotSummary RunTrot(std::shared_ptr<const RobotModel> model, const PlantParams& plant_params, const TrotPolicy& policy,
                    const TrotParams& trot_params, const TrotRunOptions& opt, const TrotObserver& observer) {
  Require(std::isfinite(opt.duration) && opt.duration > 0, "duration must be > 0 s");
  Plant plant(model, plant_params);
  TrotController ctrl(model, policy, trot_params);
  const Vector start = ctrl.StartPosture(plant);
  const JointHold hold = StandOnGround(plant, 0.0, &start);
  // Let the robot settle on its feet (0.3 s of joint hold) before the trot starts.
  StepResult r;
  for (int k = 0; k < 300 && r.ok(); ++k) r = plant.Step(hold.Torques(plant));
  if (opt.seed != 0) {
    RandomStream rng(opt.seed, 7, 0, 0);
    Vector q = plant.JointPositions();
    for (int j = 0; j < q.size(); ++j) q[j] += opt.start_noise * (2 * rng.Uniform() - 1);
    const SimTK::Transform X = plant.BasePose();
    plant.SetJointPositions(q);
    plant.SetBasePose(X);
  }
  plant.ResetTime();
  ctrl.Reset(plant);

  TrotSummary s;
  s.commanded_speed = policy.wcpg.V;
  s.standing_height = plant.BasePose().p()[2];
  const double dt = plant_params.sim.control_period;
  const int ticks = static_cast<int>(std::llround(opt.duration / dt));
  const double weight = plant.Weight();
  s.weight = weight;
  Running roll, pitch;
  double x_start = 0, phase_err2 = 0;
  int phase_n = 0;
  bool steady = false;
  std::vector<double> mid(plant.NumJoints()), half(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) {
    const BodySpec& b = plant.JointSpec(j);
    mid[j] = std::isfinite(b.lower) ? 0.5 * (b.lower + b.upper) : 0;
    half[j] = std::isfinite(b.lower) ? 0.5 * (b.upper - b.lower) : SimTK::Infinity;
  }
  std::ofstream csv;
  if (!opt.csv_path.empty()) {
    csv.open(opt.csv_path);
    Require(csv.good(), "cannot write '" + opt.csv_path + "'");
    csv << "t,x,y,z,roll,pitch,yaw,vx,vy,vz,wx,wy,wz";
    for (int j = 0; j < plant.NumJoints(); ++j) csv << ",q_" << plant.JointName(j);
    for (int j = 0; j < plant.NumJoints(); ++j) csv << ",qd_" << plant.JointName(j);
    for (int j = 0; j < plant.NumJoints(); ++j) csv << ",tau_" << plant.JointName(j);
    for (int i = 0; i < kNumLegs; ++i) csv << ",fz_" << LegName(i) << ",contact_" << LegName(i);
    for (int i = 0; i < kNumLegs; ++i) csv << ",phase_" << LegName(i);
    csv << ",phase_est\n";
  }
  const Vec3 heading0 = plant.BasePose().R() * Vec3(1, 0, 0);
  const Vec3 fwd = Vec3(heading0[0], heading0[1], 0).normalize();
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = 0; k < ticks; ++k) {
    const double t = plant.Time();
    if (opt.push_time >= 0) {
      const bool on = t >= opt.push_time && t < opt.push_time + opt.push_duration;
      plant.SetBaseExternalForce(on ? opt.push_force : Vec3(0));
    }
    const Vector& tau = ctrl.Compute(plant);
    const StepResult sr = plant.Step(tau);
    if (!sr.ok()) {
      s.status = sr.status;
      s.message = sr.message;
      s.fell = true;
      s.fall_time = plant.Time();
      break;
    }
    if (observer) observer(plant, ctrl);
    const SimTK::Transform X = plant.BasePose();
    const Rpy rpy = plant.BaseRpy();
    const Vector q = plant.JointPositions(), qd = plant.JointVelocities();
    const Vector& ta = plant.AppliedTorques();
    s.max_roll = std::max(s.max_roll, std::abs(rpy.roll));
    for (int i = 0; i < kNumLegs; ++i)
      for (int c = 0; c < 3; ++c)
        s.max_torque[c] = std::max(s.max_torque[c], std::abs(ta[ctrl.LegSet().Joints(i)[c]]));
    s.max_pitch = std::max(s.max_pitch, std::abs(rpy.pitch));
    for (int j = 0; j < plant.NumJoints(); ++j) {
      if (std::isfinite(half[j])) s.joint_limit_fraction = std::max(s.joint_limit_fraction, std::abs(q[j] - mid[j]) / half[j]);
    }
    if (!steady && plant.Time() >= opt.settle_time) {
      steady = true;
      x_start = ~X.p() * fwd;
    }
    if (steady) {
      double p = 0, t2 = 0, jl = 0;
      for (int j = 0; j < plant.NumJoints(); ++j) {
        p += std::abs(ta[j] * qd[j]);
        t2 += ta[j] * ta[j];
        if (std::isfinite(half[j])) {
          const double sigma = 0.05 * 2 * half[j];
          const double dl = std::min(q[j] - (mid[j] - half[j]), (mid[j] + half[j]) - q[j]);
          jl += std::exp(-dl * dl / (2 * sigma * sigma));
        }
      }
      s.energy += p * dt;
      s.torque_sq += t2 * dt;
      s.joint_limit_cost += jl * dt;
      roll.Add(rpy.roll);
      pitch.Add(rpy.pitch);
    }
    if (plant.Time() > trot_params.speed_ramp + 3.0 / std::max(0.1, policy.wcpg.f)) {
      phase_err2 += ctrl.Diagnostics().phase_error * ctrl.Diagnostics().phase_error;
      ++phase_n;
    }
    if (csv.is_open()) {
      const SimTK::SpatialVec V = plant.BaseVelocity();
      csv << plant.Time() << ',' << X.p()[0] << ',' << X.p()[1] << ',' << X.p()[2] << ',' << rpy.roll << ','
          << rpy.pitch << ',' << rpy.yaw << ',' << V[1][0] << ',' << V[1][1] << ',' << V[1][2] << ',' << V[0][0]
          << ',' << V[0][1] << ',' << V[0][2];
      for (int j = 0; j < q.size(); ++j) csv << ',' << q[j];
      for (int j = 0; j < qd.size(); ++j) csv << ',' << qd[j];
      for (int j = 0; j < ta.size(); ++j) csv << ',' << ta[j];
      for (int i = 0; i < kNumLegs; ++i) {
        const ContactSample c = plant.FootContact(ctrl.LegSet().Foot(i));
        csv << ',' << c.normal_force << ',' << int(ctrl.Diagnostics().contact[i]);
      }
      for (int i = 0; i < kNumLegs; ++i) csv << ',' << ctrl.Diagnostics().wcpg_phase[i];
      csv << ',' << ctrl.Diagnostics().gain_phase[0] << '\n';
    }
    // A fall: trunk below half its standing height, or roll/pitch beyond 1 rad.
    if (X.p()[2] < 0.5 * s.standing_height || std::abs(rpy.roll) > 1 || std::abs(rpy.pitch) > 1) {
      s.fell = true;
      s.fall_time = plant.Time();
      break;
    }
  }
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s.sim_time = plant.Time();
  s.rtf = s.wall_time > 0 ? s.sim_time / s.wall_time : 0;
  const double steady_time = plant.Time() - opt.settle_time;
  if (steady && steady_time > 0) {
    s.distance = ~plant.BasePose().p() * fwd - x_start;
    s.mean_speed = s.distance / steady_time;
    s.cot = s.distance > 1e-6 ? s.energy / (weight * s.distance) : SimTK::Infinity;
  }
  s.target_speed = opt.target_speed >= 0 ? opt.target_speed : s.commanded_speed;
  s.speed_error = s.target_speed > 1e-9 ? std::abs(s.mean_speed - s.target_speed) / s.target_speed
                                        : std::abs(s.mean_speed);
  s.pitch_roll_var = roll.Var() + pitch.Var();
  s.phase_error_rms = phase_n ? std::sqrt(phase_err2 / phase_n) : 0;
  s.frequency = ctrl.Diagnostics().frequency;
  return s;
}

Json SummaryToJson(const TrotSummary& s) {
  auto num = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  return {{"commanded_speed", s.commanded_speed},
          {"target_speed", s.target_speed},
          {"mean_speed", s.mean_speed},
          {"speed_error", num(s.speed_error)},
          {"distance", s.distance},
          {"energy", s.energy},
          {"cot", num(s.cot)},
          {"pitch_roll_var", s.pitch_roll_var},
          {"max_roll", s.max_roll},
          {"max_pitch", s.max_pitch},
          {"max_torque", {{"HAA", s.max_torque[0]}, {"HFE", s.max_torque[1]}, {"KFE", s.max_torque[2]}}},
          {"joint_limit_fraction", s.joint_limit_fraction},
          {"fell", s.fell},
          {"fall_time", s.fell ? Json(s.fall_time) : Json(nullptr)},
          {"phase_error_rms", s.phase_error_rms},
          {"frequency", s.frequency},
          {"sim_time", s.sim_time},
          {"rtf", s.rtf},
          {"status", StepStatusName(s.status)},
          {"message", s.message}};
}

}  // namespace gaitlab
