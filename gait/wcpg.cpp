#include "gait/wcpg.h"
#include "lib/math.h"

#include <algorithm>
#include <cmath>

namespace gaitlab {
namespace {


// Logistic function 1 / (1 + e^(−s)); saturates cleanly for large |s|.
inline double Sigmoid(double s) { return 1.0 / (1.0 + std::exp(-s)); }

inline double Clamp(double v, double limit) { return std::max(-limit, std::min(limit, v)); }


}  // namespace

const char* LegName(int leg) {
  static const char* const kNames[kNumLegs] = {"LF", "RF", "LH", "RH"};
  return (leg >= 0 && leg < kNumLegs) ? kNames[leg] : "?";
}

Gait ParseGait(const std::string& name, const std::string& field) {
  if (name == "trot") return Gait::kTrot;
  if (name == "pace") return Gait::kPace;
  if (name == "bound") return Gait::kBound;
  if (name == "walk") return Gait::kWalk;
  throw Error(field + ": unknown gait '" + name + "' (trot, pace, bound, walk)");
}

const char* GaitName(Gait gait) {
  switch (gait) {
    case Gait::kTrot: return "trot";
    case Gait::kPace: return "pace";
    case Gait::kBound: return "bound";
    case Gait::kWalk: return "walk";
  }
  return "?";
}

std::array<double, kNumLegs> GaitPhaseOffsets(Gait gait) {
  switch (gait) {
    case Gait::kTrot: return {0, kPi, kPi, 0};
    case Gait::kPace: return {0, kPi, 0, kPi};
    case Gait::kBound: return {0, 0, kPi, kPi};
    case Gait::kWalk: return {0, kPi, 1.5 * kPi, 0.5 * kPi};
  }
  return {};
}

CouplingMatrix GaitCoupling(Gait gait) {
  const auto psi = GaitPhaseOffsets(gait);
  CouplingMatrix delta{};
  for (int i = 0; i < kNumLegs; ++i)
    for (int j = 0; j < kNumLegs; ++j) delta[i][j] = WrapTwoPi(psi[j] - psi[i]);
  return delta;
}

CouplingMatrix SignedCoupling(Gait gait) {
  const auto delta = GaitCoupling(gait);
  CouplingMatrix k{};
  for (int i = 0; i < kNumLegs; ++i)
    for (int j = 0; j < kNumLegs; ++j)
      k[i][j] = i == j ? 0.0 : std::round(std::cos(delta[i][j]) * 1e12) / 1e12 + 0.0;
  return k;
}

bool WcpgParams::IsValid(std::string* why) const {
  auto finite = [](double v) { return std::isfinite(v); };
  const std::pair<const char*, double> all[] = {
      {"H", H},         {"L", L},         {"d", d},         {"f", f},
      {"V", V},         {"k_coup", k_coup}, {"alpha", alpha}, {"gamma", gamma},
      {"b_p", b_p},     {"b_f", b_f},     {"k_c", k_c},     {"max_rate", max_rate},
      {"td_window", td_window}, {"td_search_depth", td_search_depth}};
  for (const auto& [name, value] : all)
    if (!finite(value)) return Fail(why, std::string(name) + " must be finite");
  if (!(H > 0)) return Fail(why, "H must be > 0 m (step height)");
  if (!(d > 0 && d < 1)) return Fail(why, "d must lie in (0, 1) (duty factor)");
  if (!(f > 0)) return Fail(why, "f must be > 0 Hz (stride frequency)");
  if (!(k_coup >= 0)) return Fail(why, "k_coup must be >= 0");
  if (!(alpha > 0)) return Fail(why, "alpha must be > 0 1/s");
  if (!(gamma > 0)) return Fail(why, "gamma must be > 0 1/s");
  if (!(b_p > 0)) return Fail(why, "b_p must be > 0");
  if (!(b_f > 0)) return Fail(why, "b_f must be > 0");
  if (!(k_c >= 0)) return Fail(why, "k_c must be >= 0 1/s");
  if (!(max_rate > 0)) return Fail(why, "max_rate must be > 0 m/s");
  if (substeps < 1 || substeps > 1000) return Fail(why, "substeps must lie in [1, 1000]");
  if (!(td_window > 0 && td_window <= 1)) return Fail(why, "td_window must lie in (0, 1]");
  if (!(td_search_depth >= 0 && td_search_depth <= 0.9))
    return Fail(why, "td_search_depth must lie in [0, 0.9]");
  if (gait != "trot" && gait != "pace" && gait != "bound" && gait != "walk")
    return Fail(why, "gait must be trot, pace, bound or walk, not '" + gait + "'");
  if (!finite(EffectiveL())) return Fail(why, "L (= V*d/f) must be finite");
  return true;
}

void WcpgParams::Validate() const {
  std::string why;
  if (!IsValid(&why)) throw Error("invalid WCPG parameter: " + why);
}

WcpgParams RcfTrotParams(double speed, const WcpgParams& base) {
  Require(std::isfinite(speed) && speed >= 0, "RcfTrotParams: speed must be >= 0 m/s");
  // RCF running-trot profiles 1-8: speed (m/s), f (Hz), d.  H is 0.12 m throughout.
  struct Row { double v, f, d; };
  static const Row kRows[] = {{0.25, 1.92, 0.45}, {0.50, 1.90, 0.45}, {0.75, 1.90, 0.40},
                              {1.00, 1.90, 0.40}, {1.25, 2.00, 0.40}, {1.50, 2.00, 0.40},
                              {1.75, 2.05, 0.40}, {2.00, 2.20, 0.35}};
  constexpr int kN = sizeof(kRows) / sizeof(kRows[0]);
  WcpgParams p = base;
  p.H = 0.12;
  if (speed <= kRows[0].v) {
    p.f = kRows[0].f;
    p.d = kRows[0].d;
  } else if (speed >= kRows[kN - 1].v) {
    p.f = kRows[kN - 1].f;
    p.d = kRows[kN - 1].d;
  } else {
    int i = 0;
    while (kRows[i + 1].v < speed) ++i;
    const double s = (speed - kRows[i].v) / (kRows[i + 1].v - kRows[i].v);
    p.f = kRows[i].f + s * (kRows[i + 1].f - kRows[i].f);
    p.d = kRows[i].d + s * (kRows[i + 1].d - kRows[i].d);
  }
  p.V = speed;
  p.L = speed * p.d / p.f;
  p.L_from_V = false;
  p.Validate();
  return p;
}

// ---------------------------------------------------------------------------------------------

Wcpg::Wcpg(const WcpgParams& params) {
  SetParams(params);
  Reset();
}

void Wcpg::SetParams(const WcpgParams& params) {
  params.Validate();
  const bool adapt_was = params_.adapt_touchdown;
  params_ = params;
  gait_ = ParseGait(params_.gait);
  delta_ = GaitCoupling(gait_);
  half_L_ = 0.5 * params_.EffectiveL();
  v_st_ = params_.StanceSpeed();
  if (params_.d != calib_d_ || params_.b_p != calib_bp_) Calibrate();
  omega_st_ = kappa_st_ * kPi * params_.f / params_.d;
  omega_sw_ = kappa_sw_ * kPi * params_.f / (1 - params_.d);
  if (params_.adapt_touchdown != adapt_was) InitTouchdownModes();
  d_now_valid_ = false;
}

// Finds ω_st, ω_sw (as factors κ on the sharp-switch values πf/d and πf/(1−d)) such that, on
// the unit circle, the lower half takes exactly d/f and the whole circle 1/f despite the
// smooth frequency switch, and tabulates the time-uniform phase φ(β).  Works at f = 1 Hz:
// every time scales with 1/f.
void Wcpg::Calibrate() {
  const double d = params_.d, bp = params_.b_p;
  // Sub-intervals per table cell: resolve the switch (width ≈ 1/b_p in β) with ≥ 5 points.
  const int per_cell = std::max(2, 2 * static_cast<int>(std::ceil(kTwoPi * bp / (5.0 * kTable) / 2)));
  const int n_half = kTable / 2;  // table cells per half circle
  const double hb = kTwoPi / (kTable * per_cell);
  auto dt_dbeta = [&](double beta, double om_st, double om_sw) {
    const double sp = Sigmoid(-bp * std::sin(beta));  // w = −sin β
    return 1.0 / (om_sw * sp + om_st * (1 - sp));
  };
  // Simpson over one table cell.
  auto cell_time = [&](int k, double om_st, double om_sw) {
    const double b0 = kTwoPi * k / kTable;
    double s = dt_dbeta(b0, om_st, om_sw) + dt_dbeta(b0 + per_cell * hb, om_st, om_sw);
    for (int j = 1; j < per_cell; ++j) s += (j % 2 ? 4 : 2) * dt_dbeta(b0 + j * hb, om_st, om_sw);
    return s * hb / 3;
  };
  double kst = 1, ksw = 1;
  for (int it = 0; it < 50; ++it) {
    const double om_st = kst * kPi / d, om_sw = ksw * kPi / (1 - d);
    double t_st = 0, t_sw = 0;
    for (int k = 0; k < n_half; ++k) t_st += cell_time(k, om_st, om_sw);
    for (int k = n_half; k < kTable; ++k) t_sw += cell_time(k, om_st, om_sw);
    const double e_st = t_st / d, e_sw = t_sw / (1 - d);
    kst *= e_st;
    ksw *= e_sw;
    if (std::abs(e_st - 1) < 1e-13 && std::abs(e_sw - 1) < 1e-13) break;
  }
  const double om_st = kst * kPi / d, om_sw = ksw * kPi / (1 - d);
  double t = 0;
  phase_table_[0] = 0;
  for (int k = 0; k < kTable; ++k) {
    t += cell_time(k, om_st, om_sw);
    phase_table_[k + 1] = kTwoPi * t;  // period is 1 s at f = 1 Hz
  }
  const double total = phase_table_[kTable];
  for (double& p : phase_table_) p *= kTwoPi / total;  // remove the last rounding error
  // Invert the (monotone) phase table: W(φ) = −sin β(φ) at φ = 2πk/kTable.
  int m = 0;
  for (int k = 0; k <= kTable; ++k) {
    const double phi = kTwoPi * k / kTable;
    while (m < kTable - 1 && phase_table_[m + 1] <= phi) ++m;
    const double span = phase_table_[m + 1] - phase_table_[m];
    const double a = span > 0 ? std::min(1.0, std::max(0.0, (phi - phase_table_[m]) / span)) : 0;
    w_table_[k] = -std::sin(kTwoPi * (m + a) / kTable);
  }
  kappa_st_ = kst;
  kappa_sw_ = ksw;
  calib_d_ = d;
  calib_bp_ = bp;
}

double Wcpg::PhaseOfAngle(double beta) const {
  const double s = WrapTwoPi(beta) / kTwoPi * kTable;
  const int k = std::min(kTable - 1, static_cast<int>(s));
  const double a = s - k;
  return WrapTwoPi(phase_table_[k] + a * (phase_table_[k + 1] - phase_table_[k]));
}

double Wcpg::PhaseSlope(double beta) const {
  const double s = WrapTwoPi(beta) / kTwoPi * kTable;
  const int k = std::min(kTable - 1, static_cast<int>(s));
  return (phase_table_[k + 1] - phase_table_[k]) * kTable / kTwoPi;
}

void Wcpg::CycleW(double phi, double* w, double* dw_dphi) const {
  const double s = WrapTwoPi(phi) / kTwoPi * kTable;
  const int k = std::min(kTable - 1, static_cast<int>(s));
  const double a = s - k;
  *w = w_table_[k] + a * (w_table_[k + 1] - w_table_[k]);
  if (dw_dphi) *dw_dphi = (w_table_[k + 1] - w_table_[k]) * kTable / kTwoPi;
}

void Wcpg::Coupling(const LegArray& u, const LegArray& w, LegArray* c, const LegArray* du,
                    const LegArray* dw, LegArray* dc) const {
  LegArray r, phi, dr, dphi;
  for (int j = 0; j < kNumLegs; ++j) {
    r[j] = std::sqrt(u[j] * u[j] + w[j] * w[j]);
    const double beta = std::atan2(-w[j], u[j]);
    phi[j] = PhaseOfAngle(beta);
    if (dc) {
      const double r2 = r[j] * r[j];
      dr[j] = r[j] > 0 ? (u[j] * (*du)[j] + w[j] * (*dw)[j]) / r[j] : 0;
      dphi[j] = r2 > 0 ? PhaseSlope(beta) * (w[j] * (*du)[j] - u[j] * (*dw)[j]) / r2 : 0;
    }
  }
  for (int i = 0; i < kNumLegs; ++i) {
    double sum = 0, dsum = 0;
    for (int j = 0; j < kNumLegs; ++j) {
      if (j == i) continue;
      double wt, dwt;
      CycleW(phi[j] - delta_[i][j], &wt, &dwt);
      sum += r[j] * wt - w[i];
      if (dc) dsum += dr[j] * wt + r[j] * dwt * dphi[j] - (*dw)[i];
    }
    (*c)[i] = sum;
    if (dc) (*dc)[i] = dsum;
  }
}

void Wcpg::Reset() {
  // RCF initial conditions: LF just inside the stance half at (u, w) = (ε, −ε); every other leg
  // at the same small amplitude at its pattern phase (for a trot at d = 0.5 this is the RCF's
  // RF = LH = (−ε, ε)).  Placing by phase keeps pace and bound out of the trot's invariant set.
  constexpr double kEps = 1e-3;
  const auto psi = GaitPhaseOffsets(gait_);
  const double phi_lf = PhaseOfAngle(0.25 * kPi);
  for (int i = 0; i < kNumLegs; ++i) {
    const double beta = AngleOfPhase(phi_lf + psi[i]);
    u_[i] = std::sqrt(2.0) * kEps * std::cos(beta);
    w_[i] = -std::sqrt(2.0) * kEps * std::sin(beta);
    x_[i] = 0;
    z_[i] = 0;
    w_td_[i] = 0;
  }
  t_ = 0;
  InitTouchdownModes();
  UpdateOutputs();
}

double Wcpg::AngleOfPhase(double phi) const {
  phi = WrapTwoPi(phi);
  const auto it = std::upper_bound(phase_table_.begin(), phase_table_.end(), phi);
  const int k = std::max(0, std::min(kTable - 1, static_cast<int>(it - phase_table_.begin()) - 1));
  const double span = phase_table_[k + 1] - phase_table_[k];
  const double a = span > 0 ? std::min(1.0, std::max(0.0, (phi - phase_table_[k]) / span)) : 0;
  return kTwoPi * (k + a) / kTable;
}

void Wcpg::InitTouchdownModes() {
  for (int i = 0; i < kNumLegs; ++i) {
    w_td_[i] = 0;
    if (w_[i] < 0)
      td_mode_[i] = TdMode::kStance;
    else
      td_mode_[i] = u_[i] < 0 ? TdMode::kLift : TdMode::kArmed;
    if (params_.adapt_touchdown && td_mode_[i] == TdMode::kArmed) w_td_[i] = -2;
  }
}

void Wcpg::Derivatives(const LegArray& u, const LegArray& w, const LegArray& x, const LegArray& z,
                       Deriv* out) const {
  const WcpgParams& p = params_;
  LegArray c;
  Coupling(u, w, &c);
  for (int i = 0; i < kNumLegs; ++i) {
    const double r2 = u[i] * u[i] + w[i] * w[i];
    const double sp = Sigmoid(p.b_p * w[i]);
    const double om = omega_sw_ * sp + omega_st_ * (1 - sp);
    const double du = p.alpha * (1 - r2) * u[i] + om * w[i];
    const double dw = p.gamma * (1 - r2) * w[i] - om * u[i] + p.k_coup * c[i];
    const double s = Sigmoid(p.b_f * (w[i] - w_td_[i]));
    out->du[i] = du;
    out->dw[i] = dw;
    out->dx[i] = Clamp(s * (half_L_ * du + p.k_c * (half_L_ * u[i] - x[i])) - (1 - s) * v_st_,
                       p.max_rate);
    out->dz[i] = Clamp(s * (p.H * dw + p.k_c * (p.H * w[i] - z[i])), p.max_rate);
  }
}

void Wcpg::Step(double dt, const std::array<bool, kNumLegs>& contact) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("Wcpg::Step: dt must be > 0 s");
  const double h = dt / params_.substeps;
  Deriv k1, k2;
  LegArray u1, w1, x1, z1;
  for (int n = 0; n < params_.substeps; ++n) {
    if (n == 0 && d_now_valid_) {
      k1 = d_now_;
    } else {
      Derivatives(u_, w_, x_, z_, &k1);
    }
    for (int i = 0; i < kNumLegs; ++i) {
      u1[i] = u_[i] + h * k1.du[i];
      w1[i] = w_[i] + h * k1.dw[i];
      x1[i] = x_[i] + h * k1.dx[i];
      z1[i] = z_[i] + h * k1.dz[i];
    }
    Derivatives(u1, w1, x1, z1, &k2);
    for (int i = 0; i < kNumLegs; ++i) {
      u_[i] += 0.5 * h * (k1.du[i] + k2.du[i]);
      w_[i] += 0.5 * h * (k1.dw[i] + k2.dw[i]);
      x_[i] += 0.5 * h * (k1.dx[i] + k2.dx[i]);
      z_[i] += 0.5 * h * (k1.dz[i] + k2.dz[i]);
    }
  }
  t_ += dt;
  if (params_.adapt_touchdown) AdaptTouchdown(contact);
  UpdateOutputs();
}

void Wcpg::AdaptTouchdown(const std::array<bool, kNumLegs>& contact) {
  const WcpgParams& p = params_;
  for (int i = 0; i < kNumLegs; ++i) {
    const double u = u_[i], w = w_[i];
    switch (td_mode_[i]) {
      case TdMode::kStance:
        // Past the bottom of the cycle: lift off no later than nominally.
        if (u < 0) {
          w_td_[i] = std::min(w_td_[i], 0.0);
          if (w > w_td_[i]) td_mode_[i] = TdMode::kLift;
        }
        break;
      case TdMode::kLift:
        // Past the apex: wait for the contact (the filter is already in swing, s ≈ 1).
        if (u >= 0 && w > 0) {
          w_td_[i] = -2;
          td_mode_[i] = TdMode::kArmed;
        }
        break;
      case TdMode::kArmed:
        if ((contact[i] && u > 0 && w <= p.td_window) || w <= -p.td_search_depth || u < 0) {
          w_td_[i] = w;
          td_mode_[i] = TdMode::kStance;
        }
        break;
    }
  }
}

// Velocity from the filter equation; acceleration by differentiating it analytically along the
// flow (σ' = σ(1 − σ), ω̇ from the switch, ċ from the other legs' ẇ).
void Wcpg::UpdateOutputs() {
  const WcpgParams& p = params_;
  Deriv& d1 = d_now_;
  Derivatives(u_, w_, x_, z_, &d1);
  d_now_valid_ = true;
  LegArray c, dc;
  Coupling(u_, w_, &c, &d1.du, &d1.dw, &dc);
  for (int i = 0; i < kNumLegs; ++i) {
    const double u = u_[i], w = w_[i], du = d1.du[i], dw = d1.dw[i];
    const double r2 = u * u + w * w, dr2 = 2 * (u * du + w * dw);
    const double sp = Sigmoid(p.b_p * w);
    const double om = omega_sw_ * sp + omega_st_ * (1 - sp);
    const double dom = (omega_sw_ - omega_st_) * p.b_p * sp * (1 - sp) * dw;
    const double ddu = p.alpha * ((1 - r2) * du - dr2 * u) + dom * w + om * dw;
    const double ddw = p.gamma * ((1 - r2) * dw - dr2 * w) - dom * u - om * du + p.k_coup * dc[i];
    const double s = Sigmoid(p.b_f * (w - w_td_[i]));
    const double ds = p.b_f * s * (1 - s) * dw;
    const double vx = d1.dx[i], vz = d1.dz[i];
    // Unsaturated filter velocities and their derivatives.
    const double gx = half_L_ * du + p.k_c * (half_L_ * u - x_[i]);
    const double gz = p.H * dw + p.k_c * (p.H * w - z_[i]);
    const double ax = ds * (gx + v_st_) + s * (half_L_ * ddu + p.k_c * (half_L_ * du - vx));
    const double az = ds * gz + s * (p.H * ddw + p.k_c * (p.H * dw - vz));
    FootCommand& fc = foot_[i];
    fc.p_OF_H = {x_[i], 0, z_[i]};
    fc.v_OF_H = {vx, 0, vz};
    fc.a_OF_H = {std::abs(vx) >= p.max_rate ? 0 : ax, 0, std::abs(vz) >= p.max_rate ? 0 : az};
    fc.stance = p.adapt_touchdown ? td_mode_[i] == TdMode::kStance : w < w_td_[i];
    fc.phase = PhaseOfAngle(std::atan2(-w, u));
  }
}

}  // namespace gaitlab
