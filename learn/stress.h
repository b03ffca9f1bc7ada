// The stress suite (`gaitlab stress`): how hard a policy can be pushed before it falls.
//
// Each scenario is one disturbance with a level in its own unit. Its score is the hardest level
// at which every one of N seeds survives a run of `duration` s (no fall, no failed step), found
// by bisection between the undisturbed level and the hardest level of the scenario's range:
// the range's easy end is run first (a policy that fails there scores "fails undisturbed"), then
// its hard end (surviving it scores "at least" that level), then `bisections` halvings of the
// interval between the last level survived and the first one failed. Levels are halved on a log
// scale for the multiplicative scenarios (friction, ground stiffness, torque limit).
//
// What a seed varies (run k of seed s is a pure function of (policy, scenario, level, s)): the
// push's phase in the gait (start at settle + U[0, 1) strides), the step's place (x0 + U[0, 1)
// stride lengths), the rough ground's sample, the sensor noise's stream, and for the other
// scenarios the start perturbation (TrotRunOptions::seed); the contact flags' flips come from the
// noise stream too.
//
// Ranges are set from the robot (its mass m and hip height h, gait/robot_defaults.h), so one
// suite serves every robot:
//   push_lateral, push_forward  N s, 0.1 s pushes, up to m * 3 m/s
//   slope_up, slope_down        deg, the whole ground inclined, up to 30
//   step_up, step_down          m, a step across the path at 1 m, up to 0.6 h
//   roughness                   m RMS, ground.type = rough at 4 h wavelength, up to 0.15 h
//   friction                    mu_s (mu_d = 0.8 mu_s), lowest survived, down to 0.05
//   ground_stiffness            x E*, lowest survived, down to 0.001
//   torque_limit                fraction of the effort limits, lowest survived, down to 0.05
//   joint_noise                 rad sd on the joint angles (rates 10/s times it), up to 0.2
//   imu_noise                   rad sd on roll/pitch/yaw (gyro 10/s times it), up to 0.3
//   latency                     ms of measurement delay, up to 60
//   contact_noise               probability that a foot's contact flag reads wrong, per foot and
//                               tick (the WCPG's touch-down coupling, the phase estimator and the
//                               stance inverse dynamics read the flags), up to 1 (every flag inverted)
//   payload                     % of the trunk's mass added to it, unknown to the controller (its
//                               inverse dynamics run on a model of the nominal robot), up to 100
// (learn.randomize also takes a negative payload: a lighter trunk than the model's.)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "lib/json.h"
#include "plant/params.h"

namespace gaitlab {

struct StressScenario {
  std::string name, unit;
  double easy = 0, hard = 0;  ///< the undisturbed level and the hardest one of the range
  bool log_scale = false;     ///< bisect on log(level) (multiplicative scenarios)
};

/// Every field, in order (lib/archive.h: what crosses between MPI ranks).
template <class A>
void Archive(A& a, StressScenario& s) {
  a(s.name, s.unit, s.easy, s.hard, s.log_scale);
}

/// The scenarios and their ranges for a robot of mass m (kg) and hip height h (m).
std::vector<StressScenario> StressScenarios(double mass, double hip_height);

/// The scenario named `name` in `all`; throws Error "WHO: unknown scenario 'NAME' (known: ...)".
const StressScenario& FindStressScenario(const std::vector<StressScenario>& all, const std::string& name,
                                         const std::string& who);

/// Applies scenario `name` at `level` to one run: `seed` (>= 1) picks the rough ground's sample
/// and the noise stream, u in [0, 1) the push's gait phase and the step's place. A negative
/// level of a push pushes the other way; of slope_up, slopes down. Throws naming an unknown name.
void ApplyDisturbance(const std::string& name, double level, uint64_t seed, double u, double hip_height,
                      const TrotPolicy& policy, PlantParams* plant, TrotRunOptions* run);

/// Domain randomisation for learning (learn.randomize): "name=lo:hi,name=lo:hi,..." over the
/// scenario names; each randomised rollout draws every level uniformly in its range.
struct Randomization {
  struct Range {
    std::string name;
    double lo = 0, hi = 0;
  };
  std::vector<Range> ranges;
  bool empty() const { return ranges.empty(); }
  /// Parses SPEC; false with *why naming the culprit when it is not usable.
  static bool Parse(const std::string& spec, Randomization* out, std::string* why);
  /// The disturbances of the rollout with start seed `seed` (> 0), drawn from a stream keyed on it.
  void Apply(uint64_t seed, double hip_height, const TrotPolicy& policy, PlantParams* plant, TrotRunOptions* run) const;
};

struct StressOptions {
  double speed = 1.0;       ///< m/s, the commanded and target speed
  double duration = 10.0;   ///< s per run
  int seeds = 3;
  int bisections = 5;
  std::vector<std::string> scenarios;  ///< empty: all
  int threads = 0;
};

struct StressScore {
  StressScenario scenario;
  double level = 0;         ///< the hardest level every seed survived (the easy end if none)
  double failed = 0;        ///< the easiest level at which a seed fell (NaN if none did)
  bool fails_undisturbed = false, survives_range = false;
  int failed_seed = 0;      ///< the seed (>= 1) that fell at `failed` (0 if none did)
  int runs = 0;
};

/// Every field, in order (lib/archive.h: what crosses between MPI ranks).
template <class A>
void Archive(A& a, StressScore& s) {
  a(s.scenario, s.level, s.failed, s.fails_undisturbed, s.survives_range, s.failed_seed, s.runs);
}

struct StressReport {
  TrotSummary nominal;      ///< the undisturbed run (seed 0)
  std::vector<StressScore> scores;
};

/// The run of scenario `sc` at `level` for seed s (>= 1) as the suite makes it: *plant and *run
/// are set (from the undisturbed `plant` and options `o`) to what that run uses.
void PrepareStressRun(const StressScenario& sc, double level, int s, const StressOptions& o, double hip_height,
                      const TrotPolicy& policy, PlantParams* plant, TrotRunOptions* run);

/// The stress suite of one policy. Deterministic for the seeds, at any thread count; runs the
/// scenarios in parallel (each bisection is sequential).
StressReport RunStress(std::shared_ptr<const RobotModel> model, const PlantParams& plant, const TrotPolicy& policy,
                       const TrotParams& trot, double mass, double hip_height, const StressOptions& options);

Json StressToJson(const StressReport& r);

}  // namespace gaitlab
