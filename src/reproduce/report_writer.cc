#include "reproduce/report_writer.h"

#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/format.h>

#include "core/assets.h"
#include "core/error.h"
#include "core/text.h"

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

std::string WriteReport(const std::string& dir, bool reproduction, bool quiet, const std::string& binary) {
  const std::string script = (std::filesystem::path(ScriptDir()) / "report.py").string();
  if (!std::filesystem::exists(script))
    throw Error("report: the report writer " + script + " is missing; set LCAGENT_SCRIPTS to the scripts/ folder of "
                "the lcagent source tree");
  std::vector<std::string> owned = {ReportPython(), script, dir};
  if (reproduction) owned.push_back("--reproduce");
  if (quiet) owned.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The script films episodes with `binary`.
  std::vector<std::string> env_owned;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("LCAGENT_BIN=", 0) != 0) env_owned.emplace_back(*e);
  env_owned.push_back("LCAGENT_BIN=" + binary);
  std::vector<char*> envp;
  for (std::string& e : env_owned) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(fmt::format("report: fork failed: {}", std::strerror(errno)));
  if (pid == 0) {
    ::execvpe(argv[0], argv.data(), envp.data());
    const char msg[] = "report: cannot start Python (set LCAGENT_PYTHON, or install python3-matplotlib)\n";
    (void)!::write(2, msg, sizeof(msg) - 1);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(fmt::format("report: waitpid failed: {}", std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format("report: `{}` failed ({}); its error is above", Join(owned, " "),
                            WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status)) : "killed"));
  return (std::filesystem::path(dir) / "report.html").string();
}

}  // namespace lcagent::reproduce
