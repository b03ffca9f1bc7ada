// One trot run: a plant, a controller and the figures the paper's cost is made of.
// A run is a pure function of (model, parameters, policy, options incl. seed): no global state.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gait/trot_controller.h"
#include "plant/plant.h"

namespace gaitlab {

struct TrotRunOptions {
  double duration = 10.0;        ///< s
  double settle_time = 2.0;      ///< s, figures (speed, CoT, variances) are taken after this
  uint64_t seed = 0;             ///< 0: exact start; else a small random joint perturbation
  double start_noise = 0.01;     ///< rad, amplitude of that perturbation (uniform per joint)
  double push_time = -1;         ///< s, start of a trunk push (< 0: none)
  SimTK::Vec3 push_force{0};     ///< N, in G
  double push_duration = 0;      ///< s
  std::string csv_path;          ///< trajectory CSV (empty: none), written atomically (lib/atomic_file.h)
  double target_speed = -1;      ///< m/s, the task's speed: the speed error is measured against it and the speed loop holds it (< 0: the policy's V)
  // What the controller reads (gait/measurement.h), exact unless set: Gaussian noise drawn per
  // tick from a stream keyed on (noise_seed, tick), and a delay of whole control ticks.
  double joint_noise = 0;        ///< rad, sd on each joint angle; the joint rates get 10/s times it
  double imu_noise = 0;          ///< rad, sd on roll, pitch and yaw; the gyro gets 10/s times it
  double latency = 0;            ///< s, the measurement is this old (rounded to control ticks)
  double contact_flip = 0;       ///< probability that a foot's contact flag reads wrong, per foot and tick
  uint64_t noise_seed = 1;       ///< stream of the sensor noise
  /// Load on the trunk the controller does not know of, as a fraction of the trunk's mass (0.2:
  /// 20% heavier; WithTrunkPayload). The plant carries it; the controller's dynamics model (its
  /// inverse dynamics and Jacobians) is a second plant of the nominal robot set to the measured
  /// state every tick, so the load shows only through what the robot does.
  double payload = 0;
};

/// Figures of one run; names follow the `gaitlab simulate` JSON keys.
struct TrotSummary {
  double commanded_speed = 0;
  double mean_speed = 0;         ///< m/s, forward (heading) speed over the steady part
  double target_speed = 0;       ///< m/s, TrotRunOptions::target_speed, or the policy's V
  double speed_error = 0;        ///< |mean - target| / target (absolute m/s if the target is 0)
  double distance = 0;           ///< m, forward, over the steady part
  double energy = 0;             ///< J, integral of sum |tau qdot| over the steady part
  double cot = 0;                ///< energy / (m g distance)
  double pitch_roll_var = 0;     ///< rad^2, var(pitch) + var(roll) over the steady part
  double max_roll = 0, max_pitch = 0;  ///< rad, whole run
  std::array<double, 3> max_torque{};  ///< Nm, HAA, HFE, KFE (applied), whole run
  double torque_sq = 0;          ///< Nm^2 s, integral of sum tau^2 over the steady part
  double joint_limit_fraction = 0;  ///< max over joints and time of |q - mid| / half range (1 = at a limit)
  double joint_limit_cost = 0;   ///< integral over the steady part of sum_j exp(-(dist to limit)^2 / (2 s^2)), s = 5% range
  bool fell = false;
  double fall_time = -1;         ///< s, -1 if no fall
  double phase_error_rms = 0;    ///< rad, estimator vs WCPG phase, from 3 strides after the start-up ramp
  double frequency = 0;          ///< Hz, estimated stride frequency at the end
  // Counters over the control ticks of the trot (not the settle), MuJoCo-warning style: what
  // the controller and plant clamped. Nonzero values say where the policy asks for the impossible.
  long ik_unreachable = 0;       ///< leg-ticks whose foot target lay outside the leg's workspace
  long ik_clamped = 0;           ///< leg-ticks whose IK angles were clamped into the URDF limits
  long torque_saturations = 0;   ///< joint-ticks where the effort limit clipped the commanded torque
  long joint_stop_contacts = 0;  ///< joint-ticks with the joint inside its compliant limit stop
  double sim_time = 0, wall_time = 0, rtf = 0;
  StepStatus status = StepStatus::kOk;
  std::string message;
  double standing_height = 0;    ///< m, base height above the ground under it at the start
  double weight = 0;             ///< N, m g of the robot
};

/// Every field of a summary, in order (lib/archive.h: how a rollout's summary crosses between MPI
/// ranks bit for bit). A field added above belongs here too.
template <class A>
void Archive(A& a, TrotSummary& s) {
  a(s.commanded_speed, s.mean_speed, s.target_speed, s.speed_error, s.distance, s.energy, s.cot, s.pitch_roll_var,
    s.max_roll, s.max_pitch, s.max_torque, s.torque_sq, s.joint_limit_fraction, s.joint_limit_cost, s.fell,
    s.fall_time, s.phase_error_rms, s.frequency, s.ik_unreachable, s.ik_clamped, s.torque_saturations,
    s.joint_stop_contacts, s.sim_time, s.wall_time, s.rtf, s.status, s.message, s.standing_height, s.weight);
}

/// s of joint hold on the start posture before the trot starts (ticks: this over the control period).
constexpr double kTrotSettleTime = 0.3;

/// Called every tick after stepping (for logs); may be empty.
using TrotObserver = std::function<void(const Plant&, const TrotController&)>;

/// Throws Error naming the option (duration, settle_time, start_noise, push_*) unless the
/// options are usable: finite, durations > 0, push start and length >= 0.
void ValidateRunOptions(const TrotRunOptions& options);

/// Settles the plant on the controller's start posture, perturbs it (options.seed), and resets
/// the time and the controller: the state every run starts its trot from.
void SettleForTrot(Plant& plant, TrotController& ctrl, const TrotRunOptions& options);

/// One trot run from the settled start: the control loop, with metrics, counters, fall test and
/// the optional CSV. Throws Error for bad options or a CSV that cannot be written.
TrotSummary RunTrot(std::shared_ptr<const RobotModel> model, const PlantParams& plant_params, const TrotPolicy& policy,
                    const TrotParams& trot_params, const TrotRunOptions& options, const TrotObserver& observer = {});

Json SummaryToJson(const TrotSummary& s);

}  // namespace gaitlab
