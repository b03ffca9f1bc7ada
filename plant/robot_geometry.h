// What a robot looks like: the URDF's visual (else collision) shapes of every link, placed in the
// frame of the body the link was lumped into, for drawing (the replay page). Dynamics never read
// this: a body's mass properties and contact spheres come from plant/robot_model.h.
#pragma once

#include <string>
#include <vector>

#include "plant/robot_model.h"

namespace gaitlab {

/// One drawable shape of a link.
struct LinkShape {
  enum class Kind { kBox, kCylinder, kSphere, kCapsule, kMesh };
  Kind kind = Kind::kBox;
  SimTK::Transform X_LS;       ///< shape frame in the link frame (cylinders and capsules along z)
  SimTK::Vec3 size{0};         ///< box: x, y, z extents; cylinder/capsule: radius, length, 0; sphere: radius, 0, 0
  std::string mesh_file;       ///< kMesh: the file found on disk (STL or DAE)
  SimTK::Vec3 mesh_scale{1};   ///< kMesh: the URDF's scale
  SimTK::Vec4 rgba{-1, 0, 0, 0};  ///< URDF material colour; rgba[0] < 0: none given
  std::string origin;          ///< "visual", "collision" or "capsule" (drawn from the tree)
};

/// Every URDF link with its shapes, and where it sits: the body it was lumped into and its frame
/// there (RobotModel::LinkFrame), so that X_GL = X_GB(body) * X_BL.
struct LinkGeometry {
  std::string name;
  int body = -1;
  SimTK::Transform X_BL;
  std::vector<LinkShape> shapes;
};

struct RobotGeometry {
  std::vector<LinkGeometry> links;  ///< one per URDF link, in the file's tree order
  std::vector<std::string> notes;   ///< what was substituted: "link 'x': mesh 'y' not found, ..."
};

/// Reads the shapes of model.source (a URDF file). Per link, in this order of preference: its
/// <visual> shapes whose geometry can be drawn (box, cylinder, sphere, and STL/DAE meshes whose
/// file exists: package://PKG/REL is looked up as REL and PKG/REL in the URDF's folder and the
/// three above it; file:// and relative names as given); else its <collision> shapes; else
/// capsules from the link's origin to each child joint's origin (a leaf link gets a small sphere
/// when it carries a foot, nothing otherwise). Throws Error naming the file if it cannot be read.
RobotGeometry LoadRobotGeometry(const RobotModel& model);

}  // namespace gaitlab
