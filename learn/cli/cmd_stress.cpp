// gaitlab stress: the stress suite of one policy (learn/stress.h), as a table, JSON and a PNG.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "gait/robot_defaults.h"
#include "gait/trot_sim.h"
#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/gait_table.h"
#include "learn/replay.h"
#include "learn/speed_model.h"
#include "learn/stress.h"
#include "lib/atomic_file.h"
#include "lib/format.h"
#include "lib/io.h"
#include "lib/plot.h"

namespace gaitlab::cli {

namespace {

std::string Table(const std::string& robot, const std::string& policy, double speed, const StressReport& r) {
  std::ostringstream o;
  const TrotSummary& n = r.nominal;
  char line[512];
  std::snprintf(line, sizeof line,
                "%s, %s, %.2f m/s: undisturbed %s, mean speed %.3f m/s (error %.1f%%), CoT %.3f, max roll %.3f / "
                "pitch %.3f rad\n\n",
                robot.c_str(), policy.c_str(), speed, n.fell ? "FALLS" : "no fall", n.mean_speed, 100 * n.speed_error,
                n.cot, n.max_roll, n.max_pitch);
  o << line << "| scenario | unit | survived (every seed) | first failure | runs |\n|---|---|---|---|---|\n";
  for (const StressScore& s : r.scores) {
    std::string level = FormatNumber(s.level, 4);
    if (s.fails_undisturbed) level = "fails undisturbed";
    if (s.survives_range) level = ">= " + level;
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %d |\n", s.scenario.name.c_str(), s.scenario.unit.c_str(),
                  level.c_str(), std::isnan(s.failed) ? "-" : FormatNumber(s.failed, 4).c_str(), s.runs);
    o << line;
  }
  return o.str();
}

// Per scenario the policy's score as a fraction of the range from its easy to its hard end (log
// for the multiplicative ones), and the reference's, for the bar chart.
double Reach(const StressScore& s) {
  const StressScenario& c = s.scenario;
  if (c.log_scale) return std::log(s.level / c.easy) / std::log(c.hard / c.easy);
  return (s.level - c.easy) / (c.hard - c.easy);
}

}  // namespace

void RegisterStress(CLI::App& root) {
  struct Args : RobotArgs {
    double speed = 1.0;
    std::string params_file, table_file, model_file, out, html_dir;
    std::vector<std::string> scenarios;
    StressOptions o;
    bool reference = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "stress", "stress suite: per scenario the hardest disturbance every seed survives (learn/stress.h)");
  args->AddTo(cmd, false);
  cmd->add_option("--speed", args->speed, "commanded speed (m/s)")->capture_default_str()->check(CLI::Range(0.0, 3.0));
  cmd->add_option("--params", args->params_file, "policy JSON (policy.json from gaitlab learn); default: the RCF policy");
  cmd->add_option("--table", args->table_file, "gait table JSON: its policy at --speed");
  cmd->add_option("--model", args->model_file, "speed model JSON (model.json): the generalised policy at --speed");
  cmd->add_option("--scenarios", args->scenarios, "comma list (default: all)")->delimiter(',');
  cmd->add_option("--seeds", args->o.seeds, "seeds per level; a level passes when every seed survives")
      ->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--bisections", args->o.bisections, "halvings after the range's ends")->capture_default_str()
      ->check(CLI::Range(0, 20));
  cmd->add_option("--duration", args->o.duration, "s per run")->capture_default_str()->check(CLI::Range(0.5, 1e4));
  cmd->add_option("--threads", args->o.threads, "threads (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  cmd->add_flag("--reference", args->reference, "also run the RCF default policy; the PNG shows both");
  cmd->add_option("--html-dir", args->html_dir,
                  "folder for a 3-D replay page of each scenario's failure (SCENARIO.html: the seed that fell at "
                  "the easiest level that failed)");
  cmd->add_option("--out", args->out, "folder for stress.json, stress.md, stress.dat and stress.png");
  cmd->footer("Parameter groups for --config/--set: contact, ground, limits, sim, trot, wcpg, gains.");
  cmd->callback([args] {
    auto model = args->LoadModel();
    const Legs legs(*model);
    const RobotDefaults defaults = DeriveDefaults(*model, legs);
    const int given = !args->params_file.empty() + !args->table_file.empty() + !args->model_file.empty();
    Require(given <= 1, "--params, --table and --model are mutually exclusive");
    const TrotPolicy rcf = DefaultTrotPolicy(*model, legs, args->speed);
    TrotPolicy policy = rcf;
    std::string name = "RCF default";
    if (!args->params_file.empty()) policy = TrotPolicy::Load(args->params_file, rcf), name = args->params_file;
    if (!args->table_file.empty()) policy = PolicyFromTable(args->table_file, args->speed), name = args->table_file;
    if (!args->model_file.empty())
      policy = SpeedModel::Load(args->model_file).Predict(args->speed), name = args->model_file + " (generalised)";
    TrotParams trot;
    const PlantParams params = args->LoadTrotParams(defaults, &policy, &trot);
    StressOptions o = args->o;
    o.speed = args->speed;
    o.scenarios = args->scenarios;
    const double mass = defaults.measures.mass, h = defaults.measures.hip_height;
    const StressReport rep = RunStress(model, params, policy, trot, mass, h, o);
    Json j = StressToJson(rep);
    j["robot"] = model->name;
    j["policy"] = name;
    j["speed"] = args->speed;
    j["seeds"] = o.seeds;
    j["duration"] = o.duration;
    j["ground"] = params.ground.type;
    std::unique_ptr<StressReport> ref;
    if (args->reference) {
      ref = std::make_unique<StressReport>(RunStress(model, params, rcf, trot, mass, h, o));
      j["reference"] = StressToJson(*ref);
    }
    if (!args->html_dir.empty()) {
      RequireReplayPages("--html-dir");
      MakeDirectories(args->html_dir);
      Json pages = Json::object();
      for (const StressScore& sc : rep.scores) {
        if (sc.failed_seed == 0) continue;
        PlantParams p = params;
        TrotRunOptions run;
        PrepareStressRun(sc.scenario, sc.failed, sc.failed_seed, o, h, policy, &p, &run);
        ReplayRecorder replay(model, p, run.duration);
        const TrotSummary s = RunTrot(model, p, policy, trot, run, replay.Observer());
        Json summary = SummaryToJson(s);
        summary["scenario"] = sc.scenario.name;
        summary["level"] = sc.failed;
        summary["unit"] = sc.scenario.unit;
        summary["seed"] = sc.failed_seed;
        replay.SetText(model->name + ": " + sc.scenario.name + " " + FormatNumber(sc.failed, 3) + " " +
                           sc.scenario.unit + " (seed " + std::to_string(sc.failed_seed) + ")",
                       summary);
        const std::string file = args->html_dir + "/" + sc.scenario.name + ".html";
        replay.Write(file);
        pages[sc.scenario.name] = file;
      }
      j["pages"] = pages;
    }
    std::string text = Table(model->name, name, args->speed, rep);
    if (ref) text += "\n" + Table(model->name, "RCF default (reference)", args->speed, *ref);
    if (!args->out.empty()) {
      MakeDirectories(args->out);
      WriteFileAtomic(args->out + "/stress.json", j.dump(2) + "\n");
      WriteFileAtomic(args->out + "/stress.md", text);
      std::ostringstream dat;
      dat << "# scenario reach_policy reach_reference (fraction of the range survived)\n";
      for (size_t i = 0; i < rep.scores.size(); ++i)
        dat << rep.scores[i].scenario.name << ' ' << Reach(rep.scores[i]) << ' '
            << (ref ? Reach(ref->scores[i]) : std::nan("")) << '\n';
      WriteFileAtomic(args->out + "/stress.dat", dat.str());
      RunPlotScript("stress.gp", args->out, {{"title", "'" + model->name + " at " + FormatNumber(args->speed, 3) +
                                                           " m/s: fraction of each range survived'"},
                                             {"reference", ref ? "1" : "0"}});
    }
    if (args->json) return PrintJson(j);
    std::fputs(text.c_str(), stdout);
  });
}

}  // namespace gaitlab::cli
