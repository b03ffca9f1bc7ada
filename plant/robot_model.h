// URDF -> a tree of rigid bodies ready for Simbody (no Simbody system is built here).
//
// Reading a URDF goes through urdfdom; the result is a `RobotModel`: one `BodySpec` per
// *moving* body (links joined by fixed joints are lumped into their parent, mass properties
// combined exactly), the joint that mobilises it, and the contact spheres.  The model is
// immutable after loading and is shared by every plant and controller built from it.
//
// Frames (Simbody monogram style): B = a body's frame = the URDF frame of the body's first
// link; P = the parent body's frame; J = the URDF joint frame (joint origin, axis given in J).
#pragma once

#include <string>
#include <vector>

#include "SimTKcommon.h"
#include "lib/config.h"
#include "lib/error.h"

namespace gaitlab {

enum class JointType { kFree, kWeld, kRevolute, kContinuous, kPrismatic };
const char* JointTypeName(JointType t);

/// Options for reading a URDF.
struct ModelOptions {
  bool fixed_base = false;              ///< weld the root link to ground instead of a free joint
  std::vector<std::string> foot_links;  ///< links carrying contact spheres; empty = every
                                        ///< <collision><sphere> in the file
  double foot_radius = 0.02;            ///< m, sphere radius used for a named foot link that has
                                        ///< no <sphere> of its own (placed at the link origin)
  /// Where the file has no <sphere> at all and no foot links are named: take as feet the
  /// distal links, i.e. every leaf link joined by a fixed joint to a moving body below the root
  /// (Solo12's *_FOOT), each with a foot_radius sphere at its origin (FootSpec::guessed). A leg
  /// ending in a moving link gives no foot (its tip is unknown). Off: such a file has no feet.
  bool distal_feet = false;
  template <class V>
  void VisitFields(V& v) {
    v("fixed_base", fixed_base, "weld the root link to ground (true) or float it (false)");
    v("foot_radius", foot_radius, "m, sphere radius for named foot links without a <sphere>");
    v("distal_feet", distal_feet,
      "no <sphere> and no foot links named: feet at the leaf links on fixed joints (radius foot_radius)");
  }
  bool IsValid(std::string* why) const;
};

/// One moving body of the tree (the root first, then parents before children).
struct BodySpec {
  std::string link;            ///< URDF link whose frame is the body frame B
  std::vector<std::string> lumped_links;  ///< links welded into this body by fixed joints
  int parent = -1;             ///< index of the parent body; -1 = ground
  // --- the joint mobilising this body ---
  std::string joint;           ///< URDF joint name ("" for the root)
  JointType type = JointType::kFree;
  SimTK::Transform X_PJ;       ///< joint frame in the parent body frame
  SimTK::UnitVec3 axis_J;      ///< joint axis in J (revolute/continuous/prismatic)
  double lower = -SimTK::Infinity, upper = SimTK::Infinity;  ///< rad or m (continuous: none)
  double effort = SimTK::Infinity;    ///< Nm or N (URDF effort; Infinity if absent/zero)
  double velocity = SimTK::Infinity;  ///< rad/s or m/s
  double damping = 0;                 ///< Nm s/rad (<dynamics damping>)
  // --- mass properties, combined over the lumped links ---
  double mass = 0;             ///< kg
  SimTK::Vec3 com_B;           ///< centre of mass in B (m)
  SimTK::Mat33 inertia_com_B;  ///< inertia about the COM, expressed in B (kg m^2)
};

/// A contact sphere rigidly attached to a body.
struct FootSpec {
  std::string link;     ///< URDF link the sphere belongs to
  int body = -1;        ///< index into RobotModel::bodies
  SimTK::Vec3 p_BS;     ///< sphere centre in the body frame (m)
  double radius = 0;    ///< m
  /// true: the URDF gave no sphere here; placed at the link origin with ModelOptions::foot_radius
  /// (a named foot link without a <sphere>, or a distal link taken by ModelOptions::distal_feet):
  /// `info` should say so, as the contact point is a guess.
  bool guessed = false;
};

/// A loaded robot: immutable description shared by all plants.
struct RobotModel {
  std::string name;
  std::string source;            ///< file it came from
  std::vector<BodySpec> bodies;  ///< bodies[0] is the root
  std::vector<FootSpec> feet;
  /// Joint positions of the robot's nominal standing posture, one per JointBodies() entry:
  /// from <gaitlab><home joint="..." position="..."/></gaitlab> in the URDF where given,
  /// otherwise 0 clamped into the joint's limits.
  std::vector<double> home_pose;
  /// Transforms from each URDF link frame to the frame of the body it was lumped into.
  std::vector<std::pair<std::string, std::pair<int, SimTK::Transform>>> link_frames;

  double TotalMass() const;
  /// Indices of bodies whose joint is a moving 1-DoF joint, in file order.
  std::vector<int> JointBodies() const;
  int FindBody(const std::string& link) const;  ///< -1 if absent
  /// (body index, X_BL) for any URDF link, lumped or not; throws naming the link if unknown.
  std::pair<int, SimTK::Transform> LinkFrame(const std::string& link) const;
};

/// The robot carrying a payload on its trunk: the root body's mass and its inertia about the
/// COM times (1 + fraction), centre of mass unchanged (a load spread like the trunk itself, e.g.
/// 0.2 = 20% more trunk mass). Throws Error unless -1 < fraction <= 10 and the root has mass.
RobotModel WithTrunkPayload(const RobotModel& model, double fraction);

/// Bounds a URDF must keep, far beyond any real robot, so that a malformed or hostile file is
/// refused in milliseconds with a named error instead of crashing or hanging the parsers and
/// Simbody (a real quadruped: 10-40 links, 5 levels of XML, names of a few dozen characters).
constexpr int kMaxUrdfDepth = 64;          ///< XML element nesting (the XML parsers recurse)
constexpr size_t kMaxUrdfNameLength = 256; ///< bytes in a robot, link or joint name
constexpr double kMinLinkMass = 1e-9;      ///< kg, smallest nonzero <mass> (0 = massless link)
constexpr double kMaxLinkMass = 1e6;       ///< kg, largest <mass>
constexpr double kMaxInertia = 1e6;        ///< kg m^2, largest |entry| of an <inertia>
constexpr double kMaxOffset = 1e3;         ///< m, largest |coordinate| of any <origin xyz>

/// Reads and checks a URDF file (at most kMaxInputBytes). Throws gaitlab::Error naming the
/// file and the offending link or joint (with the line where the parser gives one) for:
/// missing file, malformed XML, nesting deeper than kMaxUrdfDepth, a DOCTYPE, names that are
/// longer than kMaxUrdfNameLength or not UTF-8, unknown or unsupported joint type, duplicate
/// names, a repeated element (<mass>, <axis>, <limit>, <parent>, ...), kinematic loops, a mass
/// outside {0} and [kMinLinkMass, kMaxLinkMass], non-physical or huge inertia, an origin beyond
/// kMaxOffset, unknown foot link, a massless body at the end of a chain.
RobotModel LoadUrdf(const std::string& path, const ModelOptions& options = {});
/// Same, from URDF text (`source` names it in errors).
RobotModel ParseUrdf(const std::string& xml, const std::string& source,
                     const ModelOptions& options = {});

}  // namespace gaitlab
