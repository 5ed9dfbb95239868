// lcagent: the command-line entry point. Parses the subcommand, runs it, and turns every failure
// into one line "lcagent <cmd>: error: ..." and a non-zero exit.
#include <cstdio>
#include <exception>
#include <iostream>
#include <vector>

#include "cli/command.h"
#include "cli/commands.h"

int main(int argc, char** argv) {
  using namespace lcagent::cli;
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
