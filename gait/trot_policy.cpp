#include "gait/trot_policy.h"

#include <cmath>

#include "lib/io.h"
#include "lib/math.h"

namespace gaitlab {

Json TrotPolicy::ToJsonValue() const {
  Json j;
  j["wcpg"] = ToJson(wcpg);
  j["gains"] = ToJson(gains);
  return j;
}

void TrotPolicy::FromJsonValue(const Json& j, const std::string& source) {
  Require(j.is_object(), source + ": a policy must be an object with 'wcpg' and 'gains'");
  for (auto it = j.begin(); it != j.end(); ++it)
    Require(it.key() == "wcpg" || it.key() == "gains" || it.key() == "speed" || it.key() == "meta",
            source + ": unknown policy key '" + it.key() + "'");
  if (j.contains("wcpg")) FromJson(j["wcpg"], "wcpg", &wcpg);
  if (j.contains("gains")) FromJson(j["gains"], "gains", &gains);
}

void TrotPolicy::Save(const std::string& path) const { WriteFileAtomic(path, ToJsonValue().dump(2) + "\n"); }

TrotPolicy TrotPolicy::Load(const std::string& path, const TrotPolicy& defaults) {
  TrotPolicy p = defaults;
  Json j;
  try {
    j = Json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": " + e.what());
  }
  try {
    p.FromJsonValue(j, path);
  } catch (const Error& e) {
    const std::string what = e.what();
    throw Error(what.rfind(path, 0) == 0 ? what : path + ": " + what);
  }
  return p;
}

std::array<Eigen::Vector3d, kNumLegs> StartFootPositions(const Legs& legs) {
  std::array<Eigen::Vector3d, kNumLegs> origin;
  for (int i = 0; i < kNumLegs; ++i) {
    const LegKinematics& leg = legs.leg(i);
    const LegGeometry& geo = leg.Geometry();
    Eigen::Vector3d p = leg.HomeFoot();
    const double reach = (p - geo.p_BHfe).norm();
    if (reach > 0.8 * geo.max_reach) {
      // Raise the foot straight up (in B) until the HFE-to-foot distance is 75% of the reach.
      const Eigen::Vector3d d = p - geo.p_BHfe;
      const double horizontal2 = d.x() * d.x() + d.y() * d.y();
      const double target = 0.75 * geo.max_reach;
      if (target * target > horizontal2) p.z() = geo.p_BHfe.z() - std::sqrt(target * target - horizontal2);
    }
    origin[i] = p;
  }
  return origin;
}

RobotScale ScaleFromHyq(const RobotModel& model, const Legs& legs) {
  // The leg size λ is taken at the URDF's home pose, not at the start posture: for a robot whose
  // home pose is its standing pose (HyQ) they agree; for one whose home pose is the all-zero,
  // stretched leg (ANYmal B, Solo12) λ is then its stretched leg height.  Measured on ANYmal B at
  // Fr = 0.1, the start-posture λ (0.70 instead of 0.95) lowers the step height to 0.084 m and
  // the speed error rises from 15% to 48%.
  double height = 0, width = 0;
  for (int i = 0; i < kNumLegs; ++i) {
    const LegGeometry& g = legs.leg(i).Geometry();
    height += std::abs(legs.HomeFoot(i).z() - g.p_BHaa.z()) / kNumLegs;  // hip (HAA) to foot
    width += std::abs(legs.HomeFoot(i).y()) / kNumLegs;
  }
  RobotScale s;
  const double m = model.TotalMass();
  const double l = height / kRefLegHeight;
  s.length = l;
  s.frequency = 1 / std::sqrt(l);
  s.stiffness = (m / kHyqMass) * l;
  s.damping = s.stiffness * std::sqrt(l);
  // Roll/pitch KP ∝ I ω² with ω ∝ 1/√λ: the roll inertia m w² over λ, λ rounded to 3 figures so
  // that HyQ's divides by exactly 1 and its gains stay bit for bit what they were.
  s.trunk = (m / kHyqMass) * std::pow(width / kRefHalfWidth, 2) / RoundSignificant3(l);
  return s;
}

TrotPolicy DefaultTrotPolicy(const RobotModel& model, const Legs& legs, double speed, int n_bases) {
  Require(std::isfinite(speed) && speed >= 0 && speed <= 3, "speed must be in [0, 3] m/s");
  const RobotScale s = ScaleFromHyq(model, legs);
  TrotPolicy p;
  p.wcpg = RcfTrotParams(speed / std::sqrt(RoundSignificant3(s.length)));
  p.wcpg.V = speed;
  p.wcpg.H *= s.length;
  p.wcpg.f *= s.frequency;
  p.wcpg.L = p.wcpg.V * p.wcpg.d / p.wcpg.f;  // RCF rule, consistent with the scaled f
  p.wcpg.substeps = 2;  // at a 1 kHz tick within 0.04 mm (1 m/s) of the converged path (test_wcpg)
  const double rate = RoundSignificant3(s.frequency), speed_scale = RoundSignificant3(1 / s.frequency);
  p.wcpg.alpha *= rate;
  p.wcpg.gamma *= rate;
  p.wcpg.k_c *= rate;
  p.wcpg.k_coup *= rate;
  p.wcpg.max_rate *= speed_scale;
  p.gains = GainPolicy::RcfDefaults(p.wcpg.d, n_bases);
  for (int g = 0; g < kNumJointGroups; ++g) {
    std::vector<double> kp = p.gains.kp[g].weights(), kd = p.gains.kd[g].weights();
    for (double& w : kp) w *= s.stiffness;
    for (double& w : kd) w *= s.damping;
    p.gains.kp[g].set_weights(kp);
    p.gains.kd[g].set_weights(kd);
  }
  p.gains.kp_roll *= s.trunk;
  p.gains.kd_roll *= s.trunk * std::sqrt(s.length);
  p.gains.kp_pitch *= s.trunk;
  p.gains.kd_pitch *= s.trunk * std::sqrt(s.length);
  return p;
}

}  // namespace gaitlab
