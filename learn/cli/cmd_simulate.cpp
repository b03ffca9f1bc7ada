// gaitlab simulate: one trot run with the default (RCF) policy, a learned one, or a gait table's.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "gait/robot_defaults.h"
#include "gait/trot_sim.h"
#include "learn/replay.h"
#include "learn/stress.h"
#include "lib/atomic_file.h"
#include "lib/format.h"
#include "plant/terrain.h"

namespace gaitlab::cli {

void RegisterSimulate(CLI::App& root) {
  struct Args : RobotArgs {
    double speed = 1.0, duration = 10.0, froude = -1;
    std::string params_file, table_file, out, html, disturb;
    uint64_t seed = 0;
    std::vector<double> push;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("simulate", "trot at a speed; writes the trajectory and a summary");
  args->AddTo(cmd, false);
  cmd->add_option("--speed", args->speed, "commanded speed (m/s)")->capture_default_str()->check(CLI::Range(0.0, 3.0));
  cmd->add_option("--froude", args->froude, "commanded speed as a Froude number v^2/(g h), h the hip height (replaces --speed)")
      ->check(CLI::Range(0.0, 3.0));
  cmd->add_option("--duration", args->duration, "simulated time (s)")->capture_default_str()->check(CLI::Range(0.01, 1e5));
  cmd->add_option("--params", args->params_file, "policy JSON (e.g. policy.json from gaitlab learn)");
  cmd->add_option("--table", args->table_file, "gait table JSON (gaitlab fit --table-json): the policy at --speed");
  cmd->add_option("--seed", args->seed, "0 = exact start; otherwise a small random joint perturbation")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{std::numeric_limits<std::int64_t>::max()}));
  cmd->add_option("--out", args->out, "trajectory CSV");
  cmd->add_option("--html", args->html, "3-D replay page of the run (one self-contained HTML file)");
  cmd->add_option("--push", args->push, "T,Fx,Fy,DUR: push the trunk with (Fx,Fy) N from T s for DUR s")
      ->delimiter(',')->expected(4);
  cmd->add_option("--disturb", args->disturb,
                  "NAME=LEVEL: the gaitlab stress run of scenario NAME at LEVEL for seed --seed (>= 1; default 1), "
                  "e.g. payload=20 or push_lateral=80 (to look at a stress failure)");
  cmd->footer("Parameter groups for --config/--set: contact, ground, limits, sim, trot, wcpg, gains.");
  cmd->callback([args] {
    auto model = args->LoadModel();
    const Legs legs(*model);
    const RobotDefaults defaults = DeriveDefaults(*model, legs);
    if (args->froude >= 0) args->speed = defaults.SpeedAtFroude(args->froude);
    Require(args->speed <= 3, "--froude: the speed it gives is above 3 m/s");
    TrotPolicy policy = LoadTrotPolicy(*model, legs, args->speed, args->params_file, args->table_file);
    TrotParams trot;
    PlantParams params = args->LoadTrotParams(defaults, &policy, &trot);
    TrotRunOptions opt;
    opt.duration = args->duration;
    opt.target_speed = args->speed;
    opt.seed = args->seed;
    if (!args->disturb.empty()) {
      // Exactly the suite's run (learn/stress.h PrepareStressRun): its settle time, start and draws.
      const size_t eq = args->disturb.find('=');
      Require(eq != std::string::npos, "--disturb: expected NAME=LEVEL, got '" + args->disturb + "'");
      const std::string name = args->disturb.substr(0, eq), value = args->disturb.substr(eq + 1);
      char* end = nullptr;
      const double level = std::strtod(value.c_str(), &end);
      Require(!value.empty() && *end == 0 && std::isfinite(level), "--disturb: '" + value + "' is not a number");
      const std::vector<StressScenario> known = StressScenarios(defaults.measures.mass, defaults.measures.hip_height);
      const StressScenario& sc = FindStressScenario(known, name, "--disturb");
      StressOptions so;
      so.speed = args->speed;
      so.duration = args->duration;
      PrepareStressRun(sc, level, static_cast<int>(std::max<uint64_t>(1, std::min<uint64_t>(args->seed, 1000000))), so,
                       defaults.measures.hip_height, policy, &params, &opt);
    }
    opt.csv_path = args->out;
    if (!args->push.empty()) {
      opt.push_time = args->push[0];
      opt.push_force = SimTK::Vec3(args->push[1], args->push[2], 0);
      opt.push_duration = args->push[3];
      for (double v : args->push) Require(std::isfinite(v), "--push: T, Fx, Fy and DUR must be finite numbers");
      Require(opt.push_time >= 0 && opt.push_duration > 0, "--push: T must be >= 0 s and DUR > 0 s");
    }
    if (!args->html.empty()) RequireReplayPages("--html");
    std::unique_ptr<ReplayRecorder> replay;
    std::unique_ptr<AtomicFileWriter> html_file;
    TrotObserver observer;
    if (!args->html.empty()) {
      html_file = std::make_unique<AtomicFileWriter>(args->html);  // refuses an unwritable path before the run
      replay = std::make_unique<ReplayRecorder>(model, params, args->duration);
      observer = replay->Observer();
    }
    const TrotSummary s = RunTrot(model, params, policy, trot, opt, observer);
    Json j = SummaryToJson(s);
    j["robot"] = model->name;
    j["speed"] = args->speed;
    j["froude"] = defaults.Froude(args->speed);
    const std::string ground = MakeTerrain(params.ground)->Describe();
    j["ground"] = ground;
    if (replay) {
      replay->SetText(model->name + " trot at " + FormatNumber(args->speed, 3) + " m/s", j);
      html_file->Stream() << replay->Page();
      html_file->Commit();
    }
    if (args->json) return PrintJson(j);
    std::printf("%s trot at %.2f m/s for %.1f s: mean speed %.3f m/s (error %.1f%%), CoT %.3f, max roll %.3f, "
                "max pitch %.3f rad, %s, %.1fx real time\n"
                "  clamps: %ld IK unreachable, %ld IK clamped (leg-ticks), %ld torque saturations, %ld joint-stop "
                "contacts (joint-ticks)\n",
                model->name.c_str(), args->speed, s.sim_time, s.mean_speed, 100 * s.speed_error, s.cot, s.max_roll,
                s.max_pitch, s.fell ? ("FELL at " + std::to_string(s.fall_time) + " s").c_str() : "no fall", s.rtf,
                s.ik_unreachable, s.ik_clamped, s.torque_saturations, s.joint_stop_contacts);
    std::printf("  ground: %s\n", ground.c_str());
  });
}

}  // namespace gaitlab::cli
