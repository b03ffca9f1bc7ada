#include "plant/robot_geometry.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <tuple>
#include <type_traits>

#include "lib/io.h"
#include "plant/urdf_text.h"

namespace gaitlab {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The mesh file a URDF name points to, or "" if none of the candidates exists.
std::string FindMesh(const std::string& name, const fs::path& urdf_dir) {
  std::vector<fs::path> candidates;
  if (name.rfind("package://", 0) == 0) {
    const std::string rest = name.substr(10);
    const size_t slash = rest.find('/');
    const std::string rel = slash == std::string::npos ? rest : rest.substr(slash + 1);
    fs::path dir = urdf_dir;
    for (int up = 0; up < 4; ++up) {
      candidates.push_back(dir / rel);
      candidates.push_back(dir / rest);
      if (!dir.has_parent_path() || dir.parent_path() == dir) break;
      dir = dir.parent_path();
    }
  } else if (name.rfind("file://", 0) == 0) {
    candidates.emplace_back(name.substr(7));
  } else {
    candidates.push_back(fs::path(name).is_absolute() ? fs::path(name) : urdf_dir / name);
  }
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
  }
  return "";
}

// The drawable shapes of one <visual> or <collision> list; what cannot be drawn goes to notes.
template <class Elements>
std::vector<LinkShape> Shapes(const Elements& elements, const char* origin, const std::string& link,
                              const fs::path& urdf_dir, const urdf::ModelInterface& urdf,
                              std::vector<std::string>* notes) {
  std::vector<LinkShape> out;
  for (const auto& e : elements) {
    if (!e || !e->geometry) continue;
    LinkShape s;
    s.origin = origin;
    s.X_LS = ToTransform(e->origin);
    switch (e->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*e->geometry);
        s.kind = LinkShape::Kind::kBox;
        s.size = SimTK::Vec3(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*e->geometry);
        s.kind = LinkShape::Kind::kCylinder;
        s.size = SimTK::Vec3(c.radius, c.length, 0);
        break;
      }
      case urdf::Geometry::SPHERE:
        s.kind = LinkShape::Kind::kSphere;
        s.size = SimTK::Vec3(static_cast<const urdf::Sphere&>(*e->geometry).radius, 0, 0);
        break;
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*e->geometry);
        const std::string ext = Lower(fs::path(m.filename).extension().string());
        if (ext != ".stl" && ext != ".dae") {
          notes->push_back("link '" + link + "': " + origin + " mesh '" + m.filename + "' is not STL or DAE");
          continue;
        }
        s.mesh_file = FindMesh(m.filename, urdf_dir);
        if (s.mesh_file.empty()) {
          notes->push_back("link '" + link + "': " + origin + " mesh '" + m.filename + "' not found");
          continue;
        }
        s.kind = LinkShape::Kind::kMesh;
        s.mesh_scale = SimTK::Vec3(m.scale.x, m.scale.y, m.scale.z);
        break;
      }
    }
    if constexpr (std::is_same_v<typename Elements::value_type, urdf::VisualSharedPtr>) {
      urdf::MaterialSharedPtr mat = e->material;
      if (!mat && !e->material_name.empty()) mat = urdf.getMaterial(e->material_name);
      if (mat) s.rgba = SimTK::Vec4(mat->color.r, mat->color.g, mat->color.b, mat->color.a);
    }
    out.push_back(s);
  }
  return out;
}

// Drawn from the tree: a box around the child joints of a link with three or more children (a
// trunk), else a capsule to each child joint; a foot link without children gets its sphere.
std::vector<LinkShape> TreeShapes(const urdf::Link& link, const RobotModel& model) {
  std::vector<LinkShape> out;
  std::vector<SimTK::Vec3> ends;
  for (const auto& j : link.child_joints) ends.push_back(ToTransform(j->parent_to_joint_origin_transform).p());
  if (ends.size() >= 3) {
    SimTK::Vec3 lo = ends[0], hi = ends[0];
    for (const SimTK::Vec3& p : ends)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], 0.0), hi[k] = std::max(hi[k], 0.0);
    const SimTK::Vec3 ext = hi - lo;
    const double pad = 0.1 * std::max({ext[0], ext[1], ext[2]});
    LinkShape s;
    s.kind = LinkShape::Kind::kBox;
    s.origin = "capsule";
    s.size = ext + SimTK::Vec3(2 * pad);
    s.X_LS = SimTK::Transform(SimTK::Vec3((lo + hi) / 2));
    out.push_back(s);
    return out;
  }
  for (const SimTK::Vec3& p : ends) {
    const double len = p.norm();
    if (len < 1e-6) continue;
    LinkShape s;
    s.kind = LinkShape::Kind::kCapsule;
    s.origin = "capsule";
    const double r = std::clamp(0.08 * len, 0.004, 0.05);
    s.size = SimTK::Vec3(r, len, 0);
    // z of the shape frame along the segment, centred on it.
    s.X_LS = SimTK::Transform(SimTK::Rotation(SimTK::UnitVec3(p), SimTK::ZAxis), p / 2);
    out.push_back(s);
  }
  if (ends.empty())
    for (const FootSpec& f : model.feet)
      if (f.link == link.name) {
        LinkShape s;
        s.kind = LinkShape::Kind::kSphere;
        s.origin = "capsule";
        s.size = SimTK::Vec3(f.radius, 0, 0);
        const SimTK::Transform X_BL = model.LinkFrame(f.link).second;
        s.X_LS = SimTK::Transform(~X_BL * f.p_BS);
        out.push_back(s);
      }
  return out;
}

}  // namespace

RobotGeometry LoadRobotGeometry(const RobotModel& model) {
  const std::string xml = ReadFile(model.source, "URDF file");
  std::string errors;  // the model was loaded from this file: only its shapes are read here
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfText(xml, &errors);
  if (!urdf) throw Error(model.source + ": not a valid URDF");
  const fs::path dir = fs::path(model.source).parent_path();

  RobotGeometry g;
  std::vector<urdf::LinkConstSharedPtr> stack{urdf->getRoot()};
  while (!stack.empty()) {
    const urdf::LinkConstSharedPtr link = stack.back();
    stack.pop_back();
    LinkGeometry lg;
    lg.name = link->name;
    std::tie(lg.body, lg.X_BL) = model.LinkFrame(link->name);
    lg.shapes = Shapes(link->visual_array, "visual", link->name, dir, *urdf, &g.notes);
    if (lg.shapes.empty()) lg.shapes = Shapes(link->collision_array, "collision", link->name, dir, *urdf, &g.notes);
    if (lg.shapes.empty()) lg.shapes = TreeShapes(*link, model);
    g.links.push_back(std::move(lg));
    for (auto it = link->child_links.rbegin(); it != link->child_links.rend(); ++it) stack.push_back(*it);
  }
  return g;
}

}  // namespace gaitlab
