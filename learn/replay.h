// The 3-D replay page: one self-contained HTML file (three.js inlined, nothing fetched when it
// opens) that replays a trot run — the robot drawn from its URDF, the ground, foot forces as
// arrows, foot and trunk paths — with play/pause, speed, a time slider, a following or free
// camera, and time-synced plots of speed, roll/pitch, gait phase and joint torques.
//
// A ReplayRecorder takes the run tick by tick (from a live plant, or from the rows of a
// `simulate --out` CSV) and keeps what the page shows: poses at the display rate, plot samples at
// the plot rate, and every contact change at the tick it happened (so touch-downs and lift-offs
// are exact however much the rest is decimated).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gait/leg_kinematics.h"
#include "gait/trot_controller.h"
#include "gait/trot_sim.h"
#include "lib/json.h"
#include "plant/plant.h"

namespace gaitlab {

/// What one control tick contributes to a replay.
struct ReplayTick {
  double t = 0;
  SimTK::Transform X_GB;                       ///< base pose
  SimTK::Vector q;                             ///< joint angles, Plant order
  SimTK::Vector tau;                           ///< applied joint torques
  SimTK::Vec3 v_base{0};                       ///< m/s, base velocity in G
  Rpy rpy;
  std::array<SimTK::Vec3, kNumLegs> foot_force{};  ///< N, ground force on each foot, in G
  /// foot_force[i][2] is only the normal force, to be drawn along the ground's normal under the
  /// foot (what a trajectory CSV keeps); the page finds that normal where it poses the robot.
  bool normal_force_only = false;
  std::array<bool, kNumLegs> contact{};        ///< foot touching the ground
  std::array<double, kNumLegs> phase{};        ///< rad, each leg's WCPG phase
  double phase_est = 0;                        ///< rad, the estimator's phase
};

struct ReplayOptions {
  double frame_rate = 50;    ///< Hz, poses shown (fewer when the run is long: at most max_frames)
  double plot_rate = 100;    ///< Hz, samples of the plots
  int max_frames = 3000;
  std::string title;         ///< heading of the page
  Json summary;              ///< figures shown beside the scene (e.g. the run's summary JSON)
};

/// Keeps what a replay page shows of one run. Observer() points at the recorder: keep it in place
/// (not moved or destroyed) while the run goes.
class ReplayRecorder {
 public:
  ReplayRecorder(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                 ReplayOptions options = {});
  void Add(const ReplayTick& tick);
  /// For RunTrot: every tick's contact changes, and the whole tick (ReplayTick) read off the plant
  /// and controller only when a frame or a plot sample is due.
  TrotObserver Observer();
  /// The page's heading and the figures shown beside the scene.
  void SetText(const std::string& title, const Json& summary) {
    options_.title = title;
    options_.summary = summary;
  }
  /// HTML shown below the plots (a learning report's figures and images).
  void SetReport(const std::string& html) { report_ = html; }
  /// The page as a string (throws Error if this build has no three.js).
  std::string Page() const;
  /// Writes Page() atomically to path.
  void Write(const std::string& path) const;
  int NumFrames() const { return static_cast<int>(frames_.size()); }

 private:
  std::shared_ptr<const RobotModel> model_;
  PlantParams params_;
  ReplayOptions options_;
  double frame_dt_, plot_dt_;
  double next_frame_ = 0, next_plot_ = 0;
  std::vector<ReplayTick> frames_;
  std::vector<ReplayTick> plots_;
  std::array<bool, kNumLegs> contact_{};
  bool first_ = true;
  bool Due(double t) const;
  void RecordContacts(double t, const std::array<bool, kNumLegs>& contact);
  std::vector<std::array<double, 3>> events_;
  std::string report_;  ///< (t, leg, 1 = touch-down / 0 = lift-off)
};

/// Reads a trajectory CSV written by `gaitlab simulate --out` for this model (its q_<joint>
/// columns must match the model's joints) and replays it (foot forces: the normal force column). Throws Error naming the file, and the
/// line or column, for anything it cannot use.
void RecordCsv(const std::string& csv_path, const RobotModel& model, ReplayRecorder* recorder);

/// Base64 of n bytes (RFC 4648, padded).
std::string Base64(const void* data, size_t n);

/// True when this build carries three.js (Debian libjs-three found at configure time).
bool ReplayPagesAvailable();
/// Throws Error "WHO: this build has no three.js (...how to get it)" unless ReplayPagesAvailable().
void RequireReplayPages(const std::string& who);

}  // namespace gaitlab
