// Fuzz target: a command's config file (cli/config_file.h, `lcagent train --config FILE.toml`):
// toml++'s parser, then the mapping of keys onto the flags of a subcommand with every kind of
// option the commands have (integers, floats, text, a flag, a bool option, a list, a positional,
// --out). A file that is accepted is written back with ConfigFileText, and that text must read
// back to the same text. CLI11's own conversion errors (a text for an integer flag) are clean
// refusals here, as lcagent::Error is.
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/config_file.h"
#include "fuzz_common.h"

namespace {

struct Flags {
  int64_t steps = 0;
  double lr = 3e-4;
  uint64_t seed = 0;
  std::string task = "Stack the red object on the blue object";
  bool mirror = false, async = false;
  std::vector<std::string> tags;
  std::string command, out;
};

// Parses `lcagent train --config PATH` into `f`; returns the written-back config text, or "" when
// the file was refused.
std::string ParseWith(const std::string& path, Flags& f, bool must) {
  CLI::App app;
  CLI::App* sub = app.add_subcommand("train");
  sub->add_option("command", f.command, "a positional");
  sub->add_option("--steps", f.steps, "an integer");
  sub->add_option("--lr", f.lr, "a float")->capture_default_str();
  sub->add_option("--seed", f.seed, "an unsigned integer")->capture_default_str();
  sub->add_option("--task", f.task, "text")->capture_default_str();
  sub->add_flag("--mirror", f.mirror, "a flag");
  sub->add_option("--async-bc", f.async, "a bool option")->capture_default_str();
  sub->add_option("--tags", f.tags, "a list");
  sub->add_option("--out", f.out, "where the run writes");
  lcagent::cli::AddConfigFileOptions(*sub);
  std::vector<std::string> args = {path, "--config", "train"};  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const lcagent::Error& e) {
    if (must) {
      std::fprintf(stderr, "fuzz invariant failed: a written config is refused: %s\n", e.what());
      std::abort();
    }
    return "";
  } catch (const CLI::ParseError& e) {
    if (must) {
      std::fprintf(stderr, "fuzz invariant failed: a written config is refused by CLI11: %s\n", e.what());
      std::abort();
    }
    return "";
  }
  return lcagent::cli::ConfigFileText(*sub);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  Flags first;
  const std::string text = ParseWith(fuzz::ScratchFile("command.toml", data, size), first, false);
  if (text.empty()) return 0;
  Flags second;
  const std::string again = ParseWith(
      fuzz::ScratchFile("again.toml", reinterpret_cast<const uint8_t*>(text.data()), text.size()), second, true);
  fuzz::Check(again == text, "a command config written back reads back to the same text");
  fuzz::Check(first.steps == second.steps && first.seed == second.seed && first.task == second.task &&
                  first.mirror == second.mirror && first.async == second.async && first.tags == second.tags &&
                  first.command == second.command && (first.lr == second.lr || first.lr != first.lr),
              "a command config written back gives the same values");
  return 0;
}
