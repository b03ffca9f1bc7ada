// Gait table: a SpeedModel sampled on a speed grid, for the controller and for plots.
//
// The model is sampled on the grid grid_min, grid_min + grid_step, ... <= grid_max (speeds rounded to
// 1e-9 m/s, so 0.3 is the double 0.3).  JSON layout (format "gaitlab-gait-table", version 1):
//   {"format", "version",
//    "speeds": [grid], "learned_speeds": [...] (one per policy; replicates repeat),
//    "sd": what the sds are, "models": {"H": "gp" | "linear" | "constant", ... per parameter},
//    "parameters": [ParameterNames()],
//    "fixed": {"wcpg": {fixed WCPG fields}, "n_bases": N, "intersection": ι},
//    "rows": [{"speed", "extrapolated": bool, "clamped": [names],
//              "wcpg":  {"H": {"mean", "sd"}, ... "V": {...}},
//              "gains": {"kp_haa": {"mean": [N], "sd": [N]}, ... "kd_kfe": {...},
//                        "kp_roll": {"mean", "sd"}, ... "kd_pitch": {...}},
//              "profiles": {"kp_haa": {"phase": [rad], "mean": [...], "sd": [...]}, ... "kd_kfe"}}],
//    "learned": [{"speed", "source", "values": [ParameterNames() order],
//                 "profiles": {"kp_haa": [...], ...}}]}
// Means are the clamped means (what runs); sds of a newly learned policy (SpeedPrediction::sd);
// profile sd as in learn/speed_model.h.
// CSV: header "speed,extrapolated,H,H_sd,L,L_sd,...,kd_pitch,kd_pitch_sd,clamped", one row per grid
// speed, extrapolated 0/1, clamped the clamped names joined by ';'.
//
// Between grid speeds PolicyFromTable interpolates every parameter linearly.  The clamped
// parameters stay valid under interpolation (a convex combination of duties in [min_duty,
// max_duty] is in it, of non-negative gains non-negative), so any speed on the grid gives a
// runnable policy; at 0.05 m/s spacing the interpolation error is far below the model's sd.
#pragma once

#include <string>
#include <vector>

#include "gait/trot_policy.h"
#include "learn/speed_model.h"
#include "lib/config.h"

namespace gaitlab {

/// Most rows a gait table file may list (a grid of 0.05 m/s over [0, 3] m/s has 61); files with
/// more are refused before anything is allocated for them.
constexpr size_t kMaxGaitTableRows = 100000;

/// The grid speeds of the options (m/s, rounded to 1e-9).  Throws Error unless options are valid.
std::vector<double> GaitTableSpeeds(const SpeedModelOptions& options);

/// The table as JSON (see above).
Json GaitTableJson(const SpeedModel& model);
/// The table as CSV text (see above).
std::string GaitTableCsv(const SpeedModel& model);
/// Writes either or both (empty path: skipped), atomically.
void WriteGaitTable(const SpeedModel& model, const std::string& json_path, const std::string& csv_path);

/// The policy at `speed` from a gait table: every parameter interpolated linearly between the two
/// grid rows around it (a grid speed, within 1e-9 m/s, gives its row exactly).  Throws Error naming
/// the speed and the grid if it lies outside the grid, and naming `source` for a malformed table.
TrotPolicy PolicyFromTable(const Json& table, double speed, const std::string& source = "gait table");
TrotPolicy PolicyFromTable(const std::string& path, double speed);

/// Writes the gnuplot data files of the table's plots into `dir` (created if missing):
/// kp_kfe_surface.dat, kp_kfe_learned.dat, liftoff.dat, wcpg.dat, wcpg_learned.dat (their columns
/// are listed at the top of scripts/plots/gait_table.gp, which draws them).
void WriteGaitTablePlotData(const Json& table, const std::string& dir);

/// Writes the data files and draws, with the shipped script scripts/plots/gait_table.gp, into `dir`:
///   (a) kp_kfe_surface.png: the KFE stiffness over normalised phase [0, 1] x the grid's speeds, as
///       a surface (cf. Pontón et al. 2014, Fig. 6) and as a map, with the learned policies' profiles
///       drawn on both, the lift-off phase d(v) and the extrapolated speeds shaded on the map;
///   (b) wcpg_vs_speed.png: GP mean ± 2 sd of H, L, d, f, V over speed (5 panels) with the learned
///       values and the learned range.
/// Returns RunPlotScript's status ("ok", "gnuplot not found", "gnuplot failed (see LOG)").
std::string PlotGaitTable(const Json& table, const std::string& dir);

}  // namespace gaitlab
