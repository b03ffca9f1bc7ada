#include "plant/mujoco/mujoco_plant.h"

#include <mujoco/mujoco.h>
#include <tinyxml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "lib/error.h"
#include "lib/io.h"
#include "plant/plant.h"
#include "plant/scenarios.h"

namespace gaitlab {

namespace fs = std::filesystem;

namespace {

constexpr const char* kGroundLink = "gaitlab_ground";

// A scratch folder for MuJoCo's file-based loader, removed with it.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "gaitlab-mujoco-XXXXXX").string();
    Require(mkdtemp(tmpl.data()) != nullptr, "bench --compare mujoco: cannot make a folder under " +
                                                 fs::temp_directory_path().string());
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The URDF as MuJoCo's compiler should see it: no visual or collision geometry of its own (mesh
// files need not exist), gaitlab's foot spheres as the only collision geometry of the links, a
// floating joint from the world to the root (MuJoCo would fuse a root without a joint into the
// world), a ground box whose top face is gaitlab's ground plane, fixed joints fused as gaitlab
// lumps them, and massless links bounded so that MuJoCo accepts them. Everything else -- masses,
// inertias, frames, axes, limits, damping -- is MuJoCo's own reading of the file.
std::string UrdfForMujoco(const RobotModel& model, const PlantParams& params) {
  const std::string& urdf_path = model.source;
  TiXmlDocument doc;
  const std::string text = ReadFile(urdf_path, "URDF");
  doc.Parse(text.c_str());
  Require(!doc.Error(), "bench --compare mujoco: " + urdf_path + ": " + doc.ErrorDesc());
  TiXmlElement* robot = doc.RootElement();
  Require(robot && std::string(robot->Value()) == "robot", "bench --compare mujoco: " + urdf_path +
                                                               ": no <robot> element");
  for (TiXmlElement* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link"))
    for (const char* tag : {"visual", "collision"})
      while (TiXmlElement* g = link->FirstChildElement(tag)) link->RemoveChild(g);
  while (TiXmlElement* old = robot->FirstChildElement("mujoco")) robot->RemoveChild(old);

  auto collision = [](const std::string& xyz, TiXmlElement shape) {
    TiXmlElement c("collision"), origin("origin"), geometry("geometry");
    origin.SetAttribute("xyz", xyz);
    geometry.InsertEndChild(shape);
    c.InsertEndChild(origin);
    c.InsertEndChild(geometry);
    return c;
  };
  auto find_link = [&](const std::string& name) {
    for (TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
      if (const char* n = l->Attribute("name"); n && name == n) return l;
    throw Error("bench --compare mujoco: " + urdf_path + " has no link '" + name + "'");
  };
  for (const FootSpec& foot : model.feet) {
    TiXmlElement sphere("sphere");
    sphere.SetAttribute("radius", Num(foot.radius));
    find_link(model.bodies[foot.body].link)
        ->InsertEndChild(collision(Num(foot.p_BS[0]) + " " + Num(foot.p_BS[1]) + " " + Num(foot.p_BS[2]), sphere));
  }
  auto add_joint = [&](const char* name, const char* type, const std::string& parent, const std::string& child) {
    TiXmlElement joint("joint"), p("parent"), c("child");
    joint.SetAttribute("name", name);
    joint.SetAttribute("type", type);
    p.SetAttribute("link", parent);
    c.SetAttribute("link", child);
    joint.InsertEndChild(p);
    joint.InsertEndChild(c);
    robot->InsertEndChild(joint);
  };
  TiXmlElement world("link"), ground("link"), box("box");
  world.SetAttribute("name", "world");
  ground.SetAttribute("name", kGroundLink);
  box.SetAttribute("size", "400 400 1");
  ground.InsertEndChild(collision("0 0 " + Num(params.ground.height - 0.5), box));
  robot->InsertEndChild(world);
  robot->InsertEndChild(ground);
  add_joint("gaitlab_root", "floating", "world", model.bodies[0].link);
  add_joint("gaitlab_ground", "fixed", "world", kGroundLink);

  TiXmlElement mujoco("mujoco"), compiler("compiler");
  compiler.SetAttribute("fusestatic", "true");
  compiler.SetAttribute("discardvisual", "true");
  compiler.SetAttribute("boundmass", "1e-6");
  compiler.SetAttribute("boundinertia", "1e-10");
  mujoco.InsertEndChild(compiler);
  robot->InsertEndChild(mujoco);
  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

mjModel* Load(const fs::path& file, const std::string& what) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(file.string().c_str(), nullptr, error, sizeof error);
  Require(m != nullptr, "bench --compare mujoco: MuJoCo cannot load " + what + ": " + error);
  return m;
}

}  // namespace

std::string MujocoPlant::Version() { return mj_versionString(); }

MujocoPlant::MujocoPlant(const RobotModel& model, const PlantParams& params, double step) {
  Require(fs::is_regular_file(model.source),
          "bench --compare mujoco: robot '" + model.name + "' has no URDF file to give MuJoCo (source '" +
              model.source + "')");
  Require(params.ground.slope == 0 && params.ground.type == "plane",
          "bench --compare mujoco: only flat ground (ground.type = plane, ground.slope = 0)");
  {
    TempDir dir;
    WriteFileAtomic((dir.path / "robot.urdf").string(), UrdfForMujoco(model, params));
    m_ = Load(dir.path / "robot.urdf", model.source);
  }
  d_ = mj_makeData(m_);
  m_->opt.timestep = step;
  m_->opt.integrator = mjINT_EULER;
  m_->opt.gravity[0] = m_->opt.gravity[1] = 0;
  m_->opt.gravity[2] = -params.sim.gravity;
  // The collision geometry is the feet and the ground alone; find each foot's sphere by its body
  // and centre.
  for (int g = 0; g < m_->ngeom; ++g)
    if (m_->geom_type[g] == mjGEOM_BOX && m_->geom_bodyid[g] == 0) floor_geom_ = g;
  Require(floor_geom_ >= 0, "bench --compare mujoco: MuJoCo's model lost the ground box");
  for (const FootSpec& foot : model.feet) {
    int found = -1;
    for (int g = 0; g < m_->ngeom; ++g) {
      const char* body = mj_id2name(m_, mjOBJ_BODY, m_->geom_bodyid[g]);
      if (m_->geom_type[g] != mjGEOM_SPHERE || !body || model.bodies[foot.body].link != body) continue;
      const mjtNum* pos = m_->geom_pos + 3 * g;
      if (std::abs(pos[0] - foot.p_BS[0]) + std::abs(pos[1] - foot.p_BS[1]) + std::abs(pos[2] - foot.p_BS[2]) < 1e-6)
        found = g;
    }
    Require(found >= 0, "bench --compare mujoco: MuJoCo's model has no sphere for the foot on '" + foot.link + "'");
    foot_geoms_.push_back(found);
  }
  std::vector<int> geoms = foot_geoms_;
  geoms.push_back(floor_geom_);
  for (int g : geoms) {
    m_->geom_friction[3 * g + 0] = params.contact.static_friction;  // torsion and rolling: MuJoCo's defaults
    m_->geom_condim[g] = 3;
  }
  // gaitlab's joints, in its order, by their URDF names.
  for (int b : model.JointBodies()) {
    const BodySpec& spec = model.bodies[b];
    const int id = mj_name2id(m_, mjOBJ_JOINT, spec.joint.c_str());
    Require(id >= 0, "bench --compare mujoco: MuJoCo's model has no joint '" + spec.joint + "'");
    joint_qpos_.push_back(m_->jnt_qposadr[id]);
    joint_dof_.push_back(m_->jnt_dofadr[id]);
    effort_.push_back(params.limits.saturate_effort ? spec.effort : INFINITY);
  }
  Require(m_->nv == 6 + NumJoints(), "bench --compare mujoco: MuJoCo's model has " + std::to_string(m_->nv) +
                                         " degrees of freedom, gaitlab's " + std::to_string(6 + NumJoints()));
  SetContactTimeConstant(0.02);
}

MujocoPlant::~MujocoPlant() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double MujocoPlant::TotalMass() const {
  double sum = 0;
  for (int b = 0; b < m_->nbody; ++b) sum += m_->body_mass[b];
  return sum;
}

double MujocoPlant::Time() const { return d_->time; }

void MujocoPlant::SetContactTimeConstant(double timeconst, double dampratio) {
  std::vector<int> geoms = foot_geoms_;
  geoms.push_back(floor_geom_);
  for (int g : geoms) {
    m_->geom_solref[mjNREF * g + 0] = timeconst;
    m_->geom_solref[mjNREF * g + 1] = dampratio;
  }
}

void MujocoPlant::SetState(const Eigen::Vector3d& p, const Eigen::Vector4d& quat, const SimTK::Vector& q) {
  mj_resetData(m_, d_);
  for (int i = 0; i < 3; ++i) d_->qpos[i] = p[i];
  for (int i = 0; i < 4; ++i) d_->qpos[3 + i] = quat[i];
  for (int j = 0; j < NumJoints(); ++j) d_->qpos[joint_qpos_[j]] = q[j];
  mj_forward(m_, d_);
}

SimTK::Vector MujocoPlant::JointPositions() const {
  SimTK::Vector q(NumJoints());
  for (int j = 0; j < NumJoints(); ++j) q[j] = d_->qpos[joint_qpos_[j]];
  return q;
}

SimTK::Vector MujocoPlant::JointVelocities() const {
  SimTK::Vector u(NumJoints());
  for (int j = 0; j < NumJoints(); ++j) u[j] = d_->qvel[joint_dof_[j]];
  return u;
}

Eigen::Vector3d MujocoPlant::BasePosition() const { return {d_->qpos[0], d_->qpos[1], d_->qpos[2]}; }

Eigen::Vector2d MujocoPlant::BaseRollPitch() const {
  mjtNum R[9];
  mju_quat2Mat(R, d_->qpos + 3);  // row-major
  const double pitch = std::asin(std::clamp(-R[6], -1.0, 1.0));
  const double roll = std::atan2(R[7], R[8]);
  return {roll, pitch};
}

void MujocoPlant::Step(const SimTK::Vector& tau) {
  mju_zero(d_->qfrc_applied, m_->nv);
  for (int j = 0; j < NumJoints(); ++j) d_->qfrc_applied[joint_dof_[j]] = std::clamp(tau[j], -effort_[j], effort_[j]);
  mj_step(m_, d_);
}

Eigen::MatrixXd MujocoPlant::JointMassMatrix() const {
  mj_forward(m_, d_);
  std::vector<mjtNum> M(m_->nv * m_->nv);
  mj_fullM(m_, M.data(), d_->qM);
  Eigen::MatrixXd out(NumJoints(), NumJoints());
  for (int i = 0; i < NumJoints(); ++i)
    for (int k = 0; k < NumJoints(); ++k) out(i, k) = M[joint_dof_[i] * m_->nv + joint_dof_[k]];
  return out;
}

Eigen::VectorXd MujocoPlant::JointGravityTorques() const {
  std::vector<mjtNum> qvel(d_->qvel, d_->qvel + m_->nv);
  mju_zero(d_->qvel, m_->nv);
  mj_forward(m_, d_);
  Eigen::VectorXd out(NumJoints());
  for (int j = 0; j < NumJoints(); ++j) out[j] = -d_->qfrc_bias[joint_dof_[j]];  // bias = -gravity at rest
  mju_copy(d_->qvel, qvel.data(), m_->nv);
  mj_forward(m_, d_);
  return out;
}

double MujocoPlant::MeanFootPenetration(int* touching) const {
  double sum = 0;
  int n = 0;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    const bool foot = std::find(foot_geoms_.begin(), foot_geoms_.end(), c.geom1) != foot_geoms_.end() ||
                      std::find(foot_geoms_.begin(), foot_geoms_.end(), c.geom2) != foot_geoms_.end();
    if (foot && c.dist < 0) {
      sum += -c.dist;
      ++n;
    }
  }
  if (touching) *touching = n;
  return n ? sum / n : 0;
}

MujocoFigures MujocoTrotPattern(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                                double step, double frequency, double lift) {
  MujocoFigures out;
  out.version = MujocoPlant::Version();
  out.step = step;
  // gaitlab's pattern and start state.
  Plant plant(model, params);
  const TrotPattern pattern = MakeTrotPattern(plant, frequency, lift);
  const SimTK::Transform X0 = plant.BasePose();
  const SimTK::Quaternion q0(X0.R());
  const Eigen::Vector3d p0(X0.p()[0], X0.p()[1], X0.p()[2]);
  const Eigen::Vector4d quat0(q0[0], q0[1], q0[2], q0[3]);
  // gaitlab's standing penetration after settling under the standing hold (scenarios.h); MuJoCo
  // stands under the same hold, applied to its own joint state.
  Plant stand(model, params);
  const JointHold standing = StandOnGround(stand, 0.0);
  const double settle = 0.5;
  const int ticks = TickCount(settle, params.sim.control_period, "bench settle");
  for (int k = 0; k < ticks; ++k) stand.Step(standing.Torques(stand));
  double sum = 0;
  int touching = 0;
  for (int f = 0; f < stand.NumFeet(); ++f) {
    const ContactSample c = stand.FootContact(f);
    if (c.in_contact) sum += c.penetration, ++touching;
  }
  out.target_penetration = touching ? sum / touching : 0;

  MujocoPlant mj(*model, params, step);
  const int settle_steps = int(std::lround(settle / step));
  auto standing_penetration = [&](double timeconst) {
    mj.SetContactTimeConstant(timeconst);
    mj.SetState(p0, quat0, pattern.q_home);
    for (int k = 0; k < settle_steps; ++k) mj.Step(standing.Torques(mj.JointPositions(), mj.JointVelocities()));
    return mj.MeanFootPenetration();
  };
  // Penetration grows with the time constant (about as its square): bisect on its logarithm,
  // from MuJoCo's smallest advisable value (two steps) up.
  double lo = std::log(2 * step), hi = std::log(0.2);
  if (standing_penetration(std::exp(lo)) >= out.target_penetration) {
    hi = lo;
  } else {
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (standing_penetration(std::exp(mid)) < out.target_penetration ? lo : hi) = mid;
    }
  }
  out.timeconst = std::exp(hi);
  out.penetration = standing_penetration(out.timeconst);

  mj.SetState(p0, quat0, pattern.q_home);
  const int steps = int(std::lround(duration / step));
  double wall = 0;
  for (int k = 0; k < steps; ++k) {
    const SimTK::Vector tau = pattern.Torques(mj.Time(), mj.JointPositions(), mj.JointVelocities());
    const auto t0 = std::chrono::steady_clock::now();
    mj.Step(tau);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Eigen::Vector2d rp = mj.BaseRollPitch();
    if (mj.BasePosition()[2] < 0.5 * p0[2] || std::abs(rp[0]) > 1 || std::abs(rp[1]) > 1) out.fell = true;
  }
  out.sim_time = steps * step;
  out.wall_time = wall;
  out.rtf = wall > 0 ? out.sim_time / wall : 0;
  return out;
}

}  // namespace gaitlab
