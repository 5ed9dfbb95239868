// Config files of a subcommand: `--config FILE.toml` sets its flags from a TOML file, and
// `--print-config` prints the TOML of the flags as given (every other flag at its default, each
// with its help as a comment) and exits. The keys are the flags' long names without the dashes
// ("bc-steps = 64"; "bc_steps" is read too), so a file holds what a command line would; flags given
// on the command line win over the file, wherever they stand. A key that is no flag of the command
// is refused naming the key (and the nearest flag), as is a flag that names where the run writes
// (--out, --resume), which a reused file must not carry. A run writes the file that reproduces it,
// command.toml, beside its config.json.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace lcagent::cli {

// Adds --config and --print-config to `sub`. Call it after the subcommand's other options: it
// marks --out, --resume and --json as flags a file cannot set.
void AddConfigFileOptions(CLI::App& sub);

// The TOML text of `sub`'s configurable flags: given values, else defaults; a flag with neither is
// written as a comment. Reading it back with --config gives the same values.
std::string ConfigFileText(const CLI::App& sub);

// Writes ConfigFileText(sub) to DIR/command.toml (atomically), so `lcagent CMD --config
// DIR/command.toml --out NEW` repeats the run.
void WriteCommandConfig(const CLI::App& sub, const std::string& dir);

}  // namespace lcagent::cli
