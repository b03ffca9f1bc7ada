// Small inline robots, the built-in HyQ and closed forms shared by the physics tests.
//
// The models are written here as URDF text (MuJoCo style: tiny models inlined in the tests), so
// every number a test compares against is visible next to it: masses, radii and positions are
// the test's own inputs, never read back from the loader.
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

#include "plant/params.h"
#include "plant/robot_model.h"
#include "lib/format.h"

namespace gaitlab {
namespace test_util {

constexpr double kGravity = 9.81;  // m/s^2, the SimParams default (issue 2 §3)

// Numbers in generated URDFs: 17 significant digits, so the model reads back the exact double.
// The plant parameters the contact tests run with: the defaults (the implicit contact at a
// 1 ms step), or, when ctest sets GAITLAB_TEST_EXPLICIT_CONTACT (the "Explicit05ms." copies of
// test_contact), every force explicit at 0.5 ms, so that the same closed-form checks hold for
// both integrations.
inline PlantParams PlantParamsUnderTest() {
  PlantParams p;
  if (std::getenv("GAITLAB_TEST_EXPLICIT_CONTACT")) {
    p.sim.implicit_contact = false;
    p.sim.step = 0.5e-3;
  }
  return p;
}

inline std::string Num(double x) { return FormatNumber(x, 17); }

/// A single floating ball: solid sphere of `mass` kg and `radius` m, one contact sphere at the
/// link origin (which is also its centre of mass).
inline std::string BallUrdf(double mass, double radius) {
  const double I = 0.4 * mass * radius * radius;  // solid sphere, kg m^2
  return "<robot name=\"ball\"><link name=\"ball\">"
         "<inertial><origin xyz=\"0 0 0\"/><mass value=\"" + Num(mass) + "\"/>"
         "<inertia ixx=\"" + Num(I) + "\" iyy=\"" + Num(I) + "\" izz=\"" + Num(I) +
         "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>"
         "<collision><geometry><sphere radius=\"" + Num(radius) + "\"/></geometry></collision>"
         "</link></robot>";
}

/// A flat sled: one floating link with four contact spheres of `radius` m at the corners
/// (+-half_length along the slope, +-half_width across it) of a rectangle through the centre of
/// mass, so the centre of mass sits only `radius` above the ground (low, no tipping). The
/// rectangle is tilted by `tilt` rad about y in the link frame, parallel to a ground of that
/// slope (GroundParams: the surface rises along +x), so that with the link frame level all four
/// spheres touch at once. Isotropic inertia: any orientation of the inertial frame is the same.
inline std::string SledUrdf(double mass, double half_length, double half_width, double radius,
                            double tilt) {
  const double I = mass * (half_length * half_length + half_width * half_width) / 3.0;
  std::string spheres;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      // Corner (sx a, sy b, 0) of the rectangle, rotated so its x axis runs up the slope,
      // along (cos tilt, 0, sin tilt).
      const double a = sx * half_length, b = sy * half_width;
      spheres += "<collision><origin xyz=\"" + Num(a * std::cos(tilt)) + " " + Num(b) + " " +
                 Num(a * std::sin(tilt)) + "\"/><geometry><sphere radius=\"" + Num(radius) +
                 "\"/></geometry></collision>";
    }
  return "<robot name=\"sled\"><link name=\"sled\">"
         "<inertial><origin xyz=\"0 0 0\"/><mass value=\"" + Num(mass) + "\"/>"
         "<inertia ixx=\"" + Num(I) + "\" iyy=\"" + Num(I) + "\" izz=\"" + Num(I) +
         "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>" + spheres + "</link></robot>";
}

inline std::shared_ptr<const RobotModel> Model(const std::string& urdf, const std::string& name) {
  return std::make_shared<const RobotModel>(ParseUrdf(urdf, name));
}

inline std::string HyqPath() { return GAITLAB_SOURCE_DIR "/data/robots/hyq/hyq.urdf"; }

/// The built-in HyQ, loaded once per test binary (the model is immutable).
inline const std::shared_ptr<const RobotModel>& Hyq() {
  static const std::shared_ptr<const RobotModel> m = std::make_shared<const RobotModel>(LoadUrdf(HyqPath()));
  return m;
}

/// Sum of every <mass value="..."> in a URDF file, read from the text (not through the loader).
inline double UrdfMassSum(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  static const std::regex kMass("<mass\\s+value\\s*=\\s*\"([^\"]+)\"");
  double sum = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kMass); it != std::sregex_iterator(); ++it)
    sum += std::stod((*it)[1].str());
  return sum;
}

/// Hertz: a sphere of radius R (m) pressed with force F (N) into a half-space of effective
/// modulus E (Pa) penetrates d = (3 F / (4 E sqrt(R)))^(2/3) m.
inline double HertzPenetration(double force, double E, double R) {
  return std::pow(3.0 * force / (4.0 * E * std::sqrt(R)), 2.0 / 3.0);
}

/// Least-squares slope of y(t).
struct LineFit {
  double st = 0, sy = 0, stt = 0, sty = 0;
  int n = 0;
  void Add(double t, double y) {
    st += t; sy += y; stt += t * t; sty += t * y; ++n;
  }
  double Slope() const { return (n * sty - st * sy) / (n * stt - st * st); }
};

}  // namespace test_util
}  // namespace gaitlab
