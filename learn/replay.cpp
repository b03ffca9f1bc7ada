#include "learn/replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "lib/csv.h"
#include "lib/io.h"
#include "plant/robot_geometry.h"
#include "plant/terrain.h"

// The page's own template and script, and (when found at configure time) three.js with the
// controls and loaders it uses, are carried in the binary: the page is written from memory.
#define GAITLAB_INCBIN(sym, file)                                                                     \
  __asm__(".section .rodata\n.global " #sym "\n.hidden " #sym "\n.balign 16\n" #sym ":\n.incbin \"" file \
          "\"\n.global " #sym "_end\n.hidden " #sym "_end\n" #sym "_end:\n.byte 0\n.previous\n");       \
  extern "C" const char sym[];                                                                        \
  extern "C" const char sym##_end[];

GAITLAB_INCBIN(gaitlab_replay_html, GAITLAB_REPLAY_HTML)
GAITLAB_INCBIN(gaitlab_replay_js, GAITLAB_REPLAY_JS)
#ifdef GAITLAB_THREE_DIR
GAITLAB_INCBIN(gaitlab_three_js, GAITLAB_THREE_DIR "/three.min.js")
GAITLAB_INCBIN(gaitlab_orbit_js, GAITLAB_THREE_DIR "/examples/js/controls/OrbitControls.js")
GAITLAB_INCBIN(gaitlab_stl_js, GAITLAB_THREE_DIR "/examples/js/loaders/STLLoader.js")
GAITLAB_INCBIN(gaitlab_tga_js, GAITLAB_THREE_DIR "/examples/js/loaders/TGALoader.js")
GAITLAB_INCBIN(gaitlab_collada_js, GAITLAB_THREE_DIR "/examples/js/loaders/ColladaLoader.js")
#endif

namespace gaitlab {
namespace {

std::string Blob(const char* begin, const char* end) { return std::string(begin, end); }

}  // namespace

std::string Base64(const void* data, size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const unsigned v = (p[i] << 16) | (i + 1 < n ? p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < n ? k[(v >> 6) & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}

namespace {

// Float32 values, little-endian, as base64 (the page reads them into a Float32Array).
std::string F32(const std::vector<float>& v) { return Base64(v.data(), v.size() * sizeof(float)); }

Json Pose7(const SimTK::Transform& X) {
  const SimTK::Quaternion q = X.R().convertRotationToQuaternion();
  return Json::array({X.p()[0], X.p()[1], X.p()[2], q[0], q[1], q[2], q[3]});
}

const char* KindName(LinkShape::Kind k) {
  switch (k) {
    case LinkShape::Kind::kBox: return "box";
    case LinkShape::Kind::kCylinder: return "cylinder";
    case LinkShape::Kind::kSphere: return "sphere";
    case LinkShape::Kind::kCapsule: return "capsule";
    case LinkShape::Kind::kMesh: return "mesh";
  }
  return "box";
}

std::string Ext(const std::string& file) {
  std::string e = file.substr(file.find_last_of('.') + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string HtmlEscapeText(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
  return out;
}

// Fills the template's placeholders in the order they appear, each searched after the text put
// in for the one before, so that nothing inserted can be taken for a later placeholder.
void Replace(std::string* s, const std::string& key, const std::string& value, size_t* from) {
  const size_t at = s->find(key, *from);
  if (at == std::string::npos) throw Error("replay page template: no " + key);
  s->replace(at, key.size(), value);
  *from = at + value.size();
}

}  // namespace

void RequireReplayPages(const std::string& who) {
  Require(ReplayPagesAvailable(),
          who + ": this build has no three.js (Debian libjs-three: scripts/setup.sh installs it; then rebuild)");
}

bool ReplayPagesAvailable() {
#ifdef GAITLAB_THREE_DIR
  return true;
#else
  return false;
#endif
}

namespace {

// The tick of a live run (after the plant's step).
ReplayTick TickOf(const Plant& plant, const TrotController& ctrl) {
  ReplayTick k;
  k.t = plant.Time();
  k.X_GB = plant.BasePose();
  k.q = plant.JointPositions();
  k.tau = plant.AppliedTorques();
  k.v_base = plant.BaseVelocity()[1];
  k.rpy = plant.BaseRpy();
  for (int i = 0; i < kNumLegs; ++i) {
    const ContactSample c = plant.FootContact(ctrl.LegSet().Foot(i));
    k.foot_force[i] = c.force_G;
    k.contact[i] = c.in_contact;
    k.phase[i] = ctrl.Diagnostics().wcpg_phase[i];
  }
  k.phase_est = ctrl.Diagnostics().gain_phase[0];
  return k;
}

}  // namespace

ReplayRecorder::ReplayRecorder(std::shared_ptr<const RobotModel> model, const PlantParams& params, double duration,
                               ReplayOptions options)
    : model_(std::move(model)), params_(params), options_(std::move(options)) {
  Require(options_.frame_rate > 0 && options_.plot_rate > 0 && options_.max_frames > 1,
          "replay: frame and plot rates must be > 0");
  frame_dt_ = std::max(1.0 / options_.frame_rate, duration / options_.max_frames);
  plot_dt_ = std::max(1.0 / options_.plot_rate, duration / (4.0 * options_.max_frames));
}

constexpr double kTimeEps = 1e-9;  // s, a sample due at t is taken by a tick at t - kTimeEps

bool ReplayRecorder::Due(double t) const {
  return first_ || t >= next_frame_ - kTimeEps || t >= next_plot_ - kTimeEps;
}

void ReplayRecorder::RecordContacts(double t, const std::array<bool, kNumLegs>& contact) {
  if (first_) {
    next_frame_ = next_plot_ = t;
    contact_ = contact;
    for (int i = 0; i < kNumLegs; ++i)
      if (contact[i]) events_.push_back({t, double(i), 1.0});
    first_ = false;
  }
  for (int i = 0; i < kNumLegs; ++i)
    if (contact[i] != contact_[i]) {
      events_.push_back({t, double(i), contact[i] ? 1.0 : 0.0});
      contact_[i] = contact[i];
    }
}

void ReplayRecorder::Add(const ReplayTick& tick) {
  RecordContacts(tick.t, tick.contact);
  if (tick.t >= next_frame_ - kTimeEps) {
    frames_.push_back(tick);
    next_frame_ += frame_dt_;
  }
  if (tick.t >= next_plot_ - kTimeEps) {
    plots_.push_back(tick);
    next_plot_ += plot_dt_;
  }
}

TrotObserver ReplayRecorder::Observer() {
  return [this](const Plant& plant, const TrotController& ctrl) {
    if (Due(plant.Time())) return Add(TickOf(plant, ctrl));
    std::array<bool, kNumLegs> contact;
    for (int i = 0; i < kNumLegs; ++i) contact[i] = plant.FootContact(ctrl.LegSet().Foot(i)).in_contact;
    RecordContacts(plant.Time(), contact);
  };
}

std::string ReplayRecorder::Page() const {
  RequireReplayPages("replay page");
  Require(!frames_.empty(), "replay page: the run has no ticks");
  Plant plant(model_, params_);
  const RobotGeometry geometry = LoadRobotGeometry(*model_);
  const int nb = static_cast<int>(model_->bodies.size());
  const int nj = plant.NumJoints();
  const Legs legs(*model_);

  Json data;
  data["title"] = options_.title.empty() ? model_->name + " replay" : options_.title;
  data["robot"] = model_->name;
  data["summary"] = options_.summary;
  data["notes"] = geometry.notes;
  data["weight"] = plant.Weight();
  data["legs"] = Json::array();
  for (int i = 0; i < kNumLegs; ++i) data["legs"].push_back(LegName(i));
  Json links = Json::array();
  std::map<std::string, std::string> mesh_data;
  for (const LinkGeometry& l : geometry.links) {
    Json shapes = Json::array();
    for (const LinkShape& s : l.shapes) {
      Json js{{"kind", KindName(s.kind)}, {"pose", Pose7(s.X_LS)},
              {"size", {s.size[0], s.size[1], s.size[2]}}, {"from", s.origin}};
      if (s.rgba[0] >= 0) js["rgba"] = {s.rgba[0], s.rgba[1], s.rgba[2], s.rgba[3]};
      if (s.kind == LinkShape::Kind::kMesh) {
        if (!mesh_data.count(s.mesh_file)) {
          const std::string bytes = ReadFile(s.mesh_file, "mesh file");
          mesh_data[s.mesh_file] = Base64(bytes.data(), bytes.size());
        }
        js["mesh"] = s.mesh_file;
        js["format"] = Ext(s.mesh_file);
        js["scale"] = {s.mesh_scale[0], s.mesh_scale[1], s.mesh_scale[2]};
      }
      shapes.push_back(js);
    }
    links.push_back({{"name", l.name}, {"body", l.body}, {"X_BL", Pose7(l.X_BL)}, {"shapes", shapes}});
  }
  data["links"] = links;
  data["meshes"] = mesh_data;
  data["bodies"] = nb;

  // Poses of every body, and where each foot is, at the display frames.
  std::vector<float> t, pose, feet, force;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const ReplayTick& k : frames_) {
    plant.SetBasePose(k.X_GB);
    plant.SetJointPositions(k.q);
    t.push_back(float(k.t));
    for (int b = 0; b < nb; ++b) {
      const SimTK::Transform X = plant.BodyPose(b);
      const SimTK::Quaternion q = X.R().convertRotationToQuaternion();
      for (int c = 0; c < 3; ++c) pose.push_back(float(X.p()[c]));
      for (int c = 0; c < 4; ++c) pose.push_back(float(q[c]));
    }
    for (int i = 0; i < kNumLegs; ++i) {
      const int foot = legs.Foot(i);
      const SimTK::Vec3 p = plant.FootPosition(foot);
      const SimTK::Vec3 normal(plant.GroundNormal(p));
      const SimTK::Vec3 bottom = p - model_->feet[foot].radius * normal;
      const SimTK::Vec3 F = k.normal_force_only ? k.foot_force[i][2] * normal : k.foot_force[i];
      for (int c = 0; c < 3; ++c) feet.push_back(float(bottom[c]));
      for (int c = 0; c < 3; ++c) force.push_back(float(F[c]));
      for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], bottom[c]), hi[c] = std::max(hi[c], bottom[c]);
    }
  }
  data["frames"] = {{"n", frames_.size()}, {"t", F32(t)}, {"pose", F32(pose)}, {"feet", F32(feet)},
                    {"force", F32(force)}};
  data["duration"] = frames_.back().t - frames_.front().t;
  data["t0"] = frames_.front().t;
  Json events = Json::array();
  for (const auto& e : events_) events.push_back({e[0], int(e[1]), int(e[2])});
  data["events"] = events;

  // Plots: speed, roll/pitch, gait phase, joint torques.
  std::vector<float> pt, vx, vy, roll, pitch, ph_est;
  std::vector<std::vector<float>> ph(kNumLegs), tau(nj);
  for (const ReplayTick& k : plots_) {
    pt.push_back(float(k.t));
    const double yaw = k.rpy.yaw;
    vx.push_back(float(std::cos(yaw) * k.v_base[0] + std::sin(yaw) * k.v_base[1]));
    vy.push_back(float(-std::sin(yaw) * k.v_base[0] + std::cos(yaw) * k.v_base[1]));
    roll.push_back(float(k.rpy.roll));
    pitch.push_back(float(k.rpy.pitch));
    ph_est.push_back(float(k.phase_est));
    for (int i = 0; i < kNumLegs; ++i) ph[i].push_back(float(k.phase[i]));
    for (int j = 0; j < nj && j < k.tau.size(); ++j) tau[j].push_back(float(k.tau[j]));
  }
  Json series = Json::array();
  auto add = [&](const std::string& name, int panel, const std::vector<float>& v) {
    series.push_back({{"name", name}, {"panel", panel}, {"data", F32(v)}});
  };
  add("forward", 0, vx);
  add("lateral", 0, vy);
  add("roll", 1, roll);
  add("pitch", 1, pitch);
  for (int i = 0; i < kNumLegs; ++i) add(std::string("phase ") + LegName(i), 2, ph[i]);
  add("estimator", 2, ph_est);
  for (int j = 0; j < nj; ++j) add(plant.JointName(j), 3, tau[j]);
  data["plots"] = {{"n", pt.size()}, {"t", F32(pt)}, {"series", series},
                   {"panels", {"speed (m/s)", "roll / pitch (rad)", "gait phase (rad) and stance", "joint torque (Nm)"}}};

  // The ground under the run: heights on a grid around every foot position, 1 m beyond.
  const auto terrain = MakeTerrain(params_.ground);
  const double margin = 1.0;
  const double x0 = lo[0] - margin, x1 = hi[0] + margin, y0 = lo[1] - margin, y1 = hi[1] + margin;
  // A plane is exact on any grid; a height field gets 2 cm cells, or coarser to stay near 40k points.
  const double cell = terrain->IsPlane() ? std::max(x1 - x0, y1 - y0) / 16
                                         : std::max(0.02, std::sqrt((x1 - x0) * (y1 - y0) / 4e4));
  const int nx = static_cast<int>(std::ceil((x1 - x0) / cell)) + 1, ny = static_cast<int>(std::ceil((y1 - y0) / cell)) + 1;
  std::vector<float> z;
  z.reserve(size_t(nx) * ny);
  double dx, dy;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) z.push_back(float(terrain->Height(x0 + ix * cell, y0 + iy * cell, &dx, &dy)));
  data["ground"] = {{"x0", x0}, {"y0", y0}, {"cell", cell}, {"nx", nx}, {"ny", ny}, {"z", F32(z)},
                    {"describe", terrain->Describe()}};

  // No "</" may reach the page inside a <script>: JSON allows "<\/" for it.
  std::string json = data.dump();
  std::string safe;
  safe.reserve(json.size() + 64);
  for (size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      safe += "<\\/";
      ++i;
    } else {
      safe += json[i];
    }
  }

  std::string page = Blob(gaitlab_replay_html, gaitlab_replay_html_end);
  std::string libs;
#ifdef GAITLAB_THREE_DIR
  libs = Blob(gaitlab_three_js, gaitlab_three_js_end) + "\n" + Blob(gaitlab_orbit_js, gaitlab_orbit_js_end);
  if (!mesh_data.empty())
    libs += "\n" + Blob(gaitlab_stl_js, gaitlab_stl_js_end) + "\n" + Blob(gaitlab_tga_js, gaitlab_tga_js_end) + "\n" +
            Blob(gaitlab_collada_js, gaitlab_collada_js_end);
#endif
  size_t at = 0;
  Replace(&page, "GAITLAB:TITLE", HtmlEscapeText(data["title"].get<std::string>()), &at);
  Replace(&page, "<!--GAITLAB:REPORT-->", report_, &at);
  Replace(&page, "/*GAITLAB:LIBRARIES*/", libs, &at);
  Replace(&page, "/*GAITLAB:DATA*/", safe, &at);
  Replace(&page, "/*GAITLAB:SCRIPT*/", Blob(gaitlab_replay_js, gaitlab_replay_js_end), &at);
  return page;
}

void ReplayRecorder::Write(const std::string& path) const { WriteFileAtomic(path, Page()); }

void RecordCsv(const std::string& csv_path, const RobotModel& model, ReplayRecorder* recorder) {  const std::string text = ReadFile(csv_path, "trajectory CSV");
  std::istringstream in(text);
  std::string line;
  Require(static_cast<bool>(std::getline(in, line)), csv_path + ": empty (expected a `gaitlab simulate --out` CSV)");
  const std::vector<std::string> names = SplitCsvLine(line);
  auto col = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    Require(it != names.end(), csv_path + ": no column '" + name + "' (expected a `gaitlab simulate --out` CSV of " +
                                   model.name + ")");
    return static_cast<int>(it - names.begin());
  };
  const std::vector<int> joints = model.JointBodies();  // Plant joint order
  const int nj = static_cast<int>(joints.size());
  const int c_t = col("t");
  const std::array<int, 3> c_p{col("x"), col("y"), col("z")}, c_rpy{col("roll"), col("pitch"), col("yaw")},
      c_v{col("vx"), col("vy"), col("vz")};
  std::vector<int> c_q(nj), c_tau(nj);
  for (int j = 0; j < nj; ++j) {
    const std::string& name = model.bodies[static_cast<size_t>(joints[static_cast<size_t>(j)])].joint;
    c_q[j] = col("q_" + name);
    c_tau[j] = col("tau_" + name);
  }
  std::array<int, kNumLegs> c_fz, c_ph;
  for (int i = 0; i < kNumLegs; ++i) {
    c_fz[i] = col("fz_" + std::string(LegName(i)));
    c_ph[i] = col("phase_" + std::string(LegName(i)));
  }
  const int c_est = col("phase_est");
  std::vector<double> v(names.size());
  long row = 1;
  ReplayTick k;
  k.q.resize(nj);
  k.tau.resize(nj);
  k.normal_force_only = true;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const char* p = line.c_str();
    for (size_t c = 0; c < names.size(); ++c) {
      char* end = nullptr;
      v[c] = std::strtod(p, &end);
      Require(end != p && std::isfinite(v[c]),
              csv_path + ":" + std::to_string(row) + ": column '" + names[c] + "' is not a finite number");
      p = end;
      if (c + 1 < names.size()) {
        Require(*p == ',', csv_path + ":" + std::to_string(row) + ": expected " + std::to_string(names.size()) +
                               " comma-separated values");
        ++p;
      }
    }
    k.t = v[c_t];
    k.rpy = {v[c_rpy[0]], v[c_rpy[1]], v[c_rpy[2]]};
    k.X_GB = SimTK::Transform(SimTK::Rotation(SimTK::BodyRotationSequence, k.rpy.yaw, SimTK::ZAxis, k.rpy.pitch,
                                              SimTK::YAxis, k.rpy.roll, SimTK::XAxis),
                              SimTK::Vec3(v[c_p[0]], v[c_p[1]], v[c_p[2]]));
    k.v_base = SimTK::Vec3(v[c_v[0]], v[c_v[1]], v[c_v[2]]);
    for (int j = 0; j < nj; ++j) k.q[j] = v[c_q[j]], k.tau[j] = v[c_tau[j]];
    for (int i = 0; i < kNumLegs; ++i) {
      const double fz = v[c_fz[i]];
      k.contact[i] = fz > 0;
      k.foot_force[i] = SimTK::Vec3(0, 0, fz);
      k.phase[i] = v[c_ph[i]];
    }
    k.phase_est = v[c_est];
    recorder->Add(k);
  }
  Require(row > 1, csv_path + ": no rows");
}

}  // namespace gaitlab
