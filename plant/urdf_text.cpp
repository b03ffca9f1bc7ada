#include "plant/urdf_text.h"

#include <console_bridge/console.h>

#include <mutex>

namespace gaitlab {
namespace {

// urdfdom reports problems through console_bridge; collect them so that the error we throw
// carries urdfdom's own words (which usually name the link or joint).
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {  // warnings (e.g. undefined materials) are fine
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;  ///< error-level messages only
};

}  // namespace

urdf::ModelInterfaceSharedPtr ParseUrdfText(const std::string& xml, std::string* errors) {
  static std::mutex mutex;  // console_bridge's handler is process-global
  std::lock_guard<std::mutex> lock(mutex);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  *errors = handler.messages;
  return model;
}

SimTK::Transform ToTransform(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return SimTK::Transform(SimTK::Rotation(SimTK::Quaternion(w, x, y, z)),
                          SimTK::Vec3(p.position.x, p.position.y, p.position.z));
}

}  // namespace gaitlab
