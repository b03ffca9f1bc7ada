// gaitlab: learns compliant trotting gaits for quadrupeds in simulation.
#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "lib/error.h"

int main(int argc, char** argv) {
  CLI::App root{"gaitlab: compliant trotting gaits for quadruped robots (Simbody + PI2 + GP)"};
  root.require_subcommand(1);
  gaitlab::app::RegisterInfo(root);
  gaitlab::app::RegisterContact(root);
  gaitlab::app::RegisterDynamics(root);
  gaitlab::app::RegisterBench(root);
  gaitlab::app::RegisterSimulate(root);
  gaitlab::app::RegisterLearn(root);
  gaitlab::app::RegisterFit(root);
  gaitlab::app::RegisterTable(root);
  gaitlab::app::RegisterEvaluate(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const gaitlab::Error& e) {
    std::fprintf(stderr, "gaitlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitlab: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
