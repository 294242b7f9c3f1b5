// rassl: reflection-aware sound source localization. Dispatches to the
// subcommands and turns errors into the exit statuses of interfaces.md:
// 0 done, 1 bad input or a run-time failure, 2 bad command-line usage.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <vector>

#include "core/error.h"
#include "tools/command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "rassl: reflection-aware sound source localization, and the synthetic "
      "acoustic world that measures it"};
  app.require_subcommand(1, 1);
  app.failure_message(CLI::FailureMessage::help);

  std::vector<rassl::tools::Command> commands = {
      rassl::tools::AddSimulateCommand(app),   rassl::tools::AddVoxelizeCommand(app),
      rassl::tools::AddLocalizeCommand(app),   rassl::tools::AddEvaluateCommand(app),
      rassl::tools::AddDoaCommand(app),        rassl::tools::AddImportOdasCommand(app),
      rassl::tools::AddOdasConfigCommand(app), rassl::tools::AddGenerateCommand(app),
  };

  // Command-line usage: help is success, anything else is status 2.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "rassl: error: %s\nRun with --help for the options.\n", e.what());
    return 2;
  }

  // Run the chosen command: bad input and run-time failures are status 1.
  try {
    for (const auto& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const rassl::Error& e) {
    std::fprintf(stderr, "rassl: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rassl: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
