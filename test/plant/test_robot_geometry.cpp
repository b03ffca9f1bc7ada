// What the replay page draws (plant/robot_geometry.h), checked against the URDF text read here
// independently with TinyXML: every link present, collision boxes of ANYmal B where its visual
// meshes are missing, HyQ's links drawn from its tree (capsules as long as the joint offsets, a
// trunk box holding every hip), and mesh files found the way ROS packages name them.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <tinyxml.h>

#include "plant/robot_geometry.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

const std::string kAnymal = GAITLAB_SOURCE_DIR "/data/robots/anymal_b/anymal_b.urdf";

SimTK::Vec3 ParseVec3(const char* text) {
  std::istringstream in(text ? text : "0 0 0");
  SimTK::Vec3 v(0);
  in >> v[0] >> v[1] >> v[2];
  return v;
}

struct XmlRobot {
  std::set<std::string> links;
  std::map<std::string, std::vector<SimTK::Vec3>> collision_boxes;   // link -> box sizes
  std::map<std::string, std::vector<double>> collision_spheres;      // link -> radii
  std::map<std::string, std::vector<SimTK::Vec3>> child_offsets;     // parent link -> joint origins
};

XmlRobot ReadXml(const std::string& path) {
  TiXmlDocument doc(path.c_str());
  EXPECT_TRUE(doc.LoadFile()) << path;
  XmlRobot r;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const std::string name = l->Attribute("name");
    r.links.insert(name);
    for (const TiXmlElement* c = l->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
      const TiXmlElement* g = c->FirstChildElement("geometry");
      if (const TiXmlElement* b = g->FirstChildElement("box")) r.collision_boxes[name].push_back(ParseVec3(b->Attribute("size")));
      if (const TiXmlElement* s = g->FirstChildElement("sphere")) r.collision_spheres[name].push_back(std::stod(s->Attribute("radius")));
    }
  }
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* o = j->FirstChildElement("origin");
    r.child_offsets[j->FirstChildElement("parent")->Attribute("link")].push_back(ParseVec3(o ? o->Attribute("xyz") : nullptr));
  }
  return r;
}

TEST(RobotGeometry, EveryLinkOfAnymalIsThereAndMissingMeshesGiveWayToCollisionShapes) {
  const RobotModel model = LoadUrdf(kAnymal);
  const RobotGeometry g = LoadRobotGeometry(model);
  const XmlRobot x = ReadXml(kAnymal);
  std::set<std::string> names;
  for (const LinkGeometry& l : g.links) names.insert(l.name);
  EXPECT_EQ(names, x.links);
  EXPECT_EQ(g.links.size(), x.links.size());
  int boxes = 0;
  for (const LinkGeometry& l : g.links) {
    const auto it = x.collision_boxes.find(l.name);
    if (it == x.collision_boxes.end()) continue;
    std::vector<SimTK::Vec3> drawn;
    for (const LinkShape& s : l.shapes) {
      EXPECT_EQ(s.origin, "collision") << l.name;  // its visual is a mesh that is not in the project
      if (s.kind == LinkShape::Kind::kBox) drawn.push_back(s.size);
    }
    ASSERT_EQ(drawn.size(), it->second.size()) << l.name;
    for (size_t k = 0; k < drawn.size(); ++k) {
      EXPECT_NEAR((drawn[k] - it->second[k]).norm(), 0, 1e-12) << l.name;
      ++boxes;
    }
  }
  EXPECT_GE(boxes, 5);
  EXPECT_FALSE(g.notes.empty());
  for (const std::string& n : g.notes) EXPECT_NE(n.find("not found"), std::string::npos) << n;
}

TEST(RobotGeometry, HyqIsDrawnFromItsTree) {
  const std::string path = test_util::HyqPath();
  const RobotModel model = LoadUrdf(path);
  const RobotGeometry g = LoadRobotGeometry(model);
  const XmlRobot x = ReadXml(path);
  ASSERT_EQ(g.links.size(), x.links.size());
  int capsules = 0, trunks = 0, feet = 0;
  for (const LinkGeometry& l : g.links) {
    const auto kids = x.child_offsets.count(l.name) ? x.child_offsets.at(l.name) : std::vector<SimTK::Vec3>{};
    if (x.collision_spheres.count(l.name)) {  // a foot: its contact sphere
      ASSERT_EQ(l.shapes.size(), 1u);
      EXPECT_EQ(l.shapes[0].kind, LinkShape::Kind::kSphere);
      EXPECT_DOUBLE_EQ(l.shapes[0].size[0], x.collision_spheres.at(l.name)[0]);
      ++feet;
    } else if (kids.size() >= 3) {  // the trunk: one box around every hip joint
      ASSERT_EQ(l.shapes.size(), 1u);
      const LinkShape& s = l.shapes[0];
      EXPECT_EQ(s.kind, LinkShape::Kind::kBox);
      for (const SimTK::Vec3& p : kids) {
        const SimTK::Vec3 local = ~s.X_LS * p;
        for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(local[k]), s.size[k] / 2) << l.name;
      }
      ++trunks;
    } else {  // capsules as long as the offsets to the child joints
      std::vector<double> want;
      for (const SimTK::Vec3& p : kids)
        if (p.norm() > 1e-6) want.push_back(p.norm());
      ASSERT_EQ(l.shapes.size(), want.size()) << l.name;
      for (size_t k = 0; k < want.size(); ++k) {
        const LinkShape& s = l.shapes[k];
        EXPECT_EQ(s.kind, LinkShape::Kind::kCapsule);
        EXPECT_NEAR(s.size[1], want[k], 1e-12) << l.name;
        // From the link origin to the child joint: its axis (z) ends there.
        const SimTK::Vec3 end = s.X_LS * SimTK::Vec3(0, 0, s.size[1] / 2);
        EXPECT_NEAR((end - kids[k]).norm(), 0, 1e-12) << l.name;
        ++capsules;
      }
    }
  }
  EXPECT_EQ(trunks, 1);
  EXPECT_EQ(feet, 4);
  EXPECT_GE(capsules, 8);
}

TEST(RobotGeometry, MeshFilesAreFoundAsRosPackagesNameThem) {
  const auto dir = std::filesystem::temp_directory_path() / ("gaitlab_geometry_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "robot" / "meshes");
  std::ofstream(dir / "robot" / "meshes" / "trunk.stl") << "solid x\nendsolid x\n";
  std::ofstream(dir / "robot" / "meshes" / "leg.DAE") << "<COLLADA/>";
  // The URDF itself: HyQ's, with visuals on the trunk: package://, file://, relative, missing, OBJ.
  std::ifstream in(test_util::HyqPath());
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string abs = (dir / "robot" / "meshes" / "leg.DAE").string();
  const std::string visuals =
      "<visual><geometry><mesh filename=\"package://robot_description/meshes/trunk.stl\" scale=\"0.001 0.001 0.001\"/></geometry></visual>"
      "<visual><geometry><mesh filename=\"file://" + abs + "\"/></geometry></visual>"
      "<visual><geometry><mesh filename=\"meshes/trunk.stl\"/></geometry></visual>"
      "<visual><geometry><mesh filename=\"package://robot_description/meshes/absent.stl\"/></geometry></visual>"
      "<visual><geometry><mesh filename=\"meshes/trunk.obj\"/></geometry></visual>";
  const RobotModel probe = LoadUrdf(test_util::HyqPath());
  const std::string root = probe.bodies[0].link;
  const std::string open = "<link name=\"" + root + "\">";
  const size_t at = xml.find(open);
  ASSERT_NE(at, std::string::npos);
  xml.insert(at + open.size(), visuals);
  const std::string urdf = (dir / "robot" / "robot.urdf").string();
  std::ofstream(urdf) << xml;

  const RobotModel model = LoadUrdf(urdf);
  const RobotGeometry g = LoadRobotGeometry(model);
  const LinkGeometry* trunk = nullptr;
  for (const LinkGeometry& l : g.links)
    if (l.name == root) trunk = &l;
  ASSERT_NE(trunk, nullptr);
  ASSERT_EQ(trunk->shapes.size(), 3u);
  const std::string stl = std::filesystem::path(dir / "robot" / "meshes" / "trunk.stl").lexically_normal().string();
  EXPECT_EQ(trunk->shapes[0].mesh_file, stl);
  EXPECT_NEAR((trunk->shapes[0].mesh_scale - SimTK::Vec3(0.001)).norm(), 0, 1e-15);
  EXPECT_EQ(trunk->shapes[1].mesh_file, std::filesystem::path(abs).lexically_normal().string());
  EXPECT_EQ(trunk->shapes[2].mesh_file, stl);
  for (const LinkShape& s : trunk->shapes) EXPECT_EQ(s.kind, LinkShape::Kind::kMesh);
  ASSERT_EQ(g.notes.size(), 2u);
  EXPECT_NE(g.notes[0].find("absent.stl' not found"), std::string::npos) << g.notes[0];
  EXPECT_NE(g.notes[1].find("not STL or DAE"), std::string::npos) << g.notes[1];
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gaitlab
