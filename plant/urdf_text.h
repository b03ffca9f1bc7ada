// urdfdom, shared by the model loader (robot_model.cpp) and the shape reader (robot_geometry.cpp).
#pragma once

#include <string>

#include <urdf_parser/urdf_parser.h>

#include "SimTKcommon.h"

namespace gaitlab {

/// urdf::parseURDF with urdfdom's console output caught: *errors gets its error-level messages
/// ("" if none; warnings such as undefined materials are dropped). One lock for the whole
/// process, as console_bridge's handler is global. nullptr where urdfdom gives no model.
urdf::ModelInterfaceSharedPtr ParseUrdfText(const std::string& xml, std::string* errors);

/// A URDF <origin> as a Simbody transform.
SimTK::Transform ToTransform(const urdf::Pose& p);

}  // namespace gaitlab
