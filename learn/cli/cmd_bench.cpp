// gaitlab bench: real-time factors of the plant (standing, trot pattern) and of the closed-loop
// trot (`simulate`'s loop), for the configuration given (by default the implicit 1 ms contact,
// plant.h) and for the explicit 0.5 ms contact that was the default before it, from one
// invocation so that their ratio is measured on the same machine state.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gait/robot_defaults.h"
#include "gait/trot_sim.h"
#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "lib/math.h"
#include "plant/bench.h"
#ifdef GAITLAB_HAVE_MUJOCO
#include "plant/mujoco/mujoco_plant.h"
#endif

namespace gaitlab::cli {

namespace {
Json ToJson(const BenchFigures& b) {
  return {{"sim_time", b.sim_time},           {"wall_time", b.wall_time},
          {"rtf", b.rtf},                     {"steps_per_second", b.steps_per_second},
          {"evals_per_tick", b.evals_per_tick}, {"max_stance_slip", b.max_stance_slip},
          {"mean_stance_slip", b.mean_stance_slip}, {"stance_phases", b.stance_phases},
          {"fell", b.fell},                   {"status", StepStatusName(b.status.status)},
          {"message", b.status.message}};
}

double Median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

constexpr double kSlipSpread = 1e-3;  // --slip-runs: friction coefficients over +-0.05%

// A --slip-runs row: the runs' slips and stance counts, their spread; printed if `print`.
Json SpreadRow(const std::string& name, const SlipSpread& sp, bool print) {
  Json slips = Json::array(), stances = Json::array();
  bool failed = false;
  for (const BenchFigures& b : sp.runs) {
    slips.push_back(b.mean_stance_slip);
    stances.push_back(b.stance_phases);
    failed = failed || !b.status.ok() || b.fell;
  }
  if (print)
    std::printf("slip spread   %-20s mean stance slip %.3f mm, sd %.3f (%.3f-%.3f) over %d runs, friction "
                "+-%.2g%%%s\n",
                name.c_str(), 1e3 * sp.mean, 1e3 * sp.sd, 1e3 * sp.min, 1e3 * sp.max, int(sp.runs.size()),
                50 * kSlipSpread, failed ? "  (A RUN FAILED OR FELL)" : "");
  return {{"name", name}, {"friction_scale", sp.factors}, {"mean_stance_slip_runs", slips},
          {"stance_phases_runs", stances}, {"mean", sp.mean}, {"sd", sp.sd}, {"min", sp.min},
          {"max", sp.max}, {"failed_or_fell", failed}};
}

// One configuration's runs: every repeat of the three cases, and their medians.
struct Case {
  std::string name;
  PlantParams params;
  std::vector<double> stand, pattern, loop;
  BenchFigures last_stand, last_pattern;
  TrotSummary last_loop;
};
}  // namespace

void RegisterBench(CLI::App& root) {
  struct Args : RobotArgs {
    double duration = 5.0;
    double speed = -1;
    int repeats = 5;
    int slip_runs = 1;
    bool given_only = false;
    std::vector<std::string> integrators;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "bench",
      "speed: plant standing and trot pattern, closed-loop trot; the given configuration and the explicit 0.5 ms one");
  args->AddTo(cmd, false);
  cmd->add_option("--duration", args->duration, "simulated seconds per case")->capture_default_str()->check(CLI::Range(0.1, 1e4));
  cmd->add_option("--speed", args->speed,
                  "closed-loop trot speed, m/s (default: the robot's speed at HyQ's Froude number at 1 m/s)")
      ->check(CLI::Range(0.0, 3.0));
  cmd->add_option("--repeats", args->repeats, "runs of every case (interleaved); medians are printed")
      ->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--slip-runs", args->slip_runs,
                  "also run the trot pattern this many times per configuration (and --compare integrator) with "
                  "the friction coefficients scaled over +-0.05%, and print the spread of its mean stance slip "
                  "(plant/bench.h SlipSpread): the resolution a slip difference is read against; 1: none")
      ->capture_default_str()->check(CLI::Range(1, 101));
  cmd->add_flag("--given-only", args->given_only,
                "only the given configuration (no explicit_0.5ms row: the previous default, explicit contact "
                "at 0.5 ms)");
  cmd->add_option("--compare", args->integrators,
                  "also run the plant cases with these integrators (comma list of " + IntegratorNames(",") +
                      "; error-controlled ones update the friction anchors 20 times a tick, where their sliding "
                      "has converged), and/or 'mujoco': the same URDF in MuJoCo under the same trot pattern at 1 ms")
      ->delimiter(',');
  cmd->callback([args] {
    auto model = args->LoadModel();
    const Legs legs(*model);
    const RobotDefaults defaults = DeriveDefaults(*model, legs);
    const PlantParams base = args->LoadParams(nullptr, defaults.plant);
    const double speed = args->speed >= 0 ? args->speed : std::sqrt(defaults.measures.hip_height / kRefHipHeight);
    // The plant's trot pattern scaled from HyQ's (2 Hz, 8 cm) by dynamic similarity: frequency x
    // 1/sqrt(lambda), lift x lambda, lambda = RobotScale::length to 3 significant figures as the
    // default policy reads it (HyQ's exactly 1: its scale is measured, 1 to 4e-5).
    const double lambda = RoundSignificant3(defaults.scale.length);
    const double pattern_frequency = 2.0 / std::sqrt(lambda);
    const double pattern_lift = 0.08 * lambda;
#ifdef GAITLAB_RELEASE_BUILD
    const char* build = "Release";
#else
    const char* build = "Debug";
#endif
    // The previous default: explicit contact at 0.5 ms, the step halved from there until the
    // robot's stability criterion holds (DeriveDefaults), under the same --config/--set. The
    // --compare integrators run on it too (a fixed-step one at the implicit 1 ms would diverge).
    PlantParams old;
    old.sim.implicit_contact = false;
    old.sim.step = 0.5e-3;
    const PlantParams old_derived = DeriveDefaults(*model, legs, old).plant;
    PlantParams explicit_params = args->LoadParams(nullptr, old_derived);
    explicit_params.sim.integrator = "semi_explicit_euler";
    explicit_params.sim.implicit_contact = false;
    explicit_params.sim.step = old_derived.sim.step;
    [[maybe_unused]] bool mujoco = false;
    std::vector<std::string> integrators;
    for (const std::string& name : args->integrators) {  // before any run: a bad name fails at once
      if (name == "mujoco") {
#ifndef GAITLAB_HAVE_MUJOCO
        throw Error("--compare mujoco: this gaitlab was built without MuJoCo (install libmujoco-dev: "
                    "scripts/setup.sh --with mujoco, then rebuild)");
#endif
        mujoco = true;
        continue;
      }
      integrators.push_back(name);
      PlantParams p = explicit_params;
      p.sim.integrator = name;
      RequireValid(p.sim, "--compare");
    }
    std::vector<Case> cases;
    cases.push_back({"given", base, {}, {}, {}, {}, {}, {}});
    if (!args->given_only) cases.push_back({"explicit_0.5ms", explicit_params, {}, {}, {}, {}, {}, {}});
    const TrotPolicy policy = DefaultTrotPolicy(*model, legs, speed);
    TrotRunOptions opt;
    opt.duration = args->duration;
    for (int r = 0; r < args->repeats; ++r) {
      for (Case& c : cases) {  // interleaved, so that drifts of the machine hit both alike
        c.last_stand = BenchStand(model, c.params, args->duration);
        c.stand.push_back(c.last_stand.rtf);
        c.last_pattern = BenchTrotPattern(model, c.params, args->duration, pattern_frequency, pattern_lift);
        c.pattern.push_back(c.last_pattern.rtf);
        c.last_loop = RunTrot(model, c.params, policy, defaults.trot, opt);
        c.loop.push_back(c.last_loop.rtf);
      }
      if (!args->json) std::fprintf(stderr, "\rbench: repeat %d of %d done", r + 1, args->repeats);
    }
    if (!args->json) std::fprintf(stderr, "\n");
    Json out;
    out["robot"] = model->name;
    out["build_type"] = build;
    out["repeats"] = args->repeats;
    out["duration"] = args->duration;
    out["trot_speed"] = speed;
    out["trot_pattern"] = {{"frequency", pattern_frequency}, {"lift", pattern_lift}};
    out["contact"] = gaitlab::ToJson(base.contact);
    Json rows = Json::array();
    for (const Case& c : cases) {
      const BenchFigures& b = c.last_pattern;
      const TrotSummary& s = c.last_loop;
      Json j;
      j["name"] = c.name;
      j["integrator"] = c.params.sim.integrator;
      j["step"] = c.params.sim.step;
      j["implicit_contact"] = c.params.sim.implicit_contact;
      j["stand_rtf"] = Median(c.stand);
      j["trot_pattern_rtf"] = Median(c.pattern);
      j["closed_loop_rtf"] = Median(c.loop);
      j["stand_rtf_runs"] = c.stand;
      j["trot_pattern_rtf_runs"] = c.pattern;
      j["closed_loop_rtf_runs"] = c.loop;
      j["stand"] = ToJson(c.last_stand);
      j["trot_pattern"] = ToJson(b);
      j["closed_loop"] = {{"speed_error", s.speed_error}, {"cot", s.cot}, {"max_roll", s.max_roll},
                          {"max_pitch", s.max_pitch}, {"fell", s.fell}, {"status", StepStatusName(s.status)}};
      rows.push_back(j);
      if (!args->json)
        std::printf("%-14s %-20s step %.2g ms  stand_rtf %6.2f  trot_pattern_rtf %6.2f  closed_loop_rtf %6.2f  "
                    "evals/tick %4.2f  slip max %.2f mean %.2f mm (%d stances)  trot %.2f m/s: err %.1f%% CoT %.3f "
                    "roll %.3f%s\n",
                    c.name.c_str(), c.params.sim.integrator.c_str(), 1e3 * c.params.sim.step, Median(c.stand),
                    Median(c.pattern), Median(c.loop), b.evals_per_tick, 1e3 * b.max_stance_slip,
                    1e3 * b.mean_stance_slip, b.stance_phases, speed, 100 * s.speed_error, s.cot, s.max_roll,
                    b.status.ok() && !s.fell ? (b.fell ? "  PATTERN FELL" : "") : "  FAILED");
    }
    out["configurations"] = rows;
    if (cases.size() == 2) {
      Json ratio;
      ratio["stand"] = Median(cases[0].stand) / Median(cases[1].stand);
      ratio["trot_pattern"] = Median(cases[0].pattern) / Median(cases[1].pattern);
      ratio["closed_loop"] = Median(cases[0].loop) / Median(cases[1].loop);
      out["given_over_explicit"] = ratio;
      if (!args->json)
        std::printf("given / explicit_0.5ms (medians of %d): stand %.2fx, trot pattern %.2fx, closed loop %.2fx\n",
                    args->repeats, ratio["stand"].get<double>(), ratio["trot_pattern"].get<double>(),
                    ratio["closed_loop"].get<double>());
    }
    Json alts = Json::array();
    std::vector<std::pair<std::string, PlantParams>> spread_cases;  // what --slip-runs runs
    for (const Case& c : cases) spread_cases.emplace_back(c.name, c.params);
    for (const std::string& name : integrators) {  // validated above
      PlantParams p = explicit_params;
      p.sim.integrator = name;
      // A reference: an error-controlled integrator's anchors are updated often enough for the
      // sliding to converge (kReferenceAnchorUpdates), unless --set chose otherwise.
      if (!p.sim.IsFixedStep() && p.sim.anchor_updates == SimParams{}.anchor_updates)
        p.sim.anchor_updates = kReferenceAnchorUpdates;
      spread_cases.emplace_back(name, p);
      const BenchFigures stand = BenchStand(model, p, args->duration);
      const BenchFigures trot = BenchTrotPattern(model, p, args->duration, pattern_frequency, pattern_lift);
      Json j;
      j["integrator"] = name;
      j["anchor_updates"] = p.sim.anchor_updates;
      j["stand_rtf"] = stand.rtf;
      j["trot_pattern_rtf"] = trot.rtf;
      j["trot_pattern"] = ToJson(trot);
      alts.push_back(j);
      if (!args->json)
        std::printf("%-13s %-20s anchors %dx/tick  stand_rtf %6.2f  trot_pattern_rtf %6.2f  evals/tick %4.2f  slip max "
                    "%.2f mean %.2f mm (%d stances)%s\n",
                    "compare", name.c_str(), p.sim.anchor_updates, stand.rtf, trot.rtf, trot.evals_per_tick,
                    1e3 * trot.max_stance_slip, 1e3 * trot.mean_stance_slip, trot.stance_phases,
                    trot.status.ok() ? "" : ("  " + trot.status.message).c_str());
    }
    if (!alts.empty()) out["alternatives"] = alts;
    if (args->slip_runs > 1) {
      Json spreads = Json::array();
      for (const auto& [name, p] : spread_cases)
        spreads.push_back(SpreadRow(name,
                                    BenchSlipSpread(model, p, args->duration, args->slip_runs, kSlipSpread,
                                                    pattern_frequency, pattern_lift),
                                    !args->json));
      out["slip_spread"] = spreads;
    }
#ifdef GAITLAB_HAVE_MUJOCO
    if (mujoco) {
      const double step = 1e-3;
      std::vector<MujocoFigures> runs;
      std::vector<double> rtf;
      for (int r = 0; r < args->repeats; ++r) {
        runs.push_back(MujocoTrotPattern(model, base, args->duration, step, pattern_frequency, pattern_lift));
        rtf.push_back(runs.back().rtf);
      }
      const MujocoFigures& f = runs.back();
      Json over = Json::object();
      for (const Case& c : cases) over[c.name] = Median(c.pattern) / Median(rtf);
      out["mujoco"] = {{"version", f.version}, {"step", f.step}, {"solref_timeconst", f.timeconst},
                       {"target_penetration", f.target_penetration}, {"penetration", f.penetration},
                       {"trot_pattern_rtf", Median(rtf)}, {"trot_pattern_rtf_runs", rtf}, {"fell", f.fell},
                       {"gaitlab_over_mujoco", over}};
      if (!args->json) {
        std::printf("%-13s %-20s step %.2g ms  trot_pattern_rtf %6.2f  (solref %.4f s: standing penetration %.2f mm, "
                    "gaitlab's %.2f mm)%s\n",
                    "mujoco", ("MuJoCo " + f.version).c_str(), 1e3 * step, Median(rtf), f.timeconst,
                    1e3 * f.penetration, 1e3 * f.target_penetration, f.fell ? "  PATTERN FELL" : "");
        std::printf("gaitlab / MuJoCo, trot pattern (medians of %d):", args->repeats);
        for (const Case& c : cases) std::printf(" %s %.2fx", c.name.c_str(), over[c.name].get<double>());
        std::printf("\n");
      }
    }
#endif
    if (args->json) PrintJson(out);
    else std::printf("build %s, robot %s, %d repeats of %.1f s; trot pattern %.3g Hz, lift %.3g mm\n", build,
                     model->name.c_str(), args->repeats, args->duration, pattern_frequency, 1e3 * pattern_lift);
  });
}

}  // namespace gaitlab::cli
