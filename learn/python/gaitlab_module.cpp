// The gaitlab Python module (pybind11): what researchers script around the CLI.
//
//   import gaitlab
//   robot = gaitlab.Robot("anymal_b")                       # a folder of data/robots, or a URDF path
//   summary, traj = gaitlab.simulate(robot, speed=0.75, duration=5)   # dict, dict of NumPy arrays
//   table = gaitlab.GaitRuntime("data/robots/hyq/gait_table/runtime.json")
//   q = table.predict(1.0)                                   # means and sds of every parameter
//   kp, sd = table.gain("kp", "KFE", 1.2, q)                 # the impedance schedule at a phase
//   curve = gaitlab.learning_curve("out/learn")              # learning_curve.csv as arrays
//
// Robot loading and parameters go through the CLI's own plumbing (learn/cli/common.h: robot
// folders, profiles, derived defaults, --set overrides), so a script and `gaitlab simulate` given
// the same arguments run the same trajectory.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "gait/robot_defaults.h"
#include "gait/trot_sim.h"
#include "learn/cli/common.h"
#include "learn/runtime/gait_runtime.h"
#include "lib/csv.h"
#include "lib/io.h"

namespace py = pybind11;

namespace gaitlab {
namespace {

struct PyRobot {
  cli::RobotArgs args;
  std::shared_ptr<const RobotModel> model;
};

PyRobot MakeRobot(const std::string& name_or_urdf, const std::vector<std::string>& sets) {
  PyRobot r;
  if (name_or_urdf.size() > 5 && name_or_urdf.substr(name_or_urdf.size() - 5) == ".urdf")
    r.args.urdf = name_or_urdf;
  else
    r.args.robot = name_or_urdf;
  r.args.sets = sets;
  r.model = r.args.LoadModel();
  return r;
}

py::object ToPython(const Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::array_t<double> Matrix(const std::vector<double>& v, size_t cols) {
  const size_t rows = cols ? v.size() / cols : 0;
  py::array_t<double> a({rows, cols});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::tuple Simulate(const PyRobot& robot, double speed, double duration, const std::string& params,
                   const std::string& table, uint64_t seed, const std::vector<std::string>& sets) {
  cli::RobotArgs args = robot.args;
  args.sets.insert(args.sets.end(), sets.begin(), sets.end());
  const auto& model = robot.model;
  const Legs legs(*model);
  const RobotDefaults defaults = DeriveDefaults(*model, legs);
  Require(params.empty() || table.empty(), "simulate: params and table are mutually exclusive");
  TrotPolicy policy = cli::LoadTrotPolicy(*model, legs, speed, params, table);
  TrotParams trot;
  const PlantParams plant = args.LoadTrotParams(defaults, &policy, &trot);
  TrotRunOptions opt;
  opt.duration = duration;
  opt.target_speed = speed;
  opt.seed = seed;
  const int nj = static_cast<int>(model->JointBodies().size());
  std::vector<double> t, base, q, qd, tau, contact, phase;
  const TrotSummary s = [&] {
    py::gil_scoped_release release;  // the run is pure C++: other Python threads may go on
    return RunTrot(model, plant, policy, trot, opt, [&](const Plant& p, const TrotController& c) {
      t.push_back(p.Time());
      const SimTK::Transform X = p.BasePose();
      const Rpy rpy = p.BaseRpy();
      for (double v : {X.p()[0], X.p()[1], X.p()[2], rpy.roll, rpy.pitch, rpy.yaw}) base.push_back(v);
      const SimTK::Vector qj = p.JointPositions(), uj = p.JointVelocities();
      for (int j = 0; j < nj; ++j) q.push_back(qj[j]), qd.push_back(uj[j]), tau.push_back(p.AppliedTorques()[j]);
      for (int i = 0; i < kNumLegs; ++i) {
        contact.push_back(p.FootContact(c.LegSet().Foot(i)).normal_force);
        phase.push_back(c.Diagnostics().wcpg_phase[i]);
      }
    });
  }();
  Json summary = SummaryToJson(s);
  summary["robot"] = model->name;
  summary["speed"] = speed;
  py::dict traj;
  py::array_t<double> ta(t.size());
  std::copy(t.begin(), t.end(), ta.mutable_data());
  traj["t"] = ta;
  traj["base"] = Matrix(base, 6);  // x, y, z, roll, pitch, yaw
  traj["q"] = Matrix(q, static_cast<size_t>(nj));
  traj["qd"] = Matrix(qd, static_cast<size_t>(nj));
  traj["tau"] = Matrix(tau, static_cast<size_t>(nj));
  traj["foot_force"] = Matrix(contact, kNumLegs);  // N, normal, legs LF RF LH RH
  traj["phase"] = Matrix(phase, kNumLegs);
  return py::make_tuple(ToPython(summary), traj);
}

py::dict LearningCurve(const std::string& dir) {
  const std::string path = dir + "/learning_curve.csv";
  std::istringstream in(ReadFile(path, "learning curve"));
  std::string line;
  Require(static_cast<bool>(std::getline(in, line)), path + ": empty");
  const std::vector<std::string> names = SplitCsvLine(line);
  std::vector<std::vector<double>> cols(names.size());
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    for (size_t c = 0; c < names.size(); ++c) {
      Require(static_cast<bool>(std::getline(ss, cell, ',')), path + ":" + std::to_string(row) + ": too few columns");
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      Require(end != cell.c_str(), path + ":" + std::to_string(row) + ": column '" + names[c] + "' is not a number");
      cols[c].push_back(v);
    }
  }
  py::dict out;
  for (size_t c = 0; c < names.size(); ++c) {
    py::array_t<double> a(cols[c].size());
    std::copy(cols[c].begin(), cols[c].end(), a.mutable_data());
    out[py::str(names[c])] = a;
  }
  return out;
}

runtime::GainKind KindOf(const std::string& k) {
  if (k == "kp") return runtime::kKp;
  if (k == "kd") return runtime::kKd;
  throw Error("gain kind '" + k + "' is not kp or kd");
}

runtime::JointGroupIndex GroupOf(const std::string& g) {
  if (g == "HAA") return runtime::kHaa;
  if (g == "HFE") return runtime::kHfe;
  if (g == "KFE") return runtime::kKfe;
  throw Error("joint group '" + g + "' is not HAA, HFE or KFE");
}

}  // namespace
}  // namespace gaitlab

PYBIND11_MODULE(gaitlab, m) {
  using namespace gaitlab;
  m.doc() = "gaitlab: compliant trotting gaits for quadrupeds (Simbody plant, WCPG trot controller, gait tables)";
  py::register_exception<Error>(m, "Error", PyExc_ValueError);

  py::class_<PyRobot>(m, "Robot")
      .def(py::init(&MakeRobot), py::arg("name_or_urdf") = "hyq", py::arg("set") = std::vector<std::string>{},
           "A robot: a folder name under data/robots (with its profile) or a URDF path; set: group.field=value")
      .def_property_readonly("name", [](const PyRobot& r) { return r.model->name; })
      .def_property_readonly("mass", [](const PyRobot& r) { return r.model->TotalMass(); })
      .def_property_readonly("urdf", [](const PyRobot& r) { return r.model->source; })
      .def_property_readonly("joints", [](const PyRobot& r) {
        std::vector<std::string> names;
        for (int b : r.model->JointBodies()) names.push_back(r.model->bodies[static_cast<size_t>(b)].joint);
        return names;
      })
      .def("__repr__", [](const PyRobot& r) { return "<gaitlab.Robot " + r.model->name + ">"; });

  m.def("simulate", &Simulate, py::arg("robot"), py::arg("speed") = 1.0, py::arg("duration") = 10.0,
        py::arg("params") = "", py::arg("table") = "", py::arg("seed") = 0,
        py::arg("set") = std::vector<std::string>{},
        "One trot run, as `gaitlab simulate`: returns (summary dict, trajectory dict of NumPy arrays: t, base "
        "[x y z roll pitch yaw], q, qd, tau, foot_force, phase; one row per control tick)");

  m.def("data_dir", &cli::DataDir, "the folder of the shipped robots and tables (robots/NAME/...)");
  m.def("learning_curve", &LearningCurve, py::arg("dir"),
        "learning_curve.csv of a `gaitlab learn` folder: {column: NumPy array}");

  py::class_<runtime::GaitRuntime>(m, "GaitRuntime")
      .def(py::init([](const std::string& path) {
             try {
               return runtime::GaitRuntime::Load(path);
             } catch (const std::runtime_error& e) {
               throw Error(e.what());
             }
           }),
           py::arg("path"), "The gait-table runtime on a runtime.json (from gaitlab fit/table/runtime)")
      .def_property_readonly("names", &runtime::GaitRuntime::Names)
      .def_property_readonly("learned_range",
                             [](const runtime::GaitRuntime& r) { return py::make_tuple(r.LearnedMin(), r.LearnedMax()); })
      .def("predict",
           [](const runtime::GaitRuntime& r, double speed) {
             runtime::GaitQuery q = r.NewQuery();
             r.Predict(speed, &q);
             py::dict d;
             d["speed"] = speed;
             d["extrapolated"] = q.extrapolated;
             auto arr = [](const std::vector<double>& v) {
               py::array_t<double> a(v.size());
               std::copy(v.begin(), v.end(), a.mutable_data());
               return a;
             };
             d["mean"] = arr(q.mean);
             d["sd"] = arr(q.sd);
             d["sd_mean"] = arr(q.sd_mean);
             d["raw_mean"] = arr(q.raw_mean);
             d["_query"] = py::cast(std::move(q));
             return d;
           },
           py::arg("speed"), "Every parameter at a speed: {mean, sd, sd_mean, raw_mean} in names order")
      .def("gain",
           [](const runtime::GaitRuntime& r, const std::string& kind, const std::string& group, double phase,
              const py::dict& prediction) {
             const auto& q = prediction["_query"].cast<const runtime::GaitQuery&>();
             double sd = 0;
             const double g = r.Gain(q, KindOf(kind), GroupOf(group), phase, &sd);
             return py::make_tuple(g, sd);
           },
           py::arg("kind"), py::arg("group"), py::arg("phase"), py::arg("prediction"),
           "KP or KD ('kp'/'kd') of a joint group ('HAA'/'HFE'/'KFE') at a gait phase (rad): (mean, sd)");
  py::class_<runtime::GaitQuery>(m, "_GaitQuery");
}
