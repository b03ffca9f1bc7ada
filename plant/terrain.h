// The ground's surface: a plane (the default, optionally inclined) or a height field
// z = h(x, y) in the ground frame G, z up.
//
// Kinds (ground.type; every one adds the inclination x tan(ground.slope) and ground.height):
//   plane   the half-space below z = height + x tan(slope); its contact arithmetic is the
//           original one, so flat-ground results do not change.
//   step    a step of ground.step_height (m, < 0 steps down) at x = ground.x0, its edge a C1
//           smoothstep over ground.edge m (a sharp edge would make the normal jump).
//   stairs  ground.steps such steps, ground.step_length m apart, the first at x0.
//   rough   band-limited random roughness: ground.modes plane waves cos(k_i . (x, y) + phi_i),
//           directions uniform, |k_i| = 2 pi / wavelength times a factor uniform in [0.5, 1.5],
//           phases uniform, scaled so that the RMS height is ground.amplitude (m); drawn from
//           ground.seed. It fades in over one wavelength from x = x0 (the start stays flat).
//   map     a height map file (ground.map): CSV (rows along +y, columns along +x, metres) or
//           PNG (8/16-bit grey, value / max * ground.map_scale m; needs libpng), grid spacing
//           ground.cell m, its first sample at (ground.map_x, ground.map_y); bicubic
//           (Catmull-Rom) between samples, so the surface is C1 and a tilted plane is exact;
//           clamped to the edge samples outside.
//
// Contact against a height field (plant/contact.h) uses the local tangent plane: Below(p)
// returns the signed distance of p above the tangent plane at the surface point under p and
// that plane's normal. The surface point is found by one projection step (the tangent plane at
// (p_x, p_y), then again at the projection of p onto it), exact for planes and within O(R^2 /
// radius of curvature) of the closest point for a sphere of radius R on a smooth surface.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "Simbody.h"
#include "plant/params.h"

namespace gaitlab {

class Terrain {
 public:
  virtual ~Terrain() = default;
  /// The surface height h(x, y) (m) and its gradient.
  virtual double Height(double x, double y, double* dhdx, double* dhdy) const = 0;
  /// Signed distance of p above the local tangent plane under it (m, < 0 below the surface) and
  /// that plane's unit normal (pointing up, out of the ground).
  virtual void Below(const SimTK::Vec3& p, double* distance, SimTK::UnitVec3* normal) const;
  /// True for the plane (the Simbody and MuJoCo contact models support only it).
  virtual bool IsPlane() const { return false; }
  /// One line: the kind and its parameters, for summaries (`info`, `simulate`).
  virtual std::string Describe() const = 0;
};

/// The terrain that `ground` describes (validated: GroundParams::IsValid, and the map file read
/// here, with an error naming it when it cannot be).
std::shared_ptr<const Terrain> MakeTerrain(const GroundParams& ground);

/// Whether this build reads PNG height maps (libpng found at configure time).
bool TerrainReadsPng();

}  // namespace gaitlab
