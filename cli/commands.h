// The subcommands of the `slabfarm` front end. Each add*Command registers its options on the
// app; when the user picks it, CLI11 runs its callback, which stores the work in `run`.
// main() then calls run() and exits with its code (0 ok, 1 failure; 2 is bad usage).
// Single-threaded: options are parsed once, on the main thread.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "slabfarm/status.h"

namespace slabfarm::cli {

using CommandRun = std::function<int()>;

void addInspectCommand(CLI::App& app, CommandRun& run);
void addSampleCommand(CLI::App& app, CommandRun& run);
void addRenderCommand(CLI::App& app, CommandRun& run);
// master, worker, submit, status, cancel, workers (farm_commands.cpp).
void addFarmCommands(CLI::App& app, CommandRun& run);
// keygen (keygen_command.cpp; docs/keys.md).
void addKeygenCommand(CLI::App& app, CommandRun& run);
// --version [--json] on the app itself (version_command.cpp); it makes the subcommand optional
// when --version is given and required otherwise. `app` must outlive the parse.
void addVersionOption(CLI::App& app, CommandRun& run);

// Prints "slabfarm: error: <message>" on stderr and returns exit code 1.
int reportError(const Status& status);
int reportError(const std::string& message);

}  // namespace slabfarm::cli
