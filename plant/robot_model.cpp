#include "plant/robot_model.h"

#include "lib/io.h"
#include "plant/urdf_text.h"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

namespace gaitlab {

const char* JointTypeName(JointType t) {
  switch (t) {
    case JointType::kFree: return "floating";
    case JointType::kWeld: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

bool ModelOptions::IsValid(std::string* why) const {
  if (!(foot_radius > 0) || !std::isfinite(foot_radius)) {
    if (why) *why = "model.foot_radius must be > 0 m";
    return false;
  }
  return true;
}

double RobotModel::TotalMass() const {
  double m = 0;
  for (const auto& b : bodies) m += b.mass;
  return m;
}

RobotModel WithTrunkPayload(const RobotModel& model, double fraction) {
  Require(std::isfinite(fraction) && fraction > -1 && fraction <= 10,
          "payload must be a fraction of the trunk mass in (-1, 10], got " + std::to_string(fraction));
  Require(!model.bodies.empty() && model.bodies[0].mass > 0,
          "payload: the trunk (root link '" + (model.bodies.empty() ? std::string() : model.bodies[0].link) +
              "') has no mass to scale");
  RobotModel out = model;
  out.bodies[0].mass *= 1 + fraction;
  out.bodies[0].inertia_com_B *= 1 + fraction;
  return out;
}

std::vector<int> RobotModel::JointBodies() const {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(bodies.size()); ++i)
    if (bodies[i].type != JointType::kFree && bodies[i].type != JointType::kWeld) out.push_back(i);
  return out;
}

int RobotModel::FindBody(const std::string& link) const {
  for (int i = 0; i < static_cast<int>(bodies.size()); ++i)
    if (bodies[i].link == link) return i;
  return -1;
}

std::pair<int, SimTK::Transform> RobotModel::LinkFrame(const std::string& link) const {
  for (const auto& [name, frame] : link_frames)
    if (name == link) return frame;
  throw Error(source + ": unknown link '" + link + "'");
}

namespace {

struct XmlJoint {
  std::string name, type, parent, child;
};

// A cheap linear pass before any XML parser sees the text. TinyXML and urdfdom parse
// recursively, so 50,000 nested elements overflow the stack: the nesting depth is capped here.
// A DOCTYPE (DTD) is refused, as neither parser supports it. Anything else malformed is left to
// the parser, which reports it with its line.
void PreScanXml(const std::string& xml, const std::string& src) {
  Require(xml.size() <= kMaxInputBytes, [&] {
    return src + ": larger than the limit of " + std::to_string(kMaxInputBytes) + " bytes";
  });
  const size_t n = xml.size();
  size_t i = 0;
  int depth = 0;
  auto line_at = [&](size_t pos) { return 1 + std::count(xml.begin(), xml.begin() + pos, '\n'); };
  auto skip_past = [&](const char* end) {
    const size_t e = xml.find(end, i);
    i = e == std::string::npos ? n : e + std::strlen(end);
  };
  while (i < n) {
    i = xml.find('<', i);
    if (i == std::string::npos) break;
    if (xml.compare(i, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      skip_past("?>");
    } else if (xml.compare(i, 2, "<!") == 0) {
      throw Error(src + ": line " + std::to_string(line_at(i)) +
                  ": a DOCTYPE or DTD declaration is not supported in a URDF; remove it");
    } else if (xml.compare(i, 2, "</") == 0) {
      --depth;
      skip_past(">");
    } else {  // a start tag: find its '>' outside quoted attribute values
      const size_t start = i;
      char quote = 0;
      for (++i; i < n; ++i) {
        const char c = xml[i];
        if (quote) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (i >= n) break;  // unterminated: the parser reports it
      if (xml[i - 1] != '/' && ++depth > kMaxUrdfDepth)
        throw Error(src + ": line " + std::to_string(line_at(start)) + ": XML elements nest deeper than " +
                    std::to_string(kMaxUrdfDepth) + " levels");
      ++i;
    }
  }
}

// True if `s` is well-formed UTF-8 (no overlong forms, surrogates or code points > U+10FFFF).
bool IsUtf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = 0;
    unsigned cp = 0;
    if (c < 0x80) { ++i; continue; }
    if ((c & 0xE0) == 0xC0) { len = 2; cp = c & 0x1F; }
    else if ((c & 0xF0) == 0xE0) { len = 3; cp = c & 0x0F; }
    else if ((c & 0xF8) == 0xF0) { len = 4; cp = c & 0x07; }
    else return false;
    if (i + len > s.size()) return false;
    for (int k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    static const unsigned kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

// Checks a robot, link or joint name: at most kMaxUrdfNameLength bytes of UTF-8.
void CheckName(const std::string& name, const char* what, const TiXmlElement& e, const std::string& src) {
  Require(name.size() <= kMaxUrdfNameLength, [&] {
    return src + ": line " + std::to_string(e.Row()) + ": " + what + " name '" + name.substr(0, 40) +
           "...' is longer than " + std::to_string(kMaxUrdfNameLength) + " bytes";
  });
  Require(IsUtf8(name), [&] {
    return src + ": line " + std::to_string(e.Row()) + ": " + what + " name is not valid UTF-8";
  });
}

// Every child element of `e` appears at most once (URDF reads only the first and would
// silently ignore a repeated <mass>, <axis>, <limit>, <parent>, ...); `who` names e.
void RequireSingleChildren(const TiXmlElement& e, const std::string& who, const std::string& src) {
  std::set<std::string> seen;
  for (auto* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) {
    Require(seen.insert(c->ValueStr()).second, [&] {
      return src + ": line " + std::to_string(c->Row()) + ": " + who + " has a second <" + c->ValueStr() +
             ">; give it once";
    });
  }
}

// First pass with a plain XML parser: syntax errors with line numbers, names, duplicate names
// and elements, unknown joint types, loops, and the order of joints in the file.
std::vector<XmlJoint> ScanXml(const std::string& xml, const std::string& src,
                             std::map<std::string, double>* home) {
  PreScanXml(xml, src);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    std::ostringstream os;
    os << src << ": malformed XML at line " << doc.ErrorRow() << ", column " << doc.ErrorCol() << ": "
       << doc.ErrorDesc();
    throw Error(os.str());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  Require(robot != nullptr, [&] { return src + ": no <robot> element"; });
  if (const char* n = robot->Attribute("name")) CheckName(n, "robot", *robot, src);
  std::set<std::string> links;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* n = l->Attribute("name");
    Require(n != nullptr, [&] { return src + ": line " + std::to_string(l->Row()) + ": a <link> has no name"; });
    CheckName(n, "link", *l, src);
    Require(links.insert(n).second, [&] { return src + ": duplicate link name '" + std::string(n) + "'"; });
    const std::string who = "link '" + std::string(n) + "'";
    int inertials = 0;
    for (auto* c = l->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string& tag = c->ValueStr();
      if (tag == "inertial") {
        Require(++inertials == 1, [&] {
          return src + ": line " + std::to_string(c->Row()) + ": " + who + " has a second <inertial>; give it once";
        });
      }
      // <visual> is not read by gaitlab (and real files repeat its <origin>): not checked.
      if (tag == "inertial" || tag == "collision") RequireSingleChildren(*c, who + " <" + tag + ">", src);
    }
  }
  std::vector<XmlJoint> joints;
  std::set<std::string> joint_names;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  static const std::set<std::string> kTypes = {"revolute", "continuous", "prismatic",
                                               "fixed",    "floating",   "planar"};
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    XmlJoint xj;
    const char* n = j->Attribute("name");
    Require(n != nullptr, [&] { return src + ": line " + std::to_string(j->Row()) + ": a <joint> has no name"; });
    CheckName(n, "joint", *j, src);
    xj.name = n;
    Require(joint_names.insert(xj.name).second, [&] { return src + ": duplicate joint name '" + xj.name + "'"; });
    RequireSingleChildren(*j, "joint '" + xj.name + "'", src);
    const char* t = j->Attribute("type");
    xj.type = t ? t : "";
    Require(kTypes.count(xj.type) > 0,
            [&] { return src + ": joint '" + xj.name + "' has unknown type '" + xj.type + "'"; });
    auto* p = j->FirstChildElement("parent");
    auto* c = j->FirstChildElement("child");
    Require(p && p->Attribute("link") && c && c->Attribute("link"),
            [&] { return src + ": joint '" + xj.name + "' needs <parent link=...> and <child link=...>"; });
    xj.parent = p->Attribute("link");
    xj.child = c->Attribute("link");
    Require(links.count(xj.parent) > 0,
            [&] { return src + ": joint '" + xj.name + "' names unknown parent link '" + xj.parent + "'"; });
    Require(links.count(xj.child) > 0,
            [&] { return src + ": joint '" + xj.name + "' names unknown child link '" + xj.child + "'"; });
    auto prev = parent_joint_of.find(xj.child);
    Require(prev == parent_joint_of.end(), [&] {
      return src + ": kinematic loop: link '" + xj.child + "' is the child of both joint '" + prev->second +
             "' and joint '" + xj.name + "'";
    });
    parent_joint_of.emplace_hint(prev, xj.child, xj.name);
    joints.push_back(xj);
  }
  // Every link has at most one parent; a cycle then leaves no root or a link unreachable. Walk
  // up from each link until a root or a link already known to reach one: linear in the links.
  std::map<std::string, std::string> parent_link;
  for (const auto& j : joints) parent_link[j.child] = j.parent;
  std::set<std::string> reaches_root;
  for (const auto& l : links) {
    std::vector<std::string> path;
    std::set<std::string> on_path{l};
    std::string cur = l;
    while (!reaches_root.count(cur)) {
      path.push_back(cur);
      auto up = parent_link.find(cur);
      if (up == parent_link.end()) break;
      cur = up->second;
      Require(on_path.insert(cur).second, [&] {
        return src + ": kinematic loop through link '" + cur + "' (joint '" + parent_joint_of[cur] + "')";
      });
    }
    reaches_root.insert(path.begin(), path.end());
  }
  // gaitlab's own extension: <gaitlab><home joint="name" position="rad"/></gaitlab>
  for (auto* g = robot->FirstChildElement("gaitlab"); g; g = g->NextSiblingElement("gaitlab")) {
    for (auto* h = g->FirstChildElement("home"); h; h = h->NextSiblingElement("home")) {
      const char* jn = h->Attribute("joint");
      double q = 0;
      Require(jn && h->QueryDoubleAttribute("position", &q) == TIXML_SUCCESS && std::isfinite(q),
              [&] { return src + ": <gaitlab><home> needs joint=\"name\" and a numeric position=\"...\""; });
      Require(joint_names.count(jn) > 0,
              [&] { return src + ": <gaitlab><home> names unknown joint '" + std::string(jn) + "'"; });
      (*home)[jn] = q;
    }
  }
  return joints;
}

// An <origin> must be finite and within kMaxOffset of its frame (`who` names it).
void CheckPose(const urdf::Pose& p, const std::string& who) {
  const double c[7] = {p.position.x, p.position.y, p.position.z, p.rotation.x, p.rotation.y, p.rotation.z,
                       p.rotation.w};
  for (double x : c) Require(std::isfinite(x), [&] { return who + " is not finite"; });
  for (int k = 0; k < 3; ++k) {
    Require(std::abs(c[k]) <= kMaxOffset, [&] {
      std::ostringstream os;
      os << who << " has xyz coordinate " << c[k] << " m beyond +-" << kMaxOffset << " m";
      return os.str();
    });
  }
}

struct MassAccumulator {  // all about the body origin, in the body frame
  double m = 0;
  SimTK::Vec3 first_moment{0};
  SimTK::Mat33 inertia_origin{0};
};

SimTK::Mat33 Skew(const SimTK::Vec3& v) { return SimTK::crossMat(v); }

// Checks a URDF inertial and adds it to `acc` (X_BL: link frame in the body frame).
void AddInertial(const urdf::Link& link, const SimTK::Transform& X_BL, const std::string& src,
                 MassAccumulator* acc) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const std::string who = src + ": link '" + link.name + "'";
  Require(std::isfinite(in.mass), who + " has a non-finite mass");
  Require(in.mass >= 0, [&] { return who + " has negative mass " + std::to_string(in.mass) + " kg"; });
  Require(in.mass == 0 || (in.mass >= kMinLinkMass && in.mass <= kMaxLinkMass), [&] {
    std::ostringstream os;
    os << who << " has mass " << in.mass << " kg; give 0 (massless) or a mass in [" << kMinLinkMass << ", "
       << kMaxLinkMass << "] kg";
    return os.str();
  });
  const double v[6] = {in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz};
  for (double x : v) Require(std::isfinite(x), who + " has a non-finite inertia entry");
  for (double x : v) {
    Require(std::abs(x) <= kMaxInertia, [&] {
      std::ostringstream os;
      os << who << " has an inertia entry " << x << " kg m^2 beyond +-" << kMaxInertia;
      return os.str();
    });
  }
  CheckPose(in.origin, who + " <inertial><origin>");
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  const double tol = 1e-9 * std::max(1.0, ev.cwiseAbs().maxCoeff());
  Require(ev.minCoeff() >= -tol, [&] {
    return who + " has a non-positive-definite inertia (a principal moment is " + std::to_string(ev.minCoeff()) +
           " kg m^2)";
  });
  Require(ev(0) + ev(1) >= ev(2) - tol, [&] {
    return who + " has an inertia that violates the triangle inequality (principal moments " +
           std::to_string(ev(0)) + ", " + std::to_string(ev(1)) + ", " + std::to_string(ev(2)) + ")";
  });
  Require(in.mass > 0 || ev.cwiseAbs().maxCoeff() == 0, who + " has zero mass but nonzero inertia");
  if (in.mass == 0) return;
  const SimTK::Transform X_BI = X_BL * ToTransform(in.origin);  // inertial frame in B
  SimTK::Mat33 I_I;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) I_I(r, c) = I(r, c);
  const SimTK::Mat33 R = X_BI.R().asMat33();
  const SimTK::Mat33 I_com_B = R * I_I * ~R;
  const SimTK::Vec3 c = X_BI.p();
  // Parallel axis: I_O = I_com + m (|c|^2 1 - c c^T) = I_com - m [c]x [c]x
  acc->inertia_origin += I_com_B - in.mass * Skew(c) * Skew(c);
  acc->first_moment += in.mass * c;
  acc->m += in.mass;
}

// The links ModelOptions::distal_feet takes as feet: none if the file has any <sphere>, else
// every leaf link whose own joint is fixed and whose body is not the root.
std::set<std::string> DistalFootLinks(const urdf::ModelInterface& urdf, const RobotModel& model) {
  std::set<std::string> out;
  for (const auto& [name, link] : urdf.links_) {
    for (const auto& col : link->collision_array)
      if (col && col->geometry && col->geometry->type == urdf::Geometry::SPHERE) return {};
  }
  for (const auto& [name, frame] : model.link_frames) {
    const auto link = urdf.getLink(name);
    if (link->child_links.empty() && link->parent_joint && link->parent_joint->type == urdf::Joint::FIXED &&
        frame.first != 0)
      out.insert(name);
  }
  return out;
}

}  // namespace

RobotModel ParseUrdf(const std::string& xml, const std::string& src, const ModelOptions& options) {
  RequireValid(options);
  std::map<std::string, double> home;
  const std::vector<XmlJoint> file_joints = ScanXml(xml, src, &home);

  // urdfdom logs some errors (e.g. an unparsable <inertial>) and still returns a model with the
  // value replaced by 0: any error-level message is an error here.
  std::string messages;
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfText(xml, &messages);
  if (!urdf || !messages.empty()) throw Error(src + ": " + (messages.empty() ? "not a valid URDF" : messages));

  RobotModel model;
  model.name = urdf->getName();
  model.source = src;

  // Order of children: as joints appear in the file.
  std::map<std::string, int> file_order;
  for (size_t i = 0; i < file_joints.size(); ++i) file_order[file_joints[i].name] = static_cast<int>(i);

  std::vector<MassAccumulator> mass;
  // Depth-first walk from the root, children in file order, so that bodies (and hence joints)
  // come out in pre-order: a whole leg before the next. A stack item is a link still to visit:
  // either welded into an existing body (joint == nullptr or fixed) or starting a new one.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int body;                  // body it belongs to (for a fixed joint) or the parent body
    SimTK::Transform X_BL;     // link frame in that body's frame (fixed) or X_PJ (moving)
    urdf::JointConstSharedPtr joint;  // moving joint that starts a new body, else nullptr
  };
  auto root = urdf->getRoot();
  Require(root != nullptr, src + ": no root link");
  BodySpec rootSpec;
  rootSpec.link = root->name;
  rootSpec.type = options.fixed_base ? JointType::kWeld : JointType::kFree;
  model.bodies.push_back(rootSpec);
  mass.emplace_back();

  std::vector<Item> stack{{root, 0, SimTK::Transform(), nullptr}};
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    if (it.joint) {  // a moving joint: create the body now (pre-order)
      const urdf::Joint& j = *it.joint;
      BodySpec b;
      b.link = it.link->name;
      b.parent = it.body;
      b.joint = j.name;
      b.X_PJ = it.X_BL;
      const SimTK::Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
      const std::string who = src + ": joint '" + j.name + "'";
      switch (j.type) {
        case urdf::Joint::REVOLUTE: b.type = JointType::kRevolute; break;
        case urdf::Joint::CONTINUOUS: b.type = JointType::kContinuous; break;
        case urdf::Joint::PRISMATIC: b.type = JointType::kPrismatic; break;
        default:
          throw Error(who + " has type '" +
                      (j.type == urdf::Joint::FLOATING ? std::string("floating") : std::string("planar")) +
                      "', which gaitlab does not support below the root (use revolute, continuous, "
                      "prismatic or fixed)");
      }
      Require(axis.norm() > 1e-12 && axis.isFinite(), who + " has a zero or non-finite axis");
      b.axis_J = SimTK::UnitVec3(axis);
      if (j.limits && b.type != JointType::kContinuous) {
        b.lower = j.limits->lower;
        b.upper = j.limits->upper;
        Require(std::isfinite(b.lower) && std::isfinite(b.upper) && b.lower <= b.upper,
                who + " has limits lower > upper or non-finite");
        if (b.lower == b.upper && b.lower == 0) {  // URDF idiom for "no position limits"
          b.lower = -SimTK::Infinity;
          b.upper = SimTK::Infinity;
        }
      }
      if (j.limits) {
        Require(j.limits->effort >= 0 && j.limits->velocity >= 0,
                who + " has a negative effort or velocity limit");
        if (j.limits->effort > 0) b.effort = j.limits->effort;
        if (j.limits->velocity > 0) b.velocity = j.limits->velocity;
      }
      if (j.dynamics) {
        Require(j.dynamics->damping >= 0 && std::isfinite(j.dynamics->damping),
                who + " has negative damping");
        b.damping = j.dynamics->damping;
      }
      model.bodies.push_back(b);
      mass.emplace_back();
      it.body = static_cast<int>(model.bodies.size()) - 1;
      it.X_BL = SimTK::Transform();
    }
    model.link_frames.push_back({it.link->name, {it.body, it.X_BL}});
    if (model.bodies[it.body].link != it.link->name) model.bodies[it.body].lumped_links.push_back(it.link->name);
    AddInertial(*it.link, it.X_BL, src, &mass[it.body]);

    std::vector<urdf::JointSharedPtr> kids(it.link->child_joints.begin(), it.link->child_joints.end());
    std::sort(kids.begin(), kids.end(), [&](const auto& x, const auto& y) {
      return file_order[x->name] < file_order[y->name];
    });
    // push in reverse so the first child in the file is visited first
    for (auto k = kids.rbegin(); k != kids.rend(); ++k) {
      const urdf::JointSharedPtr& j = *k;
      auto child = urdf->getLink(j->child_link_name);
      CheckPose(j->parent_to_joint_origin_transform, src + ": joint '" + j->name + "' <origin>");
      const SimTK::Transform X_BJ = it.X_BL * ToTransform(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) stack.push_back({child, it.body, X_BJ, nullptr});
      else stack.push_back({child, it.body, X_BJ, j});
    }
  }

  // Finish mass properties: COM and inertia about the COM in B.
  std::vector<int> moving_children(model.bodies.size(), 0);
  for (const auto& b : model.bodies)
    if (b.parent >= 0) ++moving_children[b.parent];
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    BodySpec& b = model.bodies[i];
    const MassAccumulator& a = mass[i];
    b.mass = a.m;
    b.com_B = a.m > 0 ? a.first_moment / a.m : SimTK::Vec3(0);
    b.inertia_com_B = a.inertia_origin + a.m * Skew(b.com_B) * Skew(b.com_B);
    if (b.mass == 0 && moving_children[i] == 0 && !(i == 0 && options.fixed_base))
      throw Error(src + ": link '" + b.link + "' is massless at the end of a chain (joint '" + b.joint +
                  "'); give it a mass or make its joint fixed");
  }
  Require(options.fixed_base || model.bodies[0].mass > 0 || moving_children[0] > 0,
          src + ": the floating root link '" + model.bodies[0].link + "' has no mass");

  for (int bi : model.JointBodies()) {
    const BodySpec& b = model.bodies[bi];
    auto h = home.find(b.joint);
    const double q = h != home.end() ? h->second : std::clamp(0.0, b.lower, b.upper);
    Require(q >= b.lower - 1e-12 && q <= b.upper + 1e-12,
            src + ": home position of joint '" + b.joint + "' is outside its limits");
    model.home_pose.push_back(q);
  }

  // Contact spheres.
  std::set<std::string> wanted(options.foot_links.begin(), options.foot_links.end());
  if (wanted.empty() && options.distal_feet) wanted = DistalFootLinks(*urdf, model);
  for (const auto& name : wanted)
    Require(urdf->getLink(name) != nullptr, src + ": unknown foot link '" + name + "'");
  for (const auto& [link_name, frame] : model.link_frames) {
    if (!wanted.empty() && !wanted.count(link_name)) continue;
    auto link = urdf->getLink(link_name);
    bool any = false;
    for (const auto& col : link->collision_array) {
      if (!col || !col->geometry || col->geometry->type != urdf::Geometry::SPHERE) continue;
      const double r = static_cast<const urdf::Sphere&>(*col->geometry).radius;
      Require(r > 0 && std::isfinite(r), src + ": link '" + link_name + "' has a sphere of radius <= 0");
      Require(r <= kMaxOffset, src + ": link '" + link_name + "' has a sphere larger than 1 km");
      CheckPose(col->origin, src + ": link '" + link_name + "' <collision><origin>");
      FootSpec f;
      f.link = link_name;
      f.body = frame.first;
      f.p_BS = (frame.second * ToTransform(col->origin)).p();
      f.radius = r;
      model.feet.push_back(f);
      any = true;
    }
    if (!any && !wanted.empty()) {
      FootSpec f;
      f.link = link_name;
      f.body = frame.first;
      f.p_BS = frame.second.p();
      f.radius = options.foot_radius;
      f.guessed = true;
      model.feet.push_back(f);
    }
  }
  // Order feet as the foot links were named (or file order of the walk).
  if (!options.foot_links.empty()) {
    std::vector<FootSpec> ordered;
    for (const auto& n : options.foot_links)
      for (const auto& f : model.feet)
        if (f.link == n) ordered.push_back(f);
    model.feet = ordered;
  }
  return model;
}

RobotModel LoadUrdf(const std::string& path, const ModelOptions& options) {
  return ParseUrdf(ReadFile(path, "URDF file"), path, options);
}

}  // namespace gaitlab
