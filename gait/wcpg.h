// Workspace central pattern generator (WCPG, Barasuol et al. 2013): the foot trajectories of the
// trot controller.
//
// Per leg, a two-dimensional limit-cycle oscillator (the "primitive") lives in the horizontal
// frame H (x forward along the walking direction, z up, gravity-aligned) relative to the leg's
// origin O (the nominal foot position under the hip).  It is integrated in normalised
// coordinates u = x / (L/2), w = z / H, where the limit cycle is the unit circle:
//
//     r²  = u² + w²
//     u̇   = α (1 − r²) u + ω w
//     ẇ   = γ (1 − r²) w − ω u + k_coup c_i            (c_i: coupling, below)
//     ω   = ω_sw σ(b_p w) + ω_st σ(−b_p w),        σ(s) = 1 / (1 + e^(−s))
//
// This is the Barasuol oscillator divided through by (L/2, H) (so L may be zero or negative);
// on the cycle the point turns clockwise in the (u, w) plane at ω.  Its upper half (w > 0) is
// the swing, travelling forward from lift-off (u, w) = (−1, 0) to touch-down (+1, 0); the lower
// half is the stance.  The sigmoid switch makes the stance half run at ω_st and the swing half
// at ω_sw: that is how the duty factor is produced.
//
// Coupling.  Barasuol/Righetti couple the legs through c_i = Σ_j K_ij w_j with K_ij = +1 for
// legs in phase and −1 for legs half a stride apart (the coupling matrix; leg order LF, RF, LH,
// RH).  That term does not vanish on the locked gait (for a trot it adds 3 w_i, which inflates
// the ellipse and slows the stride by a few per cent at k_coup = 0.5–2), and for d ≠ 0.5 legs
// half a stride apart do not have opposite w, which bends the orbit.  Here each leg is pulled
// toward the value its neighbours predict for it:
//
//     c_i = Σ_{j≠i} ( r_j W(φ_j − Δ_ij) − w_i ),      Δ_ij = ψ_j − ψ_i,
//
// where W(φ) is w on the calibrated unit cycle at phase φ, r_j = |(u_j, w_j)| and ψ the gait's
// phase offsets (GaitPhaseOffsets).  At d = 0.5, W(φ − π) = −W(φ) and this is exactly
// Σ_j K_ij w_j − 3 w_i with K_ij = cos Δ_ij, i.e. the Barasuol term made diffusive; for any d it
// vanishes on the locked pattern, so the gait keeps exactly H, L, f and d while locked, and it
// scales with the neighbours' amplitude during start-up like the original.  The same law with
// quarter-stride offsets gives the walk.
//
// The primitive only keeps time.  The foot command is the output of a nonlinear filter
// X_f = p_OF_H (foot relative to the origin, in H):
//
//     Ẋ_f = s (Ẋ_p + k_c (X_p − X_f)) − (1 − s) (v_st, 0, 0),     s = σ(b_f (w − w_td))
//
// with X_p = (u L/2, 0, w H) the primitive point.  In swing (s → 1) X_f follows the upper
// half-ellipse (k_c pulls it back onto the ellipse after lift-off); in stance (s → 0) it moves
// in a straight line at the constant ground speed −v_st, whatever the lower half of the
// primitive does.  Every component of Ẋ_f is saturated at ±max_rate.  w_td is the touch-down
// level (0 nominally); see "Touch-down adaptation" below.
//
// ---------------------------------------------------------------------------------------------
// How H, L, d, f and V are resolved (tuning note)
//
// The five WCPG parameters of Pontón et al. 2014 are not independent for a closed foot path:
// a stance of duration d/f that covers the stroke L moves the foot at L·f/d.  The RCF removes
// one of them by setting L = V·d/f.  Here, since the learner perturbs all five independently:
//
//   * f and d set the timing, exactly: stride period 1/f, stance duration d/f.  (ω_st and ω_sw
//     are calibrated against the finite sigmoid sharpness b_p so that this holds on the limit
//     cycle, not just for b_p → ∞.)
//   * H and L set the shape, exactly: a swing half-ellipse of height H and length L, and a
//     stance line of length L from x = +L/2 (touch-down) to −L/2 (lift-off).
//   * The stance line is therefore traced at v_st = L·f/d (StanceSpeed()), which is the body
//     speed the legs impose when the feet do not slip.
//   * V is the commanded body speed.  It does not move the feet; the controller uses it as the
//     trunk's velocity reference (e.g. the Fx damping term of the RCF trunk controller) and the
//     cost uses it as the target.  Consistent parameters have L = V·d/f, and then the stance
//     line runs at exactly −V.  When L ≠ V·d/f the legs and the trunk reference disagree by
//     V − L·f/d; the robot then slips or is dragged, which the learner sees in its cost.
//   * L_from_V = true restores the RCF rule: L is ignored and taken as V·d/f.
//
// To walk faster: raise L (longer strides) or f (quicker strides) or lower d; keep L = V·d/f.
// L = 0 steps in place; a negative L walks backward.
//
// ---------------------------------------------------------------------------------------------
// Phase convention (shared with PhaseEstimator and the phase-scheduled gains)
//
//   φ ∈ [0, 2π), 0 = touch-down, stance φ ∈ [0, 2πd), lift-off at φ = 2πd, swing [2πd, 2π).
//
// φ is the *time-uniform* phase of the primitive: the angle of (u, w) on the cycle mapped
// through the calibrated time profile, so on the limit cycle φ̇ = 2πf exactly, in stance and
// in swing alike.  Phase(leg) is the WCPG's own phase; touch-down events do not move it.
//
// ---------------------------------------------------------------------------------------------
// Touch-down adaptation (adapt_touchdown = true; notes §2.5, "walk adaptation")
//
// The controller passes each leg's measured contact to Step().  With adaptation on, stance
// begins at the measured touch-down instead of the nominal one:
//   * after the swing apex the touch-down level is lowered to w_td = −2 ("swing until contact");
//   * a contact while the primitive is on the forward half (u > 0) with w ≤ td_window sets
//     w_td = w: the filter switches to the stance line at once (early touch-down);
//   * if no contact has come by w ≤ −td_search_depth (u > 0), w_td = w: forced stance, so a foot
//     that stepped into a hole searches at most td_search_depth·H below the nominal ground;
//   * after the bottom of the cycle w_td is raised back to min(w_td, 0), so lift-off happens no
//     later than nominally and without a jump in the command.
// The primitive and φ are not reset: the oscillators keep the gait's timing and the coupling,
// only the foot command and the stance flag follow the contacts.  With adaptation off the
// contacts are ignored and the output is the nominal half-ellipse / line.
//
// Start-up: Reset() puts the primitives at the RCF initial conditions (amplitude 1e-3; LF just
// inside stance, the other legs at their pattern phase: for the trot RH with LF, RF and LH half a
// stride later); the amplitude grows to the cycle in ≈ ln(1000)/α ≈ 0.2 s and the
// coupling sets the pattern within a few strides.  The stance line runs at full v_st from the
// first tick, so ramp L (or V with L_from_V) from 0 when starting a robot from rest.
//
// Output notes.  At lift-off and touch-down the half-ellipse meets the line with a vertical
// tangent; the filter rounds that corner over a few ms, so |a_OF_H| peaks there, higher for a
// stiffer filter (larger b_f; measured peaks in the README).  Feeding that peak into inverse
// dynamics gives a short torque spike; low-pass or clamp the feed-forward acceleration if it
// matters.  Cost grows with the filter sub-steps (README); SetParams() recalibrates only when d
// or b_p change.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "lib/error.h"

namespace gaitlab {

constexpr int kNumLegs = 4;  ///< legs in the order LF, RF, LH, RH
/// "LF", "RF", "LH", "RH".
const char* LegName(int leg);

/// Gait patterns of the coupling matrix.
enum class Gait { kTrot, kPace, kBound, kWalk };
/// Parses "trot", "pace", "bound", "walk"; throws Error naming `field` otherwise.
Gait ParseGait(const std::string& name, const std::string& field = "gait");
const char* GaitName(Gait gait);

/// The phase of each leg relative to LF (rad, in [0, 2π)) that the network locks to:
///   trot  {0, π, π, 0}        LF–RH and RF–LH in phase, the two pairs half a stride apart;
///   pace  {0, π, 0, π}        left legs together, right legs together;
///   bound {0, 0, π, π}        front legs together, hind legs together;
///   walk  {0, π, 3π/2, π/2}   four beats, lateral sequence LH, LF, RH, RF.
std::array<double, kNumLegs> GaitPhaseOffsets(Gait gait);

using CouplingMatrix = std::array<std::array<double, kNumLegs>, kNumLegs>;
/// The coupling matrix of the network as target phase differences Δ_ij = ψ_j − ψ_i (rad,
/// wrapped to [0, 2π)).  cos Δ_ij is the signed Barasuol matrix: trot
/// [[0,−1,−1,1],[−1,0,1,−1],[−1,1,0,−1],[1,−1,−1,0]] (zero diagonal); the walk's quarter-stride
/// pairs have cos Δ = 0 and are set by the phase differences alone.
CouplingMatrix GaitCoupling(Gait gait);
/// cos Δ_ij with zero diagonal: the signed ±1 (0 for quarter offsets) Barasuol coupling matrix.
CouplingMatrix SignedCoupling(Gait gait);

/// Parameters of the WCPG.  The first five are the learned ones (Pontón et al. 2014); the rest
/// are the oscillator constants with the RCF controller's values (notes §2.6). Field docs
/// (units, meaning): VisitFields, which --help and errors print.
struct WcpgParams {
  double H = 0.12;
  double L = 0.20;
  double d = 0.40;
  double f = 1.90;
  double V = 0.95;
  bool L_from_V = false;
  std::string gait = "trot";
  double k_coup = 0.5;
  double alpha = 40.0;
  double gamma = 40.0;
  double b_p = 50.0;
  double b_f = 50.0;
  double k_c = 60.0;
  double max_rate = 10.0;
  int substeps = 20;
  bool adapt_touchdown = false;
  double td_window = 0.7;
  double td_search_depth = 0.4;

  template <class Visitor>
  void VisitFields(Visitor& v) {
    v("H", H, "m, step height: apex of the swing half-ellipse above the origin");
    v("L", L, "m, step length (stance stroke, swing ellipse length; <0 walks backward)");
    v("d", d, "duty factor, stance time / stride time, in (0, 1)");
    v("f", f, "Hz, stride frequency");
    v("V", V, "m/s, commanded body speed (the feet move at L*f/d in stance)");
    v("L_from_V", L_from_V, "ignore L and use the RCF rule L = V*d/f");
    v("gait", gait, "coupling pattern: trot, pace, bound or walk");
    v("k_coup", k_coup, "1/s, coupling strength Kcoup (RCF 0.5; running trot 0.25)");
    v("alpha", alpha, "1/s, primitive convergence rate along x");
    v("gamma", gamma, "1/s, primitive convergence rate along z");
    v("b_p", b_p, "sharpness of the stance/swing frequency switch (per unit w)");
    v("b_f", b_f, "sharpness of the output filter's stance/swing switch");
    v("k_c", k_c, "1/s, rate at which the swing output is pulled onto the ellipse");
    v("max_rate", max_rate, "m/s, saturation of each output velocity component");
    v("substeps", substeps, "integration sub-steps per Step() (trapezoidal rule)");
    v("adapt_touchdown", adapt_touchdown, "start stance at measured contact (see header notes)");
    v("td_window", td_window, "early touch-down accepted below this height, fraction of H");
    v("td_search_depth", td_search_depth, "forced stance this far below the origin, fraction of H");
  }
  /// False (with the offending field named in *why) for NaN/inf values, H ≤ 0, d ∉ (0, 1),
  /// f ≤ 0, non-positive rates, substeps ∉ [1, 1000], an unknown gait.
  bool IsValid(std::string* why) const;
  /// Throws Error naming the field unless IsValid().
  void Validate() const;

  /// The step length actually used: V·d/f if L_from_V, else L.
  double EffectiveL() const { return L_from_V ? V * d / f : L; }
  /// m/s, foot speed along the stance line: EffectiveL()·f/d (= V when consistent).
  double StanceSpeed() const { return EffectiveL() * f / d; }
};

/// The RCF running-trot schedule (notes §2.6, profiles 1–8) for a commanded speed: H, f and d
/// interpolated linearly in speed (held constant outside 0.25–2.0 m/s), V = speed and the
/// consistent L = V·d/f.  The oscillator constants are those of `base`.
WcpgParams RcfTrotParams(double speed, const WcpgParams& base = {});

/// The command for one foot at one tick.  p_OF_H: from the leg's origin O to the foot F,
/// expressed in the horizontal frame H (x forward, y left, z up); y is always 0.
struct FootCommand {
  Eigen::Vector3d p_OF_H = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_OF_H = Eigen::Vector3d::Zero();  ///< m/s, time derivative of p_OF_H
  Eigen::Vector3d a_OF_H = Eigen::Vector3d::Zero();  ///< m/s², time derivative of v_OF_H
  bool stance = false;  ///< the filter is on the stance line (the foot should carry load)
  double phase = 0;     ///< rad in [0, 2π), the WCPG phase of this leg (convention above)
};

/// The oscillator network and output filters of the four legs.  One instance per rollout
/// (all state is here); Step() does not allocate and is safe to call every control tick.
class Wcpg {
 public:
  /// Validates `params` (throws Error naming the field) and calls Reset().
  explicit Wcpg(const WcpgParams& params = {});

  /// Changes the parameters without touching the state (the primitives are normalised, so the
  /// swing output re-converges smoothly through the filter).  Throws Error naming the field.
  void SetParams(const WcpgParams& params);
  const WcpgParams& params() const { return params_; }

  /// The RCF initial conditions (see header notes); outputs at the origin, t = 0.
  void Reset();

  /// Advances the network by dt seconds (> 0) in params().substeps trapezoidal sub-steps.
  /// `contact` (measured contact per leg) is used only with adapt_touchdown.
  void Step(double dt, const std::array<bool, kNumLegs>& contact = {});

  /// The foot command of `leg` (0..3, LF, RF, LH, RH) after the last Step().
  const FootCommand& foot(int leg) const { return foot_[leg]; }
  /// The WCPG's own phase of `leg`, rad in [0, 2π).
  double Phase(int leg) const { return foot_[leg].phase; }
  /// Normalised primitive state (u, w) of `leg`; on the cycle u² + w² = 1.
  Eigen::Vector2d Primitive(int leg) const { return {u_[leg], w_[leg]}; }
  /// Normalised touch-down level w_td of `leg` (0 unless adapt_touchdown).
  double TouchdownLevel(int leg) const { return w_td_[leg]; }
  double time() const { return t_; }  ///< s since Reset()

  /// rad/s, angular rates of the primitive in stance and swing after calibration.
  double OmegaStance() const { return omega_st_; }
  double OmegaSwing() const { return omega_sw_; }

  /// Maps a primitive angle β (rad, clockwise from touch-down: (u, w) = (cos β, −sin β)) to the
  /// time-uniform phase φ, for the current d and b_p.
  double PhaseOfAngle(double beta) const;
  /// The inverse: β in [0, 2π) for a phase φ.
  double AngleOfPhase(double phi) const;

 private:
  using LegArray = std::array<double, kNumLegs>;
  struct Deriv {
    LegArray du, dw, dx, dz;
  };
  void Derivatives(const LegArray& u, const LegArray& w, const LegArray& x, const LegArray& z,
                   Deriv* out) const;
  // Coupling c_i (and, if dc != nullptr, its time derivative given du, dw).
  void Coupling(const LegArray& u, const LegArray& w, LegArray* c, const LegArray* du = nullptr,
                const LegArray* dw = nullptr, LegArray* dc = nullptr) const;
  double PhaseSlope(double beta) const;  // dφ/dβ
  void CycleW(double phi, double* w, double* dw_dphi) const;  // W(φ), W'(φ)
  void Calibrate();
  void UpdateOutputs();
  void AdaptTouchdown(const std::array<bool, kNumLegs>& contact);
  void InitTouchdownModes();

  WcpgParams params_;
  Gait gait_ = Gait::kTrot;
  CouplingMatrix delta_{};  // Δ_ij
  double half_L_ = 0, v_st_ = 0;  // m, m/s
  // Calibration (depends on d and b_p only; f scales it).
  double calib_d_ = -1, calib_bp_ = -1;
  double kappa_st_ = 1, kappa_sw_ = 1;  // ω = κ·(nominal rate) at f = 1 Hz
  double omega_st_ = 0, omega_sw_ = 0;  // rad/s
  static constexpr int kTable = 1024;
  std::array<double, kTable + 1> phase_table_{};  // φ at β = 2πk/kTable
  std::array<double, kTable + 1> w_table_{};      // W = w on the unit cycle at φ = 2πk/kTable
  // State.
  double t_ = 0;
  std::array<double, kNumLegs> u_{}, w_{}, x_{}, z_{}, w_td_{};
  // adapt_touchdown: stance, swing before the apex, swing after the apex (waiting for contact).
  enum class TdMode { kStance, kLift, kArmed };
  std::array<TdMode, kNumLegs> td_mode_{};
  std::array<FootCommand, kNumLegs> foot_{};
  // The derivatives at the current state, from UpdateOutputs: the next Step's first stage
  // (until SetParams changes what they depend on).
  Deriv d_now_{};
  bool d_now_valid_ = false;
};

}  // namespace gaitlab
