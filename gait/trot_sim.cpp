#include "gait/trot_sim.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "lib/atomic_file.h"
#include "lib/csv.h"
#include "lib/random.h"
#include "plant/scenarios.h"
#include "lib/json.h"
#include "plant/terrain.h"

namespace gaitlab {

using SimTK::Vec3;
using SimTK::Vector;

namespace {

struct Running {  // mean and variance
  double n = 0, sum = 0, sum2 = 0;
  void Add(double x) { n += 1; sum += x; sum2 += x * x; }
  double Var() const { return n > 1 ? std::max(0.0, sum2 / n - (sum / n) * (sum / n)) : 0; }
};

// The plant's state after a tick, read once and shared by the metrics and the CSV.
struct TickSample {
  SimTK::Transform X;
  Rpy rpy;
  Vector q, qd;
};

// Logging to CSV: one row per control tick, formatted once into a buffer (lib/csv.h), written
// atomically.
class TrotCsv {
 public:
  TrotCsv(const std::string& path, const Plant& plant) : file_(path), rows_(file_.Stream()) {
    for (const char* name : {"t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz"})
      rows_.Add(name);
    for (const char* prefix : {"q_", "qd_", "tau_"})
      for (int j = 0; j < plant.NumJoints(); ++j) rows_.Add(prefix + plant.JointName(j));
    for (int i = 0; i < kNumLegs; ++i) {
      rows_.Add("fz_" + std::string(LegName(i)));
      rows_.Add("contact_" + std::string(LegName(i)));
    }
    for (int i = 0; i < kNumLegs; ++i) rows_.Add("phase_" + std::string(LegName(i)));
    rows_.Add("phase_est");
    rows_.EndRow();
  }
  void Row(const Plant& plant, const TrotController& ctrl, const TickSample& x) {
    const SimTK::SpatialVec V = plant.BaseVelocity();
    for (double v : {plant.Time(), x.X.p()[0], x.X.p()[1], x.X.p()[2], x.rpy.roll, x.rpy.pitch, x.rpy.yaw, V[1][0],
                     V[1][1], V[1][2], V[0][0], V[0][1], V[0][2]})
      rows_.Add(v);
    const int nj = plant.NumJoints();
    for (const Vector* v : {&x.q, &x.qd, &plant.AppliedTorques()}) {
      const double* d = VectorData(*v);
      for (int j = 0; j < nj; ++j) rows_.Add(d[j]);
    }
    for (int i = 0; i < kNumLegs; ++i) {
      rows_.Add(plant.FootContact(ctrl.LegSet().Foot(i)).normal_force);
      rows_.Add(int(ctrl.Diagnostics().contact[i]));
    }
    for (int i = 0; i < kNumLegs; ++i) rows_.Add(ctrl.Diagnostics().wcpg_phase[i]);
    rows_.Add(ctrl.Diagnostics().gain_phase[0]);
    rows_.EndRow();
    file_.Check();
  }
  void Commit() {
    rows_.Flush();
    file_.Commit();
  }

 private:
  AtomicFileWriter file_;
  CsvRows rows_;
};

// Summary metrics: accumulates the figures of TrotSummary tick by tick and finishes them.
class TrotMetrics {
 public:
  TrotMetrics(const Plant& plant, const TrotPolicy& policy, const TrotParams& trot_params, const TrotRunOptions& opt)
      : opt_(opt), dt_(plant.Params().sim.control_period),
        phase_from_(trot_params.speed_ramp + 3.0 / std::max(0.1, policy.wcpg.f)),
        mid_(plant.NumJoints()), half_(plant.NumJoints()) {
    for (int j = 0; j < plant.NumJoints(); ++j) {
      const BodySpec& b = plant.JointSpec(j);
      mid_[j] = std::isfinite(b.lower) ? 0.5 * (b.lower + b.upper) : 0;
      half_[j] = std::isfinite(b.lower) ? 0.5 * (b.upper - b.lower) : SimTK::Infinity;
    }
    const Vec3 heading0 = plant.BasePose().R() * Vec3(1, 0, 0);
    fwd_ = Vec3(heading0[0], heading0[1], 0).normalize();
  }

  void Add(const Plant& plant, const TrotController& ctrl, const TickSample& x, TrotSummary* s) {
    const double* ta = VectorData(plant.AppliedTorques());
    const double* q = VectorData(x.q);
    const double* qd = VectorData(x.qd);
    s->max_roll = std::max(s->max_roll, std::abs(x.rpy.roll));
    for (int i = 0; i < kNumLegs; ++i)
      for (int c = 0; c < 3; ++c)
        s->max_torque[c] = std::max(s->max_torque[c], std::abs(ta[ctrl.LegSet().Joints(i)[c]]));
    s->max_pitch = std::max(s->max_pitch, std::abs(x.rpy.pitch));
    for (int j = 0; j < plant.NumJoints(); ++j) {
      if (std::isfinite(half_[j]))
        s->joint_limit_fraction = std::max(s->joint_limit_fraction, std::abs(q[j] - mid_[j]) / half_[j]);
    }
    if (!steady_ && plant.Time() >= opt_.settle_time) {
      steady_ = true;
      x_start_ = ~x.X.p() * fwd_;
    }
    if (steady_) {
      double p = 0, t2 = 0, jl = 0;
      for (int j = 0; j < plant.NumJoints(); ++j) {
        p += std::abs(ta[j] * qd[j]);
        t2 += ta[j] * ta[j];
        if (std::isfinite(half_[j])) {
          const double sigma = 0.05 * 2 * half_[j];
          const double dl = std::min(q[j] - (mid_[j] - half_[j]), (mid_[j] + half_[j]) - q[j]);
          jl += std::exp(-dl * dl / (2 * sigma * sigma));
        }
      }
      s->energy += p * dt_;
      s->torque_sq += t2 * dt_;
      s->joint_limit_cost += jl * dt_;
      roll_.Add(x.rpy.roll);
      pitch_.Add(x.rpy.pitch);
    }
    if (plant.Time() > phase_from_) {
      phase_err2_ += ctrl.Diagnostics().phase_error * ctrl.Diagnostics().phase_error;
      ++phase_n_;
    }
  }

  void Finish(const Plant& plant, const TrotController& ctrl, TrotSummary* s) const {
    const double steady_time = plant.Time() - opt_.settle_time;
    if (steady_ && steady_time > 0) {
      s->distance = ~plant.BasePose().p() * fwd_ - x_start_;
      s->mean_speed = s->distance / steady_time;
      s->cot = s->distance > 1e-6 ? s->energy / (s->weight * s->distance) : SimTK::Infinity;
    }
    s->target_speed = opt_.target_speed >= 0 ? opt_.target_speed : s->commanded_speed;
    s->speed_error = s->target_speed > 1e-9 ? std::abs(s->mean_speed - s->target_speed) / s->target_speed
                                            : std::abs(s->mean_speed);
    s->pitch_roll_var = roll_.Var() + pitch_.Var();
    s->phase_error_rms = phase_n_ ? std::sqrt(phase_err2_ / phase_n_) : 0;
    s->frequency = ctrl.Diagnostics().frequency;
  }

 private:
  const TrotRunOptions& opt_;
  double dt_, phase_from_;
  std::vector<double> mid_, half_;
  Vec3 fwd_;
  Running roll_, pitch_;
  double x_start_ = 0, phase_err2_ = 0;
  int phase_n_ = 0;
  bool steady_ = false;
};

// The measurement the controller reads on tick k: the exact one (MeasureRobot), with the
// options' sensor noise added, `latency` ticks old (the oldest one kept before that many exist).
class Sensors {
 public:
  Sensors(const TrotRunOptions& o, double control_period)
      : o_(o), delay_(static_cast<int>(std::lround(o.latency / control_period))), ring_(delay_ + 1) {}
  bool Exact() const { return StateExact() && o_.contact_flip == 0; }
  /// Joint and trunk states read exactly and at once (contact flags may still read wrong).
  bool StateExact() const { return o_.joint_noise == 0 && o_.imu_noise == 0 && delay_ == 0; }
  const RobotMeasurement& Read(const Plant& plant, const TrotController& ctrl, double contact_force, long k) {
    RobotMeasurement& m = ring_[k % ring_.size()];
    MeasureRobot(plant, ctrl.LegSet(), contact_force, &m);
    RandomStream r(o_.noise_seed, 0x6e6f6973u /* "nois" */, static_cast<std::uint32_t>(k));
    if (o_.joint_noise > 0)
      for (int j = 0; j < m.q.size(); ++j) {
        m.q[j] += o_.joint_noise * r.Normal();
        m.qd[j] += 10.0 * o_.joint_noise * r.Normal();
      }
    if (o_.imu_noise > 0) {
      m.rpy.roll += o_.imu_noise * r.Normal();
      m.rpy.pitch += o_.imu_noise * r.Normal();
      m.rpy.yaw += o_.imu_noise * r.Normal();
      m.X_GB.updR() = SimTK::Rotation(  // rebuilt from the noisy angles (the ZYX body sequence of BaseRpy)
                                      SimTK::BodyRotationSequence, m.rpy.yaw, SimTK::ZAxis, m.rpy.pitch, SimTK::YAxis,
                                      m.rpy.roll, SimTK::XAxis);
      for (int a = 0; a < 3; ++a) m.V_GB[0][a] += 10.0 * o_.imu_noise * r.Normal();
    }
    if (o_.contact_flip > 0)  // drawn after the other noises, which keep their values
      for (bool& c : m.contact)
        if (r.Uniform() < o_.contact_flip) c = !c;
    return ring_[std::max(0L, k - delay_) % ring_.size()];  // call once per tick, k = 0, 1, ...
  }

 private:
  const TrotRunOptions& o_;
  int delay_;
  std::vector<RobotMeasurement> ring_;
};

// The controller's torques for tick k: it reads the plant itself when the measurement is exact and
// there is no payload; otherwise it reads the measurement, and when the measured state is not the
// true one (noise, latency) or the robot carries a payload, its dynamics model is `known` (the
// nominal robot) set to the measured state, so that its inverse dynamics never see the truth.
const Vector& Control(const Plant& plant, TrotController& ctrl, Sensors& sensors, double contact_force, long k,
                      Plant* known, RobotMeasurement* exact) {
  if (!known && sensors.Exact()) return ctrl.Compute(plant);
  const RobotMeasurement* m = exact;
  if (sensors.Exact()) {
    MeasureRobot(plant, ctrl.LegSet(), contact_force, exact);
  } else {
    m = &sensors.Read(plant, ctrl, contact_force, k);
  }
  if (!known) return ctrl.Compute(*m, plant);
  known->SetBasePose(m->X_GB);
  known->SetBaseVelocity(m->V_GB);
  known->SetJointPositions(m->q);
  known->SetJointVelocities(m->qd);
  return ctrl.Compute(*m, *known);
}

// Counters: what the controller and the plant clamped on this tick.
void CountClamps(const Plant& plant, const TrotController& ctrl, TrotSummary* s) {
  s->ik_unreachable += ctrl.Diagnostics().ik_unreachable;
  s->ik_clamped += ctrl.Diagnostics().ik_clamped;
  s->torque_saturations += plant.SaturatedJoints();
  s->joint_stop_contacts += plant.JointsInStop();
}

}  // namespace

void ValidateRunOptions(const TrotRunOptions& o) {
  Require(std::isfinite(o.duration) && o.duration > 0, "duration must be > 0 s");
  Require(std::isfinite(o.settle_time) && o.settle_time >= 0, "settle_time must be a finite number >= 0 s");
  Require(std::isfinite(o.start_noise) && o.start_noise >= 0, "start_noise must be a finite number >= 0 rad");
  Require(std::isfinite(o.target_speed), "target_speed must be finite");
  Require(std::isfinite(o.push_time), "push_time must be finite");
  Require(std::isfinite(o.joint_noise) && o.joint_noise >= 0, "joint_noise must be a finite number >= 0 rad");
  Require(std::isfinite(o.imu_noise) && o.imu_noise >= 0, "imu_noise must be a finite number >= 0 rad");
  Require(std::isfinite(o.latency) && o.latency >= 0 && o.latency <= 1, "latency must be in [0, 1] s");
  Require(std::isfinite(o.contact_flip) && o.contact_flip >= 0 && o.contact_flip <= 1,
          "contact_flip must be a probability in [0, 1]");
  Require(std::isfinite(o.payload) && o.payload > -1 && o.payload <= 10,
          "payload must be a fraction of the trunk mass in (-1, 10]");
  if (o.push_time >= 0) {
    Require(std::isfinite(o.push_force[0]) && std::isfinite(o.push_force[1]) && std::isfinite(o.push_force[2]),
            "push_force must be finite");
    Require(std::isfinite(o.push_duration) && o.push_duration > 0, "push_duration must be a finite number > 0 s");
  }
}

void SettleForTrot(Plant& plant, TrotController& ctrl, const TrotRunOptions& opt) {
  // Set-up and settle: the robot stands on its start posture under joint hold, then is perturbed.
  const Vector start = ctrl.StartPosture(plant);
  const JointHold hold = StandOnGround(plant, 0.0, &start);
  const int settle_ticks = TickCount(kTrotSettleTime, plant.Params().sim.control_period, "settle");
  StepResult r;
  for (int k = 0; k < settle_ticks && r.ok(); ++k) r = plant.Step(hold.Torques(plant));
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
}

TrotSummary RunTrot(std::shared_ptr<const RobotModel> model, const PlantParams& plant_params, const TrotPolicy& policy,
                    const TrotParams& trot_params, const TrotRunOptions& opt, const TrotObserver& observer) {
  // The control loop: push, controller tick, plant step, then metrics, counters, CSV, fall test.
  ValidateRunOptions(opt);
  Plant plant(opt.payload == 0 ? model : std::make_shared<const RobotModel>(WithTrunkPayload(*model, opt.payload)),
              plant_params);
  const int ticks = TickCount(opt.duration, plant_params.sim.control_period, "duration");
  TrotController ctrl(model, policy, trot_params);
  ctrl.SetSpeedCommand(opt.target_speed);
  Sensors sensors(opt, plant_params.sim.control_period);
  // With a payload, or a state read with noise or latency, the controller's dynamics model is the
  // nominal robot at the measured state (contact-flag errors alone leave the state exact).
  std::unique_ptr<Plant> known;
  if (opt.payload != 0 || !sensors.StateExact()) known = std::make_unique<Plant>(model, plant_params);
  RobotMeasurement exact;
  SettleForTrot(plant, ctrl, opt);

  TrotSummary s;
  s.commanded_speed = policy.wcpg.V;
  {
    const Vec3 p = plant.BasePose().p();
    double dhdx, dhdy;
    s.standing_height = p[2] - plant.Ground().Height(p[0], p[1], &dhdx, &dhdy);
  }
  s.weight = plant.Weight();
  TrotMetrics metrics(plant, policy, trot_params, opt);
  std::unique_ptr<TrotCsv> csv;
  if (!opt.csv_path.empty()) csv = std::make_unique<TrotCsv>(opt.csv_path, plant);
  const auto wall0 = std::chrono::steady_clock::now();
  TickSample x;
  for (int k = 0; k < ticks; ++k) {
    const double t = plant.Time();
    if (opt.push_time >= 0) {
      const bool on = t >= opt.push_time && t < opt.push_time + opt.push_duration;
      plant.SetBaseExternalForce(on ? opt.push_force : Vec3(0));
    }
    const Vector& tau = Control(plant, ctrl, sensors, trot_params.contact_force, k, known.get(), &exact);
    const StepResult sr = plant.Step(tau);
    if (!sr.ok()) {
      s.status = sr.status;
      s.message = sr.message;
      s.fell = true;
      s.fall_time = plant.Time();
      break;
    }
    if (observer) observer(plant, ctrl);
    x.X = plant.BasePose();
    x.rpy = plant.BaseRpy();
    plant.JointPositions(&x.q);
    plant.JointVelocities(&x.qd);
    metrics.Add(plant, ctrl, x, &s);
    CountClamps(plant, ctrl, &s);
    if (csv) csv->Row(plant, ctrl, x);
    if (HasFallen(plant, s.standing_height)) {
      s.fell = true;
      s.fall_time = plant.Time();
      break;
    }
  }
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s.sim_time = plant.Time();
  s.rtf = s.wall_time > 0 ? s.sim_time / s.wall_time : 0;
  metrics.Finish(plant, ctrl, &s);
  if (csv) csv->Commit();
  return s;
}

Json SummaryToJson(const TrotSummary& s) {
  return {{"commanded_speed", s.commanded_speed},
          {"target_speed", s.target_speed},
          {"mean_speed", s.mean_speed},
          {"speed_error", JsonFiniteOrNull(s.speed_error)},
          {"distance", s.distance},
          {"energy", s.energy},
          {"cot", JsonFiniteOrNull(s.cot)},
          {"pitch_roll_var", s.pitch_roll_var},
          {"max_roll", s.max_roll},
          {"max_pitch", s.max_pitch},
          {"max_torque", {{"HAA", s.max_torque[0]}, {"HFE", s.max_torque[1]}, {"KFE", s.max_torque[2]}}},
          {"joint_limit_fraction", s.joint_limit_fraction},
          {"fell", s.fell},
          {"fall_time", s.fell ? Json(s.fall_time) : Json(nullptr)},
          {"phase_error_rms", s.phase_error_rms},
          {"frequency", s.frequency},
          {"ik_unreachable", s.ik_unreachable},
          {"ik_clamped", s.ik_clamped},
          {"torque_saturations", s.torque_saturations},
          {"joint_stop_contacts", s.joint_stop_contacts},
          {"sim_time", s.sim_time},
          {"rtf", s.rtf},
          {"status", StepStatusName(s.status)},
          {"message", s.message}};
}

}  // namespace gaitlab
