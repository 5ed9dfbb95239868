// The report pages (report.md and one self-contained report.html) are written by
// scripts/report.py, since their figures are matplotlib's; this runs it and waits.
#pragma once

#include <string>

namespace lcagent::reproduce {

// The Python that runs the scripts: $LCAGENT_PYTHON, else /usr/bin/python3 (Debian's, with the
// matplotlib and numpy of scripts/install-deps.sh), else python3 on PATH.
std::string ReportPython();

// Runs `python ScriptDir()/report.py DIR` (with `--reproduce` for a reproduction's directory) and
// returns the path of DIR/report.html. Throws lcagent::Error naming the command and its exit when it
// fails (the script prints why on stderr).
std::string WriteReport(const std::string& dir, bool reproduction, bool quiet);

}  // namespace lcagent::reproduce
