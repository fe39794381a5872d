// Each subcommand lives in its own cmd_<name>.cc and registers itself on the CLI11 app.
// `action` is set to the function main() runs when that subcommand was given; it returns the
// process exit code. apps/ is the only place that turns flags and files into Options.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace rsslam::app {

using Action = std::function<int()>;

void AddRunCommand(CLI::App& app, Action* action);
void AddSimulateCommand(CLI::App& app, Action* action);
void AddEvalCommand(CLI::App& app, Action* action);
void AddStabilityCommand(CLI::App& app, Action* action);
void AddDemoCommand(CLI::App& app, Action* action);
void AddRectifyCommand(CLI::App& app, Action* action);
void AddCalibrateReadoutCommand(CLI::App& app, Action* action);
void AddLabCommand(CLI::App& app, Action* action);
void AddViewCommand(CLI::App& app, Action* action);

// For subcommands whose implementation has not landed yet: they say so and exit non-zero,
// never printing made-up output.
void AddNotBuiltCommand(CLI::App& app, const std::string& name, const std::string& description,
                        Action* action);

}  // namespace rsslam::app
