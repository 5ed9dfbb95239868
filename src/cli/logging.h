// Diagnostics of the CLI through spdlog: notices, warnings and debug detail on stderr as
// "lcagent <command>: [level: ]message", and a log file in each run directory. Progress lines
// (core/progress.h) stay apart on stderr; results go to stdout.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "cli/command.h"

namespace lcagent::cli {

// Adds --quiet / --verbose to the root app; with fallthrough they are accepted after any
// subcommand too ("lcagent train ... --quiet").
void AddLogFlags(CLI::App& app, GlobalOptions& global);

// Makes the default logger print to stderr for `command`: warnings and errors only with quiet,
// debug detail with verbose, notices otherwise. Throws lcagent::Error when both are given.
void ConfigureLogging(const std::string& command, const GlobalOptions& global);

// Appends every message from now on, debug detail included, to DIR/lcagent.log (DIR and the
// file created if missing); throws lcagent::Error naming the path when it cannot be opened.
void LogToRunDirectory(const std::string& dir);

}  // namespace lcagent::cli
