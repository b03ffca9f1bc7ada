// gaitlab info: what the URDF loader and the profile made of a robot, and what gaitlab inferred.
//
// JSON keys (stable; new keys may be added, none renamed):
//   robot, source, mass (kg), dofs, bodies     the loaded model
//   joints[]: name, type, lower, upper (rad or m), effort (Nm or N), velocity (rad/s or m/s);
//             null where the URDF gives none
//   feet[]: link, radius (m)
//   profile          the profile file used, or null
//   profile_limits_source  the profile's citation of its limits, or null
//   profile_changes[]: joint, field (lower/upper/effort/velocity/home), before (the URDF's value,
//             null = none), after
//   legs[]: leg (LF, RF, LH, RH), foot (link), haa, hfe, kfe (joint names), knee ("forward" or
//             "backward": where the knee points at the start posture); null when the robot has
//             no four three-joint legs (the reason is among the warnings)
//   hip_height       m, mean height of the HAA joints above flat ground at the controller's
//             start posture with the trunk level; null without legs
//   defaults         the derived defaults (gait/robot_defaults.h RobotDefaults::ToJsonValue:
//             measures, scale, trot, estimator, limits, sim_step, stability, table_speeds,
//             evaluation_speeds, froude); null without legs
//   warnings[]       one line each (also printed in the text form)
//
// Placeholder rules (a warning names the first offending joint and counts the others):
//   range     a finite |lower| or |upper| >= kPlaceholderRange = 3π rad (1.5 turns either way: a
//             leg joint with cables does not turn that far; ANYmal B's ±9.42 rad is just under);
//   effort    above kPlaceholderEffortFactor = 10 times M g L, the torque that holds the whole
//             robot's weight M g at the full leg reach L (HyQ: 10 M g L ≈ 5700 Nm against its
//             150 Nm; Solo12: 78.5 Nm against its URDF's 1000 Nm);
//   velocity  at least kPlaceholderVelocity = 500 rad/s (about 4800 rpm at the joint).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>

#include "gait/leg_kinematics.h"
#include "gait/trot_controller.h"
#include "gait/trot_policy.h"
#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "gait/robot_defaults.h"
#include "lib/math.h"
#include "lib/format.h"
#include "lib/json.h"
#include "plant/plant.h"

namespace gaitlab::cli {
namespace {

constexpr double kPlaceholderRange = 3 * 3.14159265358979323846;  ///< rad, 3π
constexpr double kPlaceholderEffortFactor = 10;      ///< times M g L
constexpr double kPlaceholderVelocity = 500;         ///< rad/s

// Where the knee points at the start posture, in words. LegGeometry::knee is the sign of the
// thigh→shank angle about the HFE axis e_y; about +y of B a positive angle swings the shank
// backward, which puts the knee ahead of the hip–foot line.
const char* KneeDirection(const LegKinematics& leg) {
  const LegGeometry& g = leg.Geometry();
  const double about_y = g.knee * (g.axis_hfe.y() >= 0 ? 1 : -1);
  return about_y > 0 ? "forward" : "backward";
}

// A warning for the joints breaking one placeholder rule: the first by name, the others counted.
void WarnJoints(const std::vector<std::string>& lines, const std::string& what, std::vector<std::string>* warnings) {
  if (lines.empty()) return;
  warnings->push_back("placeholder " + what + ": " + lines[0] +
                      (lines.size() > 1 ? " and " + std::to_string(lines.size() - 1) + " more joints" : "") +
                      "; give the real robot's limits in a profile (see README)");
}

}  // namespace

void RegisterInfo(CLI::App& root) {
  auto args = std::make_shared<RobotArgs>();
  CLI::App* cmd = root.add_subcommand("info", "robot summary: mass, joints, feet, legs, knees, hip height, warnings");
  args->AddTo(cmd);
  cmd->callback([args] {
    const LoadedRobot robot = args->Load();
    const auto& model = robot.model;
    Plant plant(model, args->LoadParams());
    Json j;
    j["robot"] = model->name;
    j["source"] = model->source;
    j["mass"] = model->TotalMass();
    j["dofs"] = plant.NumMobilities();
    j["bodies"] = model->bodies.size();
    Json joints = Json::array();
    for (int jx = 0; jx < plant.NumJoints(); ++jx) {
      const BodySpec& b = plant.JointSpec(jx);
      joints.push_back({{"name", b.joint}, {"type", JointTypeName(b.type)}, {"lower", JsonFiniteOrNull(b.lower)},
                        {"upper", JsonFiniteOrNull(b.upper)}, {"effort", JsonFiniteOrNull(b.effort)}, {"velocity", JsonFiniteOrNull(b.velocity)}});
    }
    j["joints"] = joints;
    Json feet = Json::array();
    for (const FootSpec& f : model->feet) feet.push_back({{"link", f.link}, {"radius", f.radius}});
    j["feet"] = feet;

    std::vector<std::string> warnings;
    j["profile"] = robot.profile.source.empty() ? Json(nullptr) : Json(robot.profile.source);
    Json changes = Json::array();
    std::set<std::string> changed_joints;
    for (const ProfileChange& c : robot.changes) {
      changes.push_back({{"joint", c.joint}, {"field", c.field}, {"before", JsonFiniteOrNull(c.before)}, {"after", c.after}});
      if (c.field != "home") changed_joints.insert(c.joint);
    }
    j["profile_changes"] = changes;
    j["profile_limits_source"] = robot.profile.limits_source.empty() ? Json(nullptr) : Json(robot.profile.limits_source);
    if (!changed_joints.empty())
      warnings.push_back("the profile replaced the URDF's limits of " + std::to_string(changed_joints.size()) +
                         " joints (figures from its limits.source)");

    std::unique_ptr<Legs> legs;
    try {
      legs = std::make_unique<Legs>(*model);
    } catch (const Error& e) {
      warnings.push_back(std::string("no four three-joint legs found: ") + e.what());
    }
    Json leg_list = nullptr;
    double reach = 0;  // m, longest leg reach: the lever of the effort rule
    if (legs) {
      leg_list = Json::array();
      for (int i = 0; i < kNumLegs; ++i) {
        const LegKinematics& leg = legs->leg(i);
        const auto& names = leg.JointNames();
        leg_list.push_back({{"leg", LegName(i)}, {"foot", leg.FootLink()}, {"haa", names[0]}, {"hfe", names[1]},
                            {"kfe", names[2]}, {"knee", KneeDirection(leg)}});
        reach = std::max(reach, leg.Geometry().max_reach);
      }
    }
    j["legs"] = leg_list;
    std::unique_ptr<RobotDefaults> defaults;
    if (legs) defaults = std::make_unique<RobotDefaults>(DeriveDefaults(*model, *legs));
    j["hip_height"] = defaults ? Json(defaults->measures.hip_height) : Json(nullptr);
    j["defaults"] = defaults ? defaults->ToJsonValue() : Json(nullptr);

    // Placeholder limits (rules in the header notes).
    const double weight_torque = model->TotalMass() * 9.81 * reach;  // Nm; 0 without legs
    std::vector<std::string> range, effort, velocity;
    for (int jx = 0; jx < plant.NumJoints(); ++jx) {
      const BodySpec& b = plant.JointSpec(jx);
      const double r = std::max(std::isfinite(b.lower) ? std::abs(b.lower) : 0, std::isfinite(b.upper) ? std::abs(b.upper) : 0);
      if (r >= kPlaceholderRange)
        range.push_back(b.joint + " range [" + FormatNumber(b.lower, 4) + ", " + FormatNumber(b.upper, 4) + "] rad (rule: >= 3 pi)");
      if (weight_torque > 0 && std::isfinite(b.effort) && b.effort > kPlaceholderEffortFactor * weight_torque)
        effort.push_back(b.joint + " effort " + FormatNumber(b.effort, 4) + " Nm (rule: > 10 x weight x leg reach = " +
                         FormatNumber(kPlaceholderEffortFactor * weight_torque, 3) + " Nm)");
      if (std::isfinite(b.velocity) && b.velocity >= kPlaceholderVelocity)
        velocity.push_back(b.joint + " velocity " + FormatNumber(b.velocity, 4) + " rad/s (rule: >= 500 rad/s)");
    }
    WarnJoints(range, "range", &warnings);
    WarnJoints(effort, "effort", &warnings);
    WarnJoints(velocity, "velocity", &warnings);

    // Named feet without a <sphere> of their own got the default radius.
    if (!robot.options.foot_links.empty()) {
      ModelOptions spheres_only;
      spheres_only.fixed_base = robot.options.fixed_base;
      const RobotModel all = LoadUrdf(robot.urdf, spheres_only);
      std::string bare;
      for (const FootSpec& f : model->feet)
        if (std::none_of(all.feet.begin(), all.feet.end(), [&](const FootSpec& s) { return s.link == f.link; }))
          bare += (bare.empty() ? "" : ", ") + f.link;
      if (!bare.empty())
        warnings.push_back("foot links without a <sphere>: " + bare + "; each gets a sphere of radius " +
                           FormatNumber(robot.options.foot_radius, 4) + " m at its origin (foot_radius in a profile)");
    }
    j["warnings"] = warnings;
    j["ground"] = plant.Ground().Describe();

    if (args->json) return PrintJson(j);
    std::printf("robot %s (%s)\n  mass %.6g kg, %d mobilities, %zu moving bodies\n", model->name.c_str(),
                model->source.c_str(), model->TotalMass(), plant.NumMobilities(), model->bodies.size());
    std::printf("  profile %s\n", robot.profile.source.empty() ? "none" : robot.profile.source.c_str());
    std::printf("  ground: %s\n", plant.Ground().Describe().c_str());
    if (!robot.profile.limits_source.empty()) std::printf("  limits from: %s\n", robot.profile.limits_source.c_str());
    std::printf("  %-28s %-10s %10s %10s %8s %8s\n", "joint", "type", "lower", "upper", "effort", "vel");
    for (const auto& jt : joints)
      std::printf("  %-28s %-10s %10s %10s %8s %8s\n", jt["name"].get<std::string>().c_str(),
                  jt["type"].get<std::string>().c_str(), jt["lower"].dump().c_str(), jt["upper"].dump().c_str(),
                  jt["effort"].dump().c_str(), jt["velocity"].dump().c_str());
    for (const FootSpec& f : model->feet) std::printf("  foot %s  radius %.5g m\n", f.link.c_str(), f.radius);
    if (legs) {
      std::printf("  %-4s %-20s %-20s %-20s %-20s %s\n", "leg", "foot", "HAA", "HFE", "KFE", "knee");
      for (const auto& l : leg_list)
        std::printf("  %-4s %-20s %-20s %-20s %-20s %s\n", l["leg"].get<std::string>().c_str(),
                    l["foot"].get<std::string>().c_str(), l["haa"].get<std::string>().c_str(),
                    l["hfe"].get<std::string>().c_str(), l["kfe"].get<std::string>().c_str(),
                    l["knee"].get<std::string>().c_str());
      const RobotDefaults& d = *defaults;
      const RobotMeasures& m = d.measures;
      std::printf("  hip height %.4g m (HAA above the ground at the start posture), leg height %.4g m, leg reach "
                  "%.4g m, feet at x ±%.3g, y ±%.3g m\n", m.hip_height, m.leg_height, m.leg_length, m.half_length,
                  m.half_width);
      std::printf("  trunk inertia %.4g %.4g %.4g kg m^2, lightest shank %s: %.4g kg at the foot\n", m.trunk_inertia[0],
                  m.trunk_inertia[1], m.trunk_inertia[2], m.lightest_link.c_str(), m.lightest_segment);
      std::printf("derived defaults (gait/robot_defaults.h; scale from HyQ: length %.4g, frequency %.4g, joint "
                  "stiffness %.4g, damping %.4g, trunk %.4g)\n", d.scale.length, d.scale.frequency, d.scale.stiffness,
                  d.scale.damping, d.scale.trunk);
      std::printf("  speed at Froude 0.02 / 0.1 / 0.3: %.3f / %.3f / %.3f m/s\n", d.SpeedAtFroude(0.02),
                  d.SpeedAtFroude(0.1), d.SpeedAtFroude(0.3));
      std::printf("  table speeds %s m/s (top Fr %.2f), evaluation speeds %s m/s\n", Json(d.TableSpeeds()).dump().c_str(),
                  d.Froude(d.TableSpeeds().back()), Json(d.EvaluationSpeeds()).dump().c_str());
      const TrotPolicy p = DefaultTrotPolicy(*model, *legs, d.SpeedAtFroude(0.1));
      std::printf("  policy at Fr 0.1: H %.3g m, L %.3g m, d %.3g, f %.3g Hz; KP swing/stance HFE %.3g/%.3g Nm/rad; "
                  "trunk KP roll %.3g, pitch %.3g Nm/rad\n", p.wcpg.H, p.wcpg.L, p.wcpg.d, p.wcpg.f,
                  p.gains.kp[1].Evaluate(kPi * (1 + p.wcpg.d)), p.gains.kp[1].Evaluate(kPi * p.wcpg.d), p.gains.kp_roll,
                  p.gains.kp_pitch);
      const TrotParams& t = d.trot;
      std::printf("  trot: stance above %.3g N, height %.3g N/m / %.3g N s/m, speed %.3g N s/m, yaw %.3g Nm/rad / "
                  "%.3g Nm s/rad, ramp %.3g s, speed loop %s (%.3g s, force <= %.3g x weight), wrench length %.3g m "
                  "(height and speed x mass/HyQ's in the controller)\n",
                  t.contact_force, t.kp_height, t.kd_height, t.kd_speed, t.kp_yaw, t.kd_yaw, t.speed_ramp,
                  t.speed_loop ? "on" : "off", t.speed_loop_time, t.speed_loop_limit, t.wrench_length);
      const PlantParams& pp = d.plant;
      std::printf("  ground: E* %.3g Pa, dissipation %.3g s/m, stick %.3g m, tangential time %.3g s; joint stops %.3g "
                  "Nm/rad, %.3g Nm s/rad\n", pp.contact.stiffness, pp.contact.dissipation, pp.contact.stick_length,
                  pp.contact.tangential_time, pp.limits.stop_stiffness, pp.limits.stop_damping);
      std::printf("  step %.3g ms (stability %.2f of the semi-explicit Euler bound)\n", 1e3 * pp.sim.step, d.stability);
    }
    for (const auto& w : warnings) std::printf("  warning: %s\n", w.c_str());
  });
}

}  // namespace gaitlab::cli
