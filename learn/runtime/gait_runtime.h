// The gait-table runtime: what a robot's controller links to read a learned gait table every
// tick. Eigen and nlohmann-json only (no Simbody, no Ceres, no other gaitlab library).
//
// It loads runtime.json, which `gaitlab table` writes beside model.json (SpeedModel::RuntimeJson:
// each parameter's fitted predictor — a Gaussian process's factor and weights, or a constant or
// linear model's — the clamps, the learned speed range and the Von Mises basis), or model.json
// itself (then it factorises the models as SpeedModel::Load does), and at any speed gives what
// SpeedModel::PredictDetail gives: the WCPG parameters
// (H, L, d, f, V) and every gain weight, clamped as the model clamps them, each with its sd (of a
// newly learned policy, and of the model's mean alone); and the impedance schedule — KP and KD of
// each joint group (HAA, HFE, KFE) at any gait phase, with its sd — and the trunk gains.
//
// Real time: Load allocates; NewQuery() allocates one Query (results and workspace) per caller;
// Predict(speed, &query) and the gain calls then allocate nothing, take no lock and do a fixed
// amount of work (one kernel vector and one triangular solve per Gaussian-process parameter).
// A GaitRuntime is immutable after Load: many threads may query it, each with its own Query.
//
//   gaitlab::runtime::GaitRuntime table = gaitlab::runtime::GaitRuntime::Load("runtime.json");
//   gaitlab::runtime::GaitQuery q = table.NewQuery();      // once, outside the control loop
//   ... every tick:
//   table.Predict(commanded_speed, &q);
//   const double f = q.Wcpg(gaitlab::runtime::kF);          // stride frequency, Hz
//   double sd;
//   const double kp_kfe = table.Gain(q, gaitlab::runtime::kKp, gaitlab::runtime::kKfe, phase, &sd);
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace gaitlab::runtime {

enum WcpgParameter : int { kH = 0, kL = 1, kD = 2, kF = 3, kV = 4 };
enum GainKind : int { kKp = 0, kKd = 1 };
enum JointGroupIndex : int { kHaa = 0, kHfe = 1, kKfe = 2 };
enum TrunkGain : int { kKpRoll = 0, kKdRoll = 1, kKpPitch = 2, kKdPitch = 3 };

/// One caller's prediction and workspace (make it with GaitRuntime::NewQuery).
struct GaitQuery {
  double speed = 0;
  bool extrapolated = false;          ///< outside the learned speed range
  std::vector<double> mean;           ///< per parameter (GaitRuntime::Names() order), clamped
  std::vector<double> raw_mean;       ///< before clamping
  std::vector<double> sd;             ///< sd of a newly learned policy at this speed
  std::vector<double> sd_mean;        ///< sd of the model's mean alone
  std::vector<std::uint8_t> clamped;  ///< 1 where the mean was clamped
  double Wcpg(WcpgParameter p) const { return mean[p]; }
  double WcpgSd(WcpgParameter p) const { return sd[p]; }
  // Workspace, sized by NewQuery: the kernel at the distinct speeds, a kernel's means, vectors.
  Eigen::VectorXd distinct, block, work, work2;
};

class GaitRuntime {
 public:
  /// Reads runtime.json, or a speed model's model.json itself (format "gaitlab-speed-model": its
  /// Gaussian processes and constant/linear models are factorised here, as SpeedModel::Load
  /// does); throws std::runtime_error naming the file and the field.
  static GaitRuntime Load(const std::string& path);
  static GaitRuntime FromJson(const nlohmann::json& j, const std::string& source);

  /// A query sized for this table (allocates; do it once per caller, outside the loop).
  GaitQuery NewQuery() const;
  /// Fills *q at `speed` (m/s, finite; else std::invalid_argument). Does not allocate.
  /// with_sd = false skips the sds (left as they were): the means alone, about half the work.
  void Predict(double speed, GaitQuery* q, bool with_sd = true) const;

  /// KP or KD of a joint group at gait phase `phase` (rad, any value; 0 = touch-down) from a
  /// query Predict filled: g = sum_i a_i(phase) w_i over the normalised Von Mises activations;
  /// *sd (if given) = sqrt(sum_i a_i^2 sd_i^2) from the weights' sds (independent, as the model
  /// fits them). Does not allocate.
  double Gain(const GaitQuery& q, GainKind kind, JointGroupIndex group, double phase, double* sd = nullptr) const;
  double Trunk(const GaitQuery& q, TrunkGain which, double* sd = nullptr) const;

  const std::vector<std::string>& Names() const { return names_; }
  int NumParameters() const { return static_cast<int>(names_.size()); }
  int NumBases() const { return n_bases_; }
  double LearnedMin() const { return learned_min_; }
  double LearnedMax() const { return learned_max_; }
  /// The WCPG fields the model copies into every prediction (gait, k_coup, ...), as saved.
  const nlohmann::json& FixedWcpg() const { return fixed_wcpg_; }

 private:
  static GaitRuntime FromSpeedModelJson(const nlohmann::json& j, const std::string& source);
  void Finish(const std::string& source);  // kernels, distinct speeds, parameter indices
  void ReadClampsAndBasis(const nlohmann::json& clamps, const std::string& clamps_where, const nlohmann::json& basis,
                          const std::string& basis_where, const std::string& source);
  enum class Kind { kConstant, kGp, kPoly };
  struct Output {
    Kind kind = Kind::kConstant;
    double mean = 0, scale = 1;
    double length_scale = 1, signal_variance = 0, noise = 0;  // GP
    int degree = 0;                                           // polynomial
    double centre = 0, half_span = 1;
    int chol = -1, k_inv = -1, design = -1;                   // into matrices_
    Eigen::VectorXd alpha;
  };
  // A Gaussian-process kernel shared by every output with its hyperparameters (a group that
  // shares them has one): its kernel vector and solve are computed once per query, its outputs'
  // means in one matrix-vector product.
  struct Kernel {
    double length_scale = 1, signal_variance = 0, noise = 0;
    int chol = -1;
    // L^-1 P, P the n x u map from the distinct learned speeds to all of them (replicates share a
    // column): L^-1 k = (L^-1 P) k_distinct, a u-column product instead of an n x n solve.
    Eigen::MatrixXd solve_distinct;
    std::vector<int> outputs;  // parameter indices
    Eigen::MatrixXd alpha;     // P' alpha: u x outputs.size(), k' alpha = k_distinct' (P' alpha)
    Eigen::VectorXd mean, scale;
  };
  Eigen::VectorXd inputs_;
  Eigen::VectorXd distinct_inputs_;  // the learned speeds without repeats (replicates)
  std::vector<int> distinct_of_;     // input i -> its distinct speed
  std::vector<Kernel> kernels_;
  std::vector<int> kernel_of_;       // parameter -> kernel (-1: not a Gaussian process)
  std::vector<Eigen::MatrixXd> matrices_;
  std::vector<Output> outputs_;
  std::vector<std::string> names_;
  double learned_min_ = 0, learned_max_ = 0;
  double min_step_height_ = 0, min_duty_ = 0, max_duty_ = 1, min_frequency_ = 0;
  int n_bases_ = 0;
  double width_ = 0;                    // Von Mises h
  std::array<int, 6> gain_begin_{};     // first weight of kp_haa, kp_hfe, kp_kfe, kd_haa, kd_hfe, kd_kfe
  std::array<int, 4> trunk_{};          // kp_roll, kd_roll, kp_pitch, kd_pitch
  nlohmann::json fixed_wcpg_;
};

}  // namespace gaitlab::runtime
