// libFuzzer harness: the URDF loader (ParseUrdf) on arbitrary text.
//
// Any input must either load or throw gaitlab::Error; a crash, a sanitizer report, a hang or any
// other exception is a finding. Seeds: the robots under data/robots/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "plant/robot_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    gaitlab::ParseUrdf(xml, "fuzz.urdf");
  } catch (const gaitlab::Error&) {
  }
  return 0;
}
