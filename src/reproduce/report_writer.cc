#include "reproduce/report_writer.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/format.h>

#include "core/assets.h"
#include "core/error.h"
#include "core/text.h"
#include "reproduce/child_process.h"

namespace lcagent::reproduce {

std::string ReportPython() {
  if (const char* env = std::getenv("LCAGENT_PYTHON"); env && *env) return env;
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

std::string SelfBinary() {
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw Error("cannot find this binary's path (/proc/self/exe): " + ec.message());
  const std::string deleted = " (deleted)";
  if (exe.size() > deleted.size() && exe.compare(exe.size() - deleted.size(), deleted.size(), deleted) == 0)
    throw Error("this binary (" + exe.substr(0, exe.size() - deleted.size()) +
                ") was replaced on disk while it ran (a rebuild); run the command again");
  return exe;
}

std::string WriteReport(const std::string& dir, const ReportOptions& o) {
  const std::string script = (std::filesystem::path(ScriptDir()) / "report.py").string();
  if (!std::filesystem::exists(script))
    throw Error("report: the report writer " + script + " is missing; set LCAGENT_SCRIPTS to the scripts/ folder of "
                "the lcagent source tree");
  std::vector<std::string> owned = {ReportPython(), script, dir};
  if (o.reproduction) owned.push_back("--reproduce");
  if (o.quiet) owned.push_back("--quiet");
  if (!o.docs_dir.empty()) owned.insert(owned.end(), {"--docs", o.docs_dir});
  if (!o.readme.empty()) owned.insert(owned.end(), {"--readme", o.readme});
  ChildSpec child;
  child.argv = owned;
  child.env = {"LCAGENT_BIN=" + o.binary};  // the script films episodes with it
  const int status = WaitChild(StartChild(child));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw Error("report: cannot start " + owned[0] + " (set LCAGENT_PYTHON to a Python 3 with matplotlib, or run "
                "scripts/install-deps.sh)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format("report: `{}` failed ({}); its error is above", Join(owned, " "),
                            WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status)) : "killed"));
  return (std::filesystem::path(dir) / "report.html").string();
}

}  // namespace lcagent::reproduce
