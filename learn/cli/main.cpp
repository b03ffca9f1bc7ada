// gaitlab: learns compliant trotting gaits for quadrupeds in simulation.
#include <cstdio>
#include <exception>

#include "learn/cli/commands.h"
#include "lib/error.h"

int main(int argc, char** argv) {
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
      std::fprintf(stderr, "gaitlab: error: unknown subcommand '%s' (gaitlab --help lists them)\n", argv[1]);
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
    std::fprintf(stderr, "gaitlab: error: %s (--help lists the options)\n", e.what());
    return e.get_exit_code();
  } catch (const gaitlab::Error& e) {
    std::fprintf(stderr, "gaitlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitlab: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
