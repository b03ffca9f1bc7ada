// Each subcommand registers itself on the root CLI::App.
#pragma once

#include <CLI/CLI.hpp>

namespace gaitlab::cli {
void RegisterInfo(CLI::App& root);
void RegisterContact(CLI::App& root);
void RegisterDynamics(CLI::App& root);
void RegisterBench(CLI::App& root);
void RegisterSimulate(CLI::App& root);
void RegisterLearn(CLI::App& root);
void RegisterFit(CLI::App& root);
void RegisterTable(CLI::App& root);
void RegisterEvaluate(CLI::App& root);
void RegisterStress(CLI::App& root);
void RegisterReplay(CLI::App& root);
void RegisterRuntime(CLI::App& root);
}  // namespace gaitlab::cli
