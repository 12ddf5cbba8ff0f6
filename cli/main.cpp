// slabfarm: one binary, subcommands (docs/commands.md). main only wires the commands together.
#include <cstdio>
#include <iostream>

#include <string_view>

#include "commands.h"
#include "slab_process.h"

namespace slabfarm::cli {

int reportError(const std::string& message) {
  std::fprintf(stderr, "slabfarm: error: %s\n", message.c_str());
  return 1;
}
int reportError(const Status& status) { return reportError(status.message()); }

}  // namespace slabfarm::cli

int main(int argc, char** argv) {
  using namespace slabfarm::cli;
  // The worker daemon's slab process (docs/sandbox.md): hidden, started by the daemon only.
  if (argc == 2 && std::string_view(argv[1]) == slabfarm::worker::kSlabProcessCommand)
    return slabfarm::worker::runSlabProcess();
  CLI::App app{"slabfarm: distributed slab renderer implementing the EIAS Multi-Layers API"};
  CommandRun run;
  addVersionOption(app, run);
  addInspectCommand(app, run);
  addSampleCommand(app, run);
  addRenderCommand(app, run);
  addFarmCommands(app, run);
  addKeygenCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "slabfarm: error: %s (see --help)\n", e.what());
    return 2;
  }
  return run ? run() : 2;
}
