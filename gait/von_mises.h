// Phase-scheduled impedance gains on Von Mises bases (Pontón et al. 2014, §III).
//
// A gain is a function of the gait phase φ ∈ [0, 2π) (convention of gait/wcpg.h: 0 = touch-down,
// stance [0, 2πd), swing [2πd, 2π)), written as a normalised expansion over N periodic bases
//
//     ψ_i(φ) = exp( h (cos(φ − c_i) − 1) ),   c_i = 2π i / N,   i = 0 … N−1
//     g(φ)   = Σ_i w_i ψ_i(φ) / Σ_i ψ_i(φ)
//
// Each ψ_i peaks at 1 at its centre.  Normalising makes the expansion a partition of unity, so
// equal weights give exactly that constant gain (no ripple) and the gain always stays between
// the smallest and the largest weight: positive weights can never produce a negative gain.
// The weights are what the learner (PI2) perturbs.
//
// Choosing N and the width h
//   * N = 8 (default) to 10 bases resolve the features the learned policies show (stiff in
//     flight, softening before touch-down, soft in stance) at strides of 0.3–0.6 s; more bases
//     give the learner more parameters (6 gains × N) for little gain.
//   * h is set from the height ι at which two neighbouring bases intersect (half-way between
//     centres, φ = c_i + π/N):  exp(h (cos(π/N) − 1)) = ι  ⇒  h = ln ι / (cos(π/N) − 1).
//     ι = 0.3 (default; h ≈ 15.8 for N = 8, 24.6 for N = 10): a stance/swing switch then settles
//     within one basis spacing, so the RCF swing and stance values hold to 0.2% in mid-swing and
//     mid-stance for duty 0.35–0.7.  At ι = 0.5 (h ≈ 9.1, broader bases, smoother schedules)
//     the shorter phase of a d = 0.7 gait is already 2% off its value; below ι ≈ 0.2 the gain
//     between centres depends on little more than the nearest weight.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lib/error.h"

namespace gaitlab {

/// h = ln ι / (cos(π/N) − 1): the width at which neighbouring bases of an N-basis expansion
/// intersect at height ι ∈ (0, 1).  Throws Error for N < 2 or ι ∉ (0, 1).
double VonMisesWidth(int n_bases, double intersection);

/// A scalar gain scheduled over the gait phase (see the header comment).
class PhaseScheduledGain {
 public:
  /// N = 8 bases, ι = 0.3, all weights 0.
  PhaseScheduledGain() : PhaseScheduledGain(8, 0.3, 0.0) {}
  /// `n_bases` bases crossing at height `intersection`, every weight = `value`.
  PhaseScheduledGain(int n_bases, double intersection, double value);
  /// Explicit weights (N = weights.size()).
  PhaseScheduledGain(std::vector<double> weights, double intersection);

  /// A gain that is `stance` during stance (φ < 2π·duty) and `swing` during swing, switching
  /// smoothly: each weight takes the value of the phase its centre lies in, a centre exactly on
  /// a switch the mean (c_0 sits on touch-down, so that switch is centred on φ = 0; the
  /// lift-off switch lands within half a basis spacing, π/N, of 2π·duty).  This is how the RCF
  /// swing/stance gains become initial weights.  Mid-stance (φ = π·duty) and mid-swing
  /// (φ = π(1 + duty)) reproduce the two values to 0.2% for N = 8–10, ι = 0.3, duty 0.35–0.7.
  static PhaseScheduledGain SwingStance(double swing, double stance, double duty, int n_bases = 8,
                                        double intersection = 0.3);

  /// g(φ); any real φ (taken modulo 2π).  Does not allocate.
  double Evaluate(double phase) const;
  double operator()(double phase) const { return Evaluate(phase); }
  /// Writes the normalised activations ψ_i(φ)/Σψ (size() values, summing to 1) into `out`,
  /// for learners that need the basis vector.  Does not allocate.
  void Activations(double phase, double* out) const;

  int size() const { return static_cast<int>(weights_.size()); }
  double intersection() const { return intersection_; }
  double width() const { return h_; }           ///< h
  double centre(int i) const;                   ///< c_i, rad
  const std::vector<double>& weights() const { return weights_; }
  /// Sets the weights; their number must stay size() (throws Error otherwise).
  void set_weights(const std::vector<double>& weights);

 private:
  std::vector<double> weights_;  // w_i, units of the gain
  double intersection_ = 0.3;
  double h_ = 0;
};

/// Joint groups of a HAA–HFE–KFE leg, in joint order.
enum JointGroup : int { kHAA = 0, kHFE = 1, kKFE = 2 };
constexpr int kNumJointGroups = 3;
/// "HAA", "HFE", "KFE".
const char* JointGroupName(int group);

/// Joint gains of one leg at one phase.
struct JointGains {
  std::array<double, kNumJointGroups> kp{};  ///< Nm/rad, HAA, HFE, KFE
  std::array<double, kNumJointGroups> kd{};  ///< Nm s/rad
};

/// The GAIN parameter set of Pontón et al. 2014: phase-scheduled joint impedance per joint group
/// (shared by the four legs, each leg evaluated at its own phase) plus the trunk roll/pitch PD.
/// All six scheduled gains share N and ι.  Defaults: the RCF swing/stance joint gains (notes
/// §2.7) switched at duty 0.4, and the RCF running-trot trunk gains (notes §2.8); the trunk
/// gains are HyQ's (≈ 85 kg); for another robot scale Kp and Kd with the trunk's roll/pitch
/// inertia (≈ mass × size²), which keeps the closed-loop bandwidth.
struct GainPolicy {
  // Field docs (units, meaning): VisitFields, which --help and errors print.
  std::array<PhaseScheduledGain, kNumJointGroups> kp;
  std::array<PhaseScheduledGain, kNumJointGroups> kd;
  double kp_roll = 2000.0;
  double kd_roll = 200.0;
  double kp_pitch = 2000.0;
  double kd_pitch = 200.0;

  GainPolicy() : GainPolicy(RcfDefaults()) {}

  /// RCF joint gains (swing Kp 300/300/300, Kd 12/8/6; stance Kp 200/100/100, Kd 10/8/6 for
  /// HAA/HFE/KFE) on N bases switched at `duty`; RCF trunk gains.
  static GainPolicy RcfDefaults(double duty = 0.4, int n_bases = 8, double intersection = 0.3);

  int n_bases() const { return kp[0].size(); }

  /// Gains of one leg at gait phase `phase` (rad).  Evaluates the bases once for all six
  /// gains; does not allocate.
  void Evaluate(double phase, JointGains* out) const;

  /// The learner's parameter vector: kp HAA, HFE, KFE weights, kd HAA, HFE, KFE weights (N each),
  /// then kp_roll, kd_roll, kp_pitch, kd_pitch.  Size 6N + 4.
  std::vector<double> Flatten() const;
  /// Inverse of Flatten(); throws Error unless theta.size() == FlatSize().  Values are taken
  /// as they are: negative ones (exploration noise) make IsValid() false, so clip in the
  /// learner, or clamp the evaluated gains at 0 in the controller.
  void Unflatten(const std::vector<double>& theta);
  int FlatSize() const { return 6 * n_bases() + 4; }
  /// One name per Flatten() entry ("kp_haa[0]", …, "kd_pitch").
  std::vector<std::string> FlatNames() const;

  /// JSON fields: "kp_haa" … "kd_kfe" (weight lists, N each) and the four trunk gains.  The
  /// basis width ι is not a field: it is fixed when the policy is built (RcfDefaults).
  template <class V>
  void VisitFields(V& v) {
    VisitWeights(v, "kp_haa", &kp[kHAA], "Nm/rad, HAA stiffness weights over the gait phase");
    VisitWeights(v, "kp_hfe", &kp[kHFE], "Nm/rad, HFE stiffness weights over the gait phase");
    VisitWeights(v, "kp_kfe", &kp[kKFE], "Nm/rad, KFE stiffness weights over the gait phase");
    VisitWeights(v, "kd_haa", &kd[kHAA], "Nm s/rad, HAA damping weights over the gait phase");
    VisitWeights(v, "kd_hfe", &kd[kHFE], "Nm s/rad, HFE damping weights over the gait phase");
    VisitWeights(v, "kd_kfe", &kd[kKFE], "Nm s/rad, KFE damping weights over the gait phase");
    v("kp_roll", kp_roll, "Nm/rad, trunk roll stiffness");
    v("kd_roll", kd_roll, "Nm s/rad, trunk roll damping");
    v("kp_pitch", kp_pitch, "Nm/rad, trunk pitch stiffness");
    v("kd_pitch", kd_pitch, "Nm s/rad, trunk pitch damping");
  }
  /// False (naming the field) for non-finite or negative values, weight lists of different
  /// lengths or fewer than 2 entries, or gains whose ι differ.
  bool IsValid(std::string* why) const;

 private:
  struct Uninitialised {};
  explicit GainPolicy(Uninitialised) {}
  // Exposes a gain's weights as a std::vector<double> field.  The visitor may resize the
  // vector (FromJson); the gain then takes the new N with its own ι.
  template <class V>
  static void VisitWeights(V& v, const char* name, PhaseScheduledGain* g, const char* doc) {
    std::vector<double> w = g->weights();
    v(name, w, doc);
    if (w != g->weights()) *g = PhaseScheduledGain(w, g->intersection());
  }
};

}  // namespace gaitlab
