// gaitlab replay: the 3-D replay page of a trajectory saved by `gaitlab simulate --out`.
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/replay.h"
#include "lib/atomic_file.h"
#include "plant/terrain.h"

namespace gaitlab::cli {

void RegisterReplay(CLI::App& root) {
  struct Args : RobotArgs {
    std::string csv, html, title;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("replay", "a 3-D replay page (HTML) of a trajectory CSV from simulate --out");
  args->AddTo(cmd, false);
  cmd->add_option("csv", args->csv, "trajectory CSV written by gaitlab simulate --out")->required();
  cmd->add_option("--html", args->html, "the page to write (one self-contained HTML file)")->required();
  cmd->add_option("--title", args->title, "heading of the page (default: the robot and the file)");
  cmd->footer("The robot and ground options must be those of the run (e.g. the same --robot and --set ground.*).");
  cmd->callback([args] {
    RequireReplayPages("replay");
    auto model = args->LoadModel();
    const PlantParams params = args->LoadParams();
    AtomicFileWriter out(args->html);  // refuses an unwritable path before reading the run
    // A trajectory CSV is at most 64 MiB (about 100 s at 1 kHz): the default display rate fits.
    ReplayRecorder recorder(model, params, 0);
    RecordCsv(args->csv, *model, &recorder);
    Json summary{{"robot", model->name}, {"trajectory", args->csv}, {"ground", MakeTerrain(params.ground)->Describe()}};
    recorder.SetText(args->title.empty() ? model->name + " replay of " + args->csv : args->title, summary);
    out.Stream() << recorder.Page();
    out.Commit();
    if (args->json) return PrintJson({{"html", args->html}, {"frames", recorder.NumFrames()}});
    std::printf("wrote %s (%d frames)\n", args->html.c_str(), recorder.NumFrames());
  });
}

}  // namespace gaitlab::cli
