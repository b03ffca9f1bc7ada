#include "gait/leg_kinematics.h"
#include "lib/math.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace gaitlab {

namespace {

constexpr double kAxisTolerance = 1e-3;   // rad: HAA ⟂ HFE, HFE ∥ KFE
constexpr double kExactAxes = 1e-12;      // below this no Newton polishing is needed
constexpr double kLimitSlack = 1e-12;     // rad: rounding past a limit is not "clamped"
constexpr double kReachSlack = 1e-12;     // relative: rounding past the reach is not "unreachable"
constexpr int kPolishSteps = 2;

Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

double Sign(double x) { return x >= 0 ? 1.0 : -1.0; }

// Kept apart from lib/math.h WrapPi on purpose: WrapPi (fmod-based) differs from remainder in
// the last bits, and those bits change the shipped policies and gait table (measured).
double WrapPiRemainder(double a) { return std::remainder(a, 2 * kPi); }

// Angle of an in-plane 2-vector with coordinates (along e_z, along e_x): rotation about e_y
// turns e_z toward e_x, so this is the angle a rotation about e_y adds to.
double PlaneAngle(const Eigen::Vector2d& v) { return std::atan2(v[1], v[0]); }

Eigen::Vector2d Rotate2(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v[0] - s * v[1], s * v[0] + c * v[1]};
}

}  // namespace

LegKinematics::LegKinematics(const RobotModel& model, int foot, int knee) : foot_(foot) {
  const std::string robot = model.source + ": robot '" + model.name + "'";
  Require(foot >= 0 && foot < static_cast<int>(model.feet.size()),
          robot + ": leg kinematics asked for foot " + std::to_string(foot) + " of " +
              std::to_string(model.feet.size()));
  const FootSpec& fs = model.feet[foot];
  foot_link_ = fs.link;
  const std::string who = robot + ", foot '" + fs.link + "'";
  Require(knee >= -1 && knee <= 1, who + ": knee direction must be -1, 0 (from the home pose) or +1");

  // The chain of moving bodies from the foot's body up to (not including) the root.
  std::vector<int> chain;
  for (int b = fs.body; b >= 0 && model.bodies[b].parent >= 0; b = model.bodies[b].parent)
    chain.push_back(b);
  std::reverse(chain.begin(), chain.end());
  if (chain.size() != 3) {
    std::ostringstream os;
    os << who << " hangs on " << chain.size() << " joint(s) below the root (";
    for (size_t i = 0; i < chain.size(); ++i) os << (i ? ", " : "") << "'" << model.bodies[chain[i]].joint << "'";
    os << "); leg kinematics needs exactly three revolute joints HAA, HFE, KFE";
    throw Error(os.str());
  }
  const std::vector<int> joint_bodies = model.JointBodies();
  SimTK::Transform X_BJ;  // joint frame = body frame at q = 0, in the root frame B
  Eigen::Vector3d o[3], u[3];
  static const char* const kRole[3] = {"HAA", "HFE", "KFE"};
  for (int i = 0; i < 3; ++i) {
    const BodySpec& b = model.bodies[chain[i]];
    joint_names_[i] = b.joint;
    Require(b.type == JointType::kRevolute || b.type == JointType::kContinuous,
            who + ": joint '" + b.joint + "' (" + kRole[i] + ") is " + JointTypeName(b.type) +
                "; leg kinematics needs revolute joints");
    const auto it = std::find(joint_bodies.begin(), joint_bodies.end(), chain[i]);
    Require(it != joint_bodies.end(), who + ": joint '" + b.joint + "' is not a moving joint");
    joint_index_[i] = static_cast<int>(it - joint_bodies.begin());
    X_BJ = X_BJ * b.X_PJ;
    o[i] = ToEigen(X_BJ.p());
    u[i] = ToEigen(X_BJ.R() * SimTK::Vec3(b.axis_J)).normalized();
    lower_[i] = b.lower;
    upper_[i] = b.upper;
    Require(joint_index_[i] < static_cast<int>(model.home_pose.size()),
            robot + ": home pose has no entry for joint '" + b.joint + "'");
    q_home_[i] = model.home_pose[joint_index_[i]];
  }
  const Eigen::Vector3d f0 = ToEigen(X_BJ * fs.p_BS);

  const double haa_hfe = std::abs(u[0].dot(u[1]));
  const double hfe_kfe = u[1].cross(u[2]).norm();
  if (hfe_kfe >= kAxisTolerance) {  // say which joint the axes make the HAA, where they make one
    for (int odd = 0; odd < 2; ++odd) {
      const int p = odd == 0 ? 1 : 0;  // the parallel pair is {p, 2}
      Require(!(u[p].cross(u[2]).norm() < kAxisTolerance && std::abs(u[odd].dot(u[2])) < kAxisTolerance),
              [&] {
                return who + ": the joint axes make '" + joint_names_[odd] + "' the HAA (perpendicular to '" +
                       joint_names_[p] + "' and '" + joint_names_[2] + "', which are parallel), but it is joint " +
                       std::to_string(odd + 1) +
                       " from the trunk; leg kinematics needs HAA, HFE, KFE in that order from the trunk";
              });
    }
  }
  Require(haa_hfe < kAxisTolerance,
          who + ": HFE joint '" + joint_names_[1] + "' is not perpendicular to HAA joint '" + joint_names_[0] +
              "' at q = 0 (|cos| = " + std::to_string(haa_hfe) + "); the analytic leg IK needs HAA ⟂ HFE");
  Require(hfe_kfe < kAxisTolerance,
          who + ": KFE joint '" + joint_names_[2] + "' is not parallel to HFE joint '" + joint_names_[1] +
              "' at q = 0 (|sin| = " + std::to_string(hfe_kfe) + "); the analytic leg IK needs HFE ∥ KFE");
  needs_polish_ = haa_hfe > kExactAxes || hfe_kfe > kExactAxes;

  geo_.p_BHaa = o[0];
  geo_.p_BHfe = o[1];
  geo_.p_BKfe = o[2];
  geo_.p_BF0 = f0;
  geo_.axis_haa = u[0];
  geo_.axis_hfe = u[1];
  geo_.axis_kfe = u[2];
  geo_.kfe_sign = Sign(u[1].dot(u[2]));
  a_ = o[1] - o[0];
  l3_ = o[2] - o[1];
  lf_ = f0 - o[2];

  // IK frame: e_x = HAA axis, e_y = HFE axis made exactly perpendicular, e_z = e_x × e_y.
  ex_ = u[0];
  ey_ = (u[1] - u[1].dot(ex_) * ex_).normalized();
  ez_ = ex_.cross(ey_);
  bx_ = a_.dot(ex_);
  by_ = (f0 - o[0]).dot(ey_);
  bz_ = a_.dot(ez_);
  auto in_plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.dot(ez_), v.dot(ex_)); };
  t_ = in_plane(l3_);
  s_ = in_plane(lf_);
  angle_t_ = PlaneAngle(t_);
  angle_s_ = PlaneAngle(s_);
  geo_.lateral_offset = by_;
  geo_.thigh_length = t_.norm();
  geo_.shank_length = s_.norm();
  geo_.max_reach = geo_.thigh_length + geo_.shank_length;
  geo_.min_reach = std::abs(geo_.thigh_length - geo_.shank_length);
  Require(geo_.thigh_length > 1e-6, who + ": the KFE joint '" + joint_names_[2] +
                                        "' lies on the HFE axis (no thigh); the leg IK needs a thigh");
  Require(geo_.shank_length > 1e-6, who + ": the foot lies on the KFE joint '" + joint_names_[2] +
                                        "' axis (no shank); the leg IK needs a shank");
  sigma0_ = kSingularFraction * geo_.max_reach;

  // Knee direction: the side the knee bends to at the home pose (fallback: mid-range).
  if (knee != 0) {
    geo_.knee = knee;
  } else {
    double psi = WrapPiRemainder(angle_s_ + geo_.kfe_sign * q_home_[2] - angle_t_);
    if (std::abs(std::sin(psi)) < 1e-9 && std::isfinite(lower_[2]) && std::isfinite(upper_[2]))
      psi = WrapPiRemainder(angle_s_ + geo_.kfe_sign * 0.5 * (lower_[2] + upper_[2]) - angle_t_);
    geo_.knee = std::sin(psi) >= 0 ? 1 : -1;
  }
  // Hip side: where the foot lies along e_z, in the HAA-zero frame, at the home pose.
  const Eigen::Vector3d d_home = Fk({0.0, q_home_[1], q_home_[2]}) - o[0];
  double h_home = d_home.dot(ez_);
  if (std::abs(h_home) < 1e-9) h_home = (f0 - o[0]).dot(ez_);
  geo_.hip = h_home >= 0 ? 1 : -1;
  const Eigen::Vector2d w_home(d_home.dot(ez_) - bz_, d_home.dot(ex_) - bx_);
  w_home_dir_ = w_home.norm() > 1e-12 ? Eigen::Vector2d(w_home.normalized()) : Eigen::Vector2d(1, 0);
  p_home_ = Fk(q_home_);
}

LegKinematics::Chain LegKinematics::Evaluate(const Eigen::Vector3d& q) const {
  // Product of exponentials about the q = 0 axes (equal to the URDF chain of joint frames).
  const Eigen::Matrix3d R1 = Eigen::AngleAxisd(q[0], geo_.axis_haa).toRotationMatrix();
  const Eigen::Matrix3d R12 = R1 * Eigen::AngleAxisd(q[1], geo_.axis_hfe).toRotationMatrix();
  const Eigen::Matrix3d R3 = Eigen::AngleAxisd(q[2], geo_.axis_kfe).toRotationMatrix();
  Chain c;
  c.o[0] = geo_.p_BHaa;
  c.w[0] = geo_.axis_haa;
  c.o[1] = c.o[0] + R1 * a_;
  c.w[1] = R1 * geo_.axis_hfe;
  c.o[2] = c.o[1] + R12 * l3_;
  c.w[2] = R12 * geo_.axis_kfe;
  c.p = c.o[2] + R12 * (R3 * lf_);
  return c;
}

Eigen::Vector3d LegKinematics::Fk(const Eigen::Vector3d& q) const { return Evaluate(q).p; }

Eigen::Matrix3d LegKinematics::Jacobian(const Eigen::Vector3d& q) const {
  const Chain c = Evaluate(q);
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) J.col(i) = c.w[i].cross(c.p - c.o[i]);
  return J;
}

Eigen::Vector3d LegKinematics::FootVelocity(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const {
  return Jacobian(q) * qd;
}

Eigen::Vector3d LegKinematics::JdotQdot(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const {
  return JdotQdot(Evaluate(q), qd);
}

Eigen::Vector3d LegKinematics::JdotQdot(const Chain& c, const Eigen::Vector3d& qd) const {
  // Column i of J is w_i × (p − o_i); w_i and o_i are fixed in body i−1, so
  //   d/dt w_i = Ω_{i−1} × w_i,   d/dt o_i = Σ_{j<i} q̇_j w_j × (o_i − o_j),   d/dt p = J q̇,
  // with Ω_{i−1} = Σ_{j<i} q̇_j w_j the angular velocity of body i−1 relative to B.
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) v += qd[i] * c.w[i].cross(c.p - c.o[i]);
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), out = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d v_o = Eigen::Vector3d::Zero();
    for (int j = 0; j < i; ++j) v_o += qd[j] * c.w[j].cross(c.o[i] - c.o[j]);
    const Eigen::Vector3d w_dot = omega.cross(c.w[i]);
    out += qd[i] * (w_dot.cross(c.p - c.o[i]) + c.w[i].cross(v - v_o));
    omega += qd[i] * c.w[i];
  }
  return out;
}

Eigen::Vector3d LegKinematics::FootAcceleration(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                                const Eigen::Vector3d& qdd) const {
  return Jacobian(q) * qdd + JdotQdot(q, qd);
}

bool LegKinematics::WellConditioned(const Eigen::Matrix3d& J, Eigen::Matrix3d* J_inv) const {
  // sigma_1 sigma_2 sigma_3 = |det J| and sigma_1, sigma_2 <= |J|_F, so sigma_3 >= |det J| / |J|_F^2:
  // when that bound clears sigma0_ the damped pseudo-inverse of Solve(svd, .) is the plain
  // inverse (every singular value is inverted), computed here from the cofactors at a tenth of
  // the SVD's cost.
  const double det = J.determinant(), f2 = J.squaredNorm();
  if (!(std::abs(det) >= sigma0_ * f2)) return false;
  *J_inv = J.inverse();
  return true;
}

Eigen::Vector3d LegKinematics::Solve(const Eigen::Matrix3d& J, const Eigen::Vector3d& b) const {
  Eigen::Matrix3d J_inv;
  if (WellConditioned(J, &J_inv)) return J_inv * b;
  return Solve(Eigen::JacobiSVD<Eigen::Matrix3d>(J, Eigen::ComputeFullU | Eigen::ComputeFullV), b);
}

Eigen::Vector3d LegKinematics::Solve(const Eigen::JacobiSVD<Eigen::Matrix3d>& svd, const Eigen::Vector3d& b) const {
  const Eigen::Vector3d sv = svd.singularValues();
  Eigen::Vector3d y = svd.matrixU().transpose() * b;
  for (int k = 0; k < 3; ++k) y[k] *= sv[k] >= sigma0_ ? 1.0 / sv[k] : sv[k] / (sigma0_ * sigma0_);
  return svd.matrixV() * y;
}

double LegKinematics::NearHome(int joint, double angle) const {
  double q = q_home_[joint] + WrapPiRemainder(angle - q_home_[joint]);
  if (q > upper_[joint] && q - 2 * kPi >= lower_[joint]) q -= 2 * kPi;
  else if (q < lower_[joint] && q + 2 * kPi <= upper_[joint]) q += 2 * kPi;
  return q;
}

IkResult LegKinematics::Ik(const Eigen::Vector3d& p_BF, Eigen::Vector3d* q_out) const {
  Chain c;
  return Ik(p_BF, q_out, &c);
}

IkResult LegKinematics::IkRatesAndAccelerations(const Eigen::Vector3d& p_BF, const Eigen::Vector3d& v_BF,
                                                const Eigen::Vector3d& a_BF, Eigen::Vector3d* q, Eigen::Vector3d* qd,
                                                Eigen::Vector3d* qdd) const {
  // The chain IK evaluates at its answer (for IkResult::error) is the one the rates need.
  Chain c;
  const IkResult res = Ik(p_BF, q, &c);
  RatesAndAccelerations(c, v_BF, a_BF, qd, qdd);
  return res;
}

IkResult LegKinematics::Ik(const Eigen::Vector3d& p_BF, Eigen::Vector3d* q_out, Chain* chain) const {
  IkResult res;
  Eigen::Vector3d& q = *q_out;
  const Eigen::Vector3d r = p_BF - geo_.p_BHaa;
  const double rx = r.dot(ex_), ry = r.dot(ey_), rz = r.dot(ez_);

  // 1. HAA: rotate the leg plane so that the target lies in it.
  const double rho2 = ry * ry + rz * rz;
  const double by2 = by_ * by_;
  double h = 0;
  if (rho2 >= by2 * (1 - kReachSlack)) {
    h = geo_.hip * std::sqrt(std::max(0.0, rho2 - by2));
  } else {
    res.reachable = false;  // inside the cylinder of radius |b_y| about the HAA axis
  }
  const double tiny = 1e-12 * geo_.max_reach;
  q[0] = rho2 > tiny * tiny ? std::atan2(rz, ry) - std::atan2(h, by_) : q_home_[0];

  // 2. Planar HFE/KFE in the leg plane, coordinates (along e_z, along e_x) from the HFE axis.
  Eigen::Vector2d W(h - bz_, rx - bx_);
  const double A = geo_.thigh_length, B = geo_.shank_length;
  const double d_max = geo_.max_reach, d_min = geo_.min_reach;
  double D = W.norm();
  if (D > d_max * (1 + kReachSlack)) {
    W *= d_max / D;
    D = d_max;
    res.reachable = false;
  } else if (D < d_min - kReachSlack * d_max) {
    W = D > tiny ? Eigen::Vector2d(W * (d_min / D)) : Eigen::Vector2d(d_min * w_home_dir_);
    D = d_min;
    res.reachable = false;
  }
  const double c_psi = std::clamp((D * D - A * A - B * B) / (2 * A * B), -1.0, 1.0);
  const double s2 = std::max(0.0, d_max - D) * (d_max + D) * std::max(0.0, D - d_min) * (D + d_min);
  const double psi = geo_.knee * std::atan2(std::sqrt(s2) / (2 * A * B), c_psi);
  const double beta = psi - angle_s_ + angle_t_;  // KFE rotation about e_y
  const Eigen::Vector2d K = t_ + Rotate2(s_, beta);  // HFE axis → foot at q_hfe = 0
  q[1] = (D > tiny && K.norm() > tiny) ? PlaneAngle(W) - PlaneAngle(K) : q_home_[1];
  q[2] = geo_.kfe_sign * beta;
  for (int i = 0; i < 3; ++i) q[i] = NearHome(i, q[i]);

  // 3. Axes only approximately perpendicular/parallel: polish on the exact Fk.
  if (needs_polish_ && res.reachable) {
    for (int it = 0; it < kPolishSteps; ++it) {
      const Eigen::Vector3d e = p_BF - Fk(q);
      if (e.norm() < 1e-14 * d_max) break;
      q += Solve(Jacobian(q), e);
    }
  }

  // 4. Joint limits.
  for (int i = 0; i < 3; ++i) {
    if (q[i] < lower_[i] - kLimitSlack || q[i] > upper_[i] + kLimitSlack) res.clamped = true;
    q[i] = std::clamp(q[i], lower_[i], upper_[i]);
  }
  *chain = Evaluate(q);
  res.error = (chain->p - p_BF).norm();
  return res;
}

Eigen::Vector3d LegKinematics::JointRates(const Eigen::Vector3d& q, const Eigen::Vector3d& v_BF) const {
  return Solve(Jacobian(q), v_BF);
}

Eigen::Vector3d LegKinematics::JointAccelerations(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                                  const Eigen::Vector3d& a_BF) const {
  return Solve(Jacobian(q), a_BF - JdotQdot(q, qd));
}

void LegKinematics::JointRatesAndAccelerations(const Eigen::Vector3d& q, const Eigen::Vector3d& v_BF,
                                               const Eigen::Vector3d& a_BF, Eigen::Vector3d* qd,
                                               Eigen::Vector3d* qdd) const {
  RatesAndAccelerations(Evaluate(q), v_BF, a_BF, qd, qdd);
}

void LegKinematics::RatesAndAccelerations(const Chain& c, const Eigen::Vector3d& v_BF, const Eigen::Vector3d& a_BF,
                                          Eigen::Vector3d* qd, Eigen::Vector3d* qdd) const {
  // One chain, one Jacobian, one inverse (or SVD) for both (the same arithmetic as the two calls).
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) J.col(i) = c.w[i].cross(c.p - c.o[i]);
  Eigen::Matrix3d J_inv;
  if (WellConditioned(J, &J_inv)) {
    *qd = J_inv * v_BF;
    *qdd = J_inv * (a_BF - JdotQdot(c, *qd));
    return;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *qd = Solve(svd, v_BF);
  *qdd = Solve(svd, a_BF - JdotQdot(c, *qd));
}

// ---------------------------------------------------------------------------------------------

Legs::Legs(const RobotModel& model, const std::array<int, kNumLegs>& knee) {
  const std::string robot = model.source + ": robot '" + model.name + "'";
  Require(model.feet.size() == static_cast<size_t>(kNumLegs), [&] {
    std::ostringstream os;
    os << robot << " has " << model.feet.size() << " feet (";
    for (size_t f = 0; f < model.feet.size(); ++f) os << (f ? ", " : "") << "'" << model.feet[f].link << "'";
    os << "); the quadruped legs need exactly " << kNumLegs
       << " (one contact sphere per foot, or name the foot links)";
    return os.str();
  });
  std::vector<LegKinematics> by_foot;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int f = 0; f < kNumLegs; ++f) {
    by_foot.emplace_back(model, f);
    centroid += by_foot.back().HomeFoot() / kNumLegs;
  }
  std::array<int, kNumLegs> foot_of_leg;
  foot_of_leg.fill(-1);
  std::ostringstream where;
  for (int f = 0; f < kNumLegs; ++f) {
    const Eigen::Vector3d d = by_foot[f].HomeFoot() - centroid;
    where << (f ? ", " : "") << "'" << by_foot[f].FootLink() << "' at (" << d[0] << ", " << d[1] << ")";
  }
  for (int f = 0; f < kNumLegs; ++f) {
    const Eigen::Vector3d d = by_foot[f].HomeFoot() - centroid;
    const double tol = 1e-6 * by_foot[f].Geometry().max_reach;
    Require(std::abs(d[0]) > tol && std::abs(d[1]) > tol,
            robot + ": cannot tell front/hind and left/right of foot '" + by_foot[f].FootLink() +
                "' at the home pose (positions relative to the feet's centroid: " + where.str() + ")");
    const int leg = (d[0] > 0 ? 0 : 2) + (d[1] > 0 ? 0 : 1);  // LF, RF, LH, RH
    Require(foot_of_leg[leg] < 0, robot + ": two feet in the " + std::string(LegName(leg)) +
                                      " quadrant at the home pose (relative to the feet's centroid: " +
                                      where.str() + ")");
    foot_of_leg[leg] = f;
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int f = foot_of_leg[leg];
    if (knee[leg] == 0) legs_.push_back(by_foot[f]);
    else legs_.emplace_back(model, f, knee[leg]);
  }
}

}  // namespace gaitlab
