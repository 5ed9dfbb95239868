// lcagent: the command-line entry point. Parses the subcommand, runs it, and turns every failure
// into one line "lcagent <cmd>: error: ..." and a non-zero exit.
#include <algorithm>
#include <cstdio>
#include <string>
#include <exception>
#include <iostream>
#include <vector>

#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/commands.h"
#include "cli/logging.h"
#include "core/memory.h"
#include "core/text.h"
#include "io/hdf5_file.h"

int main(int argc, char** argv) {
  using namespace lcagent::cli;
  lcagent::KeepFreedMemoryForReuse();
  lcagent::SkipHdf5ExitCleanup();  // a full disk is then one error line and exit 1, not a crash at exit
  CLI::App app{"lcagent: a language-centric agent (LLM planner + VLM rewards + Transformer policy) "
               "for robotic stacking in MuJoCo"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lcagent 0.1.0");
  GlobalOptions global;
  AddLogFlags(app, global);  // before the subcommands, which inherit the fallthrough
  for (const CommandEntry& entry : AllCommands()) entry.add(app, global);
  bool logging = false;
  auto command = [&] {
    std::string name;
    for (CLI::App* sub = &app; !sub->get_subcommands().empty();) {
      sub = sub->get_subcommands().front();
      name += (name.empty() ? "" : " ") + sub->get_name();
    }
    return name;
  };
  // Runs after the flags are parsed and before the subcommand's callback does the work.
  app.parse_complete_callback([&] {
    ConfigureLogging(command(), global);
    logging = true;
  });

  // A first word that names no command: CLI11 would say only that a subcommand is required.
  for (int i = 1; i < argc && argv[i][0] != '\0'; ++i) {
    if (argv[i][0] == '-') continue;
    std::vector<std::string> names;
    for (const CommandEntry& entry : AllCommands()) names.emplace_back(entry.name);
    if (std::find(names.begin(), names.end(), argv[i]) != names.end()) break;
    const std::string near = lcagent::ClosestName(argv[i], names);
    std::cerr << "lcagent: error: unknown command '" << argv[i] << "'"
              << (near.empty() ? "" : "; did you mean '" + near + "'?") << " (lcagent --help lists the commands)\n";
    return 1;
  }
  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fflush(stdout);
    if (logging) {
      spdlog::error("{}", e.what());  // also into the run's log file, if the command opened one
    } else {
      const std::string name = command();
      std::cerr << "lcagent" << (name.empty() ? "" : " " + name) << ": error: " << e.what() << "\n";
    }
    return 1;
  }
}
