// gaitlab: learns compliant trotting gaits for quadrupeds in simulation.
#include <cstdio>
#include <exception>
#include <string>

#include "learn/cli/commands.h"
#include "lib/cluster.h"
#include "lib/error.h"
#ifdef GAITLAB_HAVE_MPI
#include "lib/mpi/mpi_cluster.h"
#endif

namespace {

int RunCli(int argc, char** argv, std::string* error) {
  CLI::App root{"gaitlab: compliant trotting gaits for quadruped robots (Simbody + PI2 + GP)"};
  root.require_subcommand(1);
  gaitlab::cli::RegisterInfo(root);
  gaitlab::cli::RegisterContact(root);
  gaitlab::cli::RegisterDynamics(root);
  gaitlab::cli::RegisterBench(root);
  gaitlab::cli::RegisterSimulate(root);
  gaitlab::cli::RegisterLearn(root);
  gaitlab::cli::RegisterFit(root);
  gaitlab::cli::RegisterTable(root);
  gaitlab::cli::RegisterEvaluate(root);
  gaitlab::cli::RegisterStress(root);
  gaitlab::cli::RegisterReplay(root);
  gaitlab::cli::RegisterRuntime(root);
  // CLI11 reads an unknown first word as a stray argument and says "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : root.get_subcommands({})) known |= sub->check_name(argv[1]);
    if (!known) {
      *error = std::string("gaitlab: error: unknown subcommand '") + argv[1] + "' (gaitlab --help lists them)";
      return 2;
    }
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line naming the option (CLI11's own exit() adds "Run with --help ..." on a second).
    *error = std::string("gaitlab: error: ") + e.what() + " (--help lists the options)";
    return e.get_exit_code();
  } catch (const gaitlab::Error& e) {
    *error = std::string("gaitlab: error: ") + e.what();
    return 2;
  } catch (const std::exception& e) {
    *error = std::string("gaitlab: error: ") + e.what();
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef GAITLAB_HAVE_MPI
  // Under mpirun every rank runs this same command (lib/cluster.h); a rank's error ends the job.
  gaitlab::MpiSession mpi(&argc, &argv);
  std::string error;
  const int rc = RunCli(argc, argv, &error);
  if (!error.empty()) {
    if (mpi.distributed()) mpi.Abort(error, rc);
    std::fprintf(stderr, "%s\n", error.c_str());
  }
  return rc;
#else
  if (gaitlab::LaunchedRanks() > 1) {
    std::fprintf(stderr, "gaitlab: error: started as %d MPI ranks, but this build has no MPI (install "
                         "libopenmpi-dev, rebuild; or run one process)\n", gaitlab::LaunchedRanks());
    return 2;
  }
  std::string error;
  const int rc = RunCli(argc, argv, &error);
  if (!error.empty()) std::fprintf(stderr, "%s\n", error.c_str());
  return rc;
#endif
}
