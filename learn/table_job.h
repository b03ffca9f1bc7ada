// The table job (gaitlab table; Pontón et al. 2014 §IV, Fig. 6): a policy learned at each speed
// of a list, the speed model fitted to them, its gait table and plots, and a record of the run.
//
// Files, under TableJobOptions::out_dir:
//   policies/speed_V.VV/   one learning run per speed (gaitlab learn's files, learn/trot_learner.h)
//   policies/speed_V.VV_seedS/  with replicates > 1: the further runs at that speed, seeds
//                          learn.seed + 1, ...; the speed model takes their scatter as the
//                          learning noise (learn/speed_model.h)
//   policies/.../initial_policy.json  only where the speed's RCF default fails (falls in its
//                          noiseless first rollout, which the learner refuses to start from, or
//                          the policy learned from it falls in its validation run): the policy
//                          learned at the next lower speed (same seed), its V and L scaled by the
//                          speed ratio (WarmStartPolicy), which that speed learned from instead
//                          (`gaitlab learn --params initial_policy.json` repeats it). A run from
//                          the RCF default whose validation fell is deleted and learned again
//                          from the warm start; the log says so. (ANYmal B at 1.6 m/s, Fr 0.7:
//                          its RCF default trots 18.8% slow with 0.29 rad of roll, and PI2's mean
//                          from it went from cost 5.0 to 16.7 and fell at 12.8 s of its 20 s
//                          validation.)
//   model.json             the speed model (learn/speed_model.h) over the policies its screen keeps
//   gait_table.json, .csv  the model on its grid (learn/gait_table.h)
//   plots/                 the gait table's data files and PNGs (PlotGaitTable)
//   table.json             TableJobSummary::ToJson
// Restarting a killed job with `resume` keeps every finished speed and continues an interrupted
// one from its checkpoint, bit for bit as if it had not stopped.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gait/trot_sim.h"
#include "learn/speed_model.h"
#include "learn/trot_learner.h"
#include "lib/config.h"
#include "plant/params.h"

namespace gaitlab {

/// What the table job learns and fits, and where it writes (see the file comment).
struct TableJobOptions {
  std::vector<double> speeds;  ///< m/s, ascending, distinct, at least 2 (ParseSpeedList)
  std::string out_dir;         ///< the job's folder (created)
  bool resume = false;         ///< continue earlier work in out_dir; without it, earlier work is an error
  int threads = 0;             ///< rollout threads (0 = one per core)
  int replicates = 1;          ///< learning runs per speed (seeds learn.seed, learn.seed + 1, ...), 1..100
  bool progress = true;        ///< the learner's progress bar on stderr
  LearnOptions learn;          ///< per-speed learning; learn.speed is set per speed
  SpeedModelOptions fit;       ///< the speed model and its grid
  /// Receives one line per step ("[1/8] 0.25 m/s: learning, table ETA 12 min"); null: silent.
  std::function<void(const std::string&)> log;

  /// False, naming the field, unless speeds, out_dir, threads, learn and fit are valid.
  bool IsValid(std::string* why) const;
};

/// One learned speed of the table.
struct TableSpeedRecord {
  double speed = 0;           ///< m/s
  int seed = 1;               ///< learn.seed of the run
  std::string dir;            ///< its learning folder
  bool learned_now = false;   ///< learned (or resumed) in this call; false: finished earlier, kept
  double wall_time = 0;       ///< s of learning, all sessions
  double initial_cost = 0, final_cost = 0, cost_reduction = 0;  ///< noiseless totals, 1 - final / initial
  Json validation;            ///< learn.json's "validation" (null when learn.validate = 0)
  /// Where the learning started: "rcf default", or the path of the warm start's
  /// initial_policy.json (file comment).
  std::string start = "rcf default";
};

/// `learned`, learned at `from_speed` m/s, carried to `speed`: the WCPG's V and L scaled by
/// speed / from_speed (the same stride frequency, duty factor, step height and gains).
TrotPolicy WarmStartPolicy(const TrotPolicy& learned, double from_speed, double speed);

/// What the table job did.
struct TableJobSummary {
  std::string robot;                      ///< the robot's name
  std::vector<TableSpeedRecord> speeds;   ///< one per run: speed by speed, replicates together
  SpeedModelSummary fit;                  ///< the speed model's fit
  std::vector<PolicyScreen> screened;     ///< every learned policy's verdict (empty with fit.screen off)
  std::string plots;                      ///< PlotGaitTable's status ("ok", "gnuplot not found", ...)
  double learning_wall_time = 0;          ///< s, summed over the speeds and all sessions
  double session_wall_time = 0;           ///< s, this call
  /// table.json: {"robot", "speeds": [...], "learning_wall_time", "session_wall_time", "fit", "screened",
  /// "plots"}.
  Json ToJson() const;
};

/// Runs the table job (see the file comment).  Throws Error naming the option or the folder on bad
/// input, on earlier work in out_dir without `resume`, and on a checkpoint of other settings.
TableJobSummary RunTableJob(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                            const TrotParams& trot, const TableJobOptions& options);

}  // namespace gaitlab
