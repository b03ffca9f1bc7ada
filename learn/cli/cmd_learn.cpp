// gaitlab learn: PI2 learns the WCPG and GAIN parameters of the trot at one speed.
#include <cstdio>
#include <limits>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/report.h"
#include "lib/format.h"
#include "gait/robot_defaults.h"
#include "learn/trot_learner.h"

namespace gaitlab::cli {

void RegisterLearn(CLI::App& root) {
  struct Args : RobotArgs {
    LearnOptions learn;
    std::string out = "learn_out", params_file;
    int threads = 0;
    bool resume = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("learn", "learn a trot policy at one speed with PI2 (WCPG + impedance)");
  args->AddTo(cmd, false);
  cmd->add_option("--speed", args->learn.speed, "target speed (m/s)")->capture_default_str()->check(CLI::Range(0.0, 3.0));
  cmd->add_option("--updates", args->learn.updates, "PI2 updates")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--rollouts", args->learn.rollouts, "rollouts per update (best half reused)")
      ->capture_default_str()->check(CLI::Range(2, 10000));
  CLI::Option* episode = cmd->add_option("--episode", args->learn.episode,
                                         "simulated seconds per rollout (learn.settle, unless given: min(2, 2/3 of it))")
                             ->capture_default_str();
  cmd->add_option("--seed", args->learn.seed, "random seed (learn.seed), >= 0")
      ->capture_default_str()
      ->check(CLI::Range(0, std::numeric_limits<int>::max()));
  cmd->add_option("--randomize", args->learn.randomize,
                  "disturb each exploration rollout: name=lo:hi,... over the gaitlab stress scenarios (learn.randomize)");
  cmd->add_option("--groups", args->learn.groups,
                  "parameter groups learned: wcpg, gains or wcpg,gains (learn.groups); the others are held at the "
                  "initial policy")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "rollout threads (0 = one per core)")->capture_default_str()->check(CLI::Range(0, 1024));
  cmd->add_option("--out", args->out, "output directory")->capture_default_str();
  cmd->add_option("--params", args->params_file, "initial policy JSON (default: the RCF policy for --speed)");
  cmd->add_flag("--resume", args->resume,
                "continue the run checkpointed in --out (a larger --updates extends a finished run)");
  cmd->add_flag("--quiet", args->quiet, "no progress bar");
  cmd->footer("Parameter groups for --config/--set: learn, contact, ground, limits, sim, trot, wcpg, gains "
              "(wcpg/gains: the initial policy).  Outputs in --out: policy.json, learning_curve.csv, "
              "impedance.csv, learn.json, checkpoint.json, learning_curve.png, impedance.png, report.html.");
  cmd->callback([args, episode] {
    auto model = args->LoadModel();
    const Legs legs(*model);
    const RobotDefaults defaults = DeriveDefaults(*model, legs);
    TrotParams trot = defaults.trot;
    LearnOptions learn = args->learn;
    // A shorter --episode shortens the default settle time (a --config or --set learn.settle wins).
    if (episode->count() > 0) learn.settle = LearnOptions::DefaultSettle(learn.episode);
    // Most specific last, as in `simulate`: defaults, --params, --config, --set.
    TrotPolicy initial = DefaultTrotPolicy(*model, legs, learn.speed);
    if (!args->params_file.empty()) initial = TrotPolicy::Load(args->params_file, initial);
    ConfigSet set;
    set.Bind("learn", &learn);
    set.Bind("trot", &trot);
    set.Bind("wcpg", &initial.wcpg);
    set.Bind("gains", &initial.gains);
    const PlantParams params = args->LoadParams(&set, defaults.plant);
    TrotLearner learner(model, params, trot, initial, learn);
    const LearnResult r = learner.Run(args->out, args->resume, args->threads, !args->quiet);
    std::vector<std::string> pngs;
    const bool report = WriteLearnRun(args->out, learner, r, model->name,
                                      model->name + " learning at " + FormatNumber(learn.speed, 3) + " m/s", &pngs);
    const TrotCost& c0 = r.curve.front().cost;
    const TrotCost& c1 = r.curve.back().cost;
    Json j{{"out", args->out},
           {"speed", learn.speed},
           {"initial_cost", c0.total},
           {"final_cost", c1.total},
           {"cost_reduction", 1 - c1.total / c0.total},
           {"rollouts_per_second", r.rollouts_per_second},
           {"resumed_from", r.resumed_from}};
    if (report) j["report"] = args->out + "/report.html";
    if (learn.validate > 0) {
      j["learned"] = SummaryToJson(r.learned_validation);
      j["initial"] = SummaryToJson(r.initial_validation);
    }
    if (args->json) return PrintJson(j);
    std::printf("%s at %.2f m/s: noiseless cost %.4f -> %.4f (%+.1f%%) over %d updates, %.2f rollouts/s\n",
                model->name.c_str(), learn.speed, c0.total, c1.total, 100 * (c1.total / c0.total - 1),
                r.curve.back().update, r.rollouts_per_second);
    if (learn.validate > 0) {
      for (int i = 0; i < 2; ++i) {
        const TrotSummary& s = i == 0 ? r.learned_validation : r.initial_validation;
        std::printf("  %-8s %4.0f s: speed %.3f m/s (error %.1f%%), CoT %.3f, %s\n", i == 0 ? "learned" : "initial",
                    learn.validate, s.mean_speed, 100 * s.speed_error, s.cot, s.fell ? "FELL" : "no fall");
      }
    }
    std::printf("  wrote %s/{policy.json,learning_curve.csv,impedance.csv,learn.json}%s%s\n", args->out.c_str(),
                pngs.empty() ? " (no plots: gnuplot missing)" : " and the PNG plots",
                report ? ", report.html (replay of the validation run)" : " (no report.html: no three.js in this build)");
  });
}

}  // namespace gaitlab::cli
