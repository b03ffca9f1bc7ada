// Plant benchmarks behind `gaitlab bench`: real-time factor of HyQ (or any quadruped) standing
// under joint PD, and with diagonal leg pairs swinging (a trot pattern without a gait
// controller), plus the foot slip measured during stance.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plant/plant.h"

namespace gaitlab {

struct BenchFigures {
  std::string name;
  double sim_time = 0;          ///< s simulated
  double wall_time = 0;         ///< s of wall clock for the stepping loop
  double rtf = 0;               ///< sim_time / wall_time
  double steps_per_second = 0;  ///< integrator steps per wall-clock second
  double evals_per_tick = 0;    ///< dynamics realizations per control tick
  double max_stance_slip = 0;   ///< m, largest slip distance of a foot within one stance
  double mean_stance_slip = 0;  ///< m, mean over stance phases
  int stance_phases = 0;
  bool fell = false;            ///< HasFallen at some tick (plant.h)
  StepResult status;
};

/// Standing still on all feet under joint PD + static gravity compensation.
BenchFigures BenchStand(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration);
/// The trot pattern's joint PD reference: diagonal pairs (front-left with hind-right) lift their
/// feet alternately by `lift` m at `frequency` Hz (50% duty), with the static stance torques of
/// the pair on the ground as feed-forward and the standing hold's gains (scenarios.h). The lifted
/// pose of each leg is its exact inverse kinematics for the foot `lift` m straight above where it
/// stands (a first-order step fails on straight legs); the reference moves between the two poses
/// as |sin(2 pi f t)|. `gaitlab bench` scales HyQ's 2 Hz and 8 cm to the robot (frequency x
/// 1/sqrt(lambda), lift x lambda: RobotScale, gait/trot_policy.h).
struct TrotPattern {
  std::vector<int> pair;               ///< per foot: 0 or 1, the diagonal pair it belongs to
  std::vector<SimTK::Vector> ff;       ///< per stance pair: joint torques holding the robot on it
  std::vector<SimTK::Vector> lift_dq;  ///< per foot: joint offsets raising that foot by `lift` (its leg only)
  SimTK::Vector q_home, kp, kd;        ///< standing posture and joint gains (joint order)
  double omega = 0;                    ///< rad/s
  /// Joint torques at time t (s) for joint positions q and rates qd, in the plant's joint order.
  SimTK::Vector Torques(double t, const SimTK::Vector& q, const SimTK::Vector& qd) const;
};
/// Stands `plant` on the ground in its home pose (scenarios.h StandOnGround) and builds the pattern.
TrotPattern MakeTrotPattern(Plant& plant, double frequency = 2.0, double lift = 0.08);

/// Diagonal pairs lift their feet alternately (`frequency` Hz, 50% duty, `lift` m) under joint PD.
BenchFigures BenchTrotPattern(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                              double frequency = 2.0, double lift = 0.08);

/// The trot pattern's mean stance slip against the spread it has of its own. It is a mean over
/// stances of a motion that a tiny change moves: on a robot whose feet slide, a 0.05% change of
/// the friction coefficients moves it by tenths of a millimetre (ANYmal B over 20 s), far more
/// than the change itself accounts for. So a slip difference between two integrations is read
/// against this spread: the pattern run `runs` times with both friction coefficients scaled by
/// factors spread evenly over [1 - spread / 2, 1 + spread / 2] (for odd `runs` the middle run
/// is the unscaled one).
struct SlipSpread {
  std::vector<double> factors;     ///< the friction scale of each run
  std::vector<BenchFigures> runs;  ///< each run's figures
  double mean = 0, sd = 0;         ///< m, of the runs' mean stance slips (sd: sample, n - 1)
  double min = 0, max = 0;         ///< m, the least and largest of them
};
SlipSpread BenchSlipSpread(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                           int runs, double spread = 1e-3, double frequency = 2.0, double lift = 0.08);

}  // namespace gaitlab
