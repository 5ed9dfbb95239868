// The subcommand registry of the lcagent CLI: one {name, adder} row per subcommand.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace lcagent::cli {

// Options every subcommand shares.
struct GlobalOptions {
  bool json = false;     // print one JSON object with the figures on stdout; progress goes to stderr
  bool quiet = false;    // --quiet: warnings and errors only, no progress line (cli/logging.h)
  bool verbose = false;  // --verbose: debug detail on stderr too
};

// Adds one subcommand to `app`; the subcommand's callback does the work and throws on failure.
using CommandAdder = std::function<void(CLI::App& app, const GlobalOptions& global)>;

// One row of the registry.
struct CommandEntry {
  const char* name;
  CommandAdder add;
};

// Prints a result: the JSON object on stdout with --json, otherwise `human` (if not empty).
void PrintResult(const GlobalOptions& global, const nlohmann::json& result, const std::string& human);

// A number for JSON output: null when infinite or NaN (JSON has neither).
nlohmann::json FiniteOrNull(double x);

// Adds the `--json` flag to a subcommand that measures something.
void AddJsonFlag(CLI::App& sub, const GlobalOptions& global);

}  // namespace lcagent::cli
