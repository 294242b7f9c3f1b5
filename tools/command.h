// The subcommands of the `rassl` program. Each Add*Command registers its
// options on the parent app and returns how to run it once parsed. Commands
// parse, call the libraries and write files; they hold no algorithms.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace rassl::tools {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  // returns the exit status; throws rassl::Error on bad input
};

Command AddSimulateCommand(CLI::App& parent);
Command AddVoxelizeCommand(CLI::App& parent);
Command AddLocalizeCommand(CLI::App& parent);
Command AddEvaluateCommand(CLI::App& parent);
Command AddDoaCommand(CLI::App& parent);
Command AddImportOdasCommand(CLI::App& parent);
Command AddOdasConfigCommand(CLI::App& parent);
Command AddGenerateCommand(CLI::App& parent);

}  // namespace rassl::tools
