// lcagent: the command-line entry point. Parses the subcommand, runs it, and turns every failure
// into one line "lcagent <cmd>: error: ..." and a non-zero exit.
#include <cstdio>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <iostream>
#include <vector>

#include "cli/command.h"
#include "cli/commands.h"

namespace {

// glibc hands large freed blocks back to the kernel (mmap above a threshold, trimming the heap top
// above another), so every no-grad VLM forward at batch > 1 re-faulted and re-zeroed its
// activations: `lcagent bench vlm --threads 1 --batch 32` embedded 190-292 images/s with glibc's
// defaults and 556-713 with these (batch 1: 410-555 -> 531-736; training unchanged; README, "The
// VLM"). Fixing both thresholds keeps up to 256 MiB of freed memory for reuse.
void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lcagent::cli;
  KeepFreedMemoryForReuse();
  CLI::App app{"lcagent: a language-centric agent (LLM planner + VLM rewards + Transformer policy) "
               "for robotic stacking in MuJoCo"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lcagent 0.1.0");
  GlobalOptions global;
  for (const CommandEntry& entry : AllCommands()) entry.add(app, global);

  std::string command = "";
  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    for (CLI::App* sub : app.get_subcommands()) command = sub->get_name();
    std::fflush(stdout);
    std::cerr << "lcagent" << (command.empty() ? "" : " " + command) << ": error: " << e.what()
              << "\n";
    return 1;
  }
}
