// The report pages (report.md and one self-contained report.html) are written by
// scripts/report.py, since their figures are matplotlib's; this runs it and waits.
#pragma once

#include <string>

namespace lcagent::reproduce {

// The Python that runs the scripts: $LCAGENT_PYTHON, else /usr/bin/python3 (Debian's, with the
// matplotlib and numpy of scripts/install-deps.sh), else python3 on PATH.
std::string ReportPython();

// Runs `python ScriptDir()/report.py DIR` (with `--reproduce` for a reproduction's directory) and
// returns the path of DIR/report.html. The script films episodes with `binary` (LCAGENT_BIN; a
// reproduction's pinned copy, so a rebuild meanwhile does not matter). Throws lcagent::Error naming
// the command and its exit when it fails (the script prints why on stderr).
// With `docs_dir` (a reproduction only), also DOCS_DIR/reproduction.md with its figures beside it.
std::string WriteReport(const std::string& dir, bool reproduction, bool quiet, const std::string& binary,
                        const std::string& docs_dir = "");

// This process's binary (/proc/self/exe); throws lcagent::Error when it cannot be read or was
// replaced on disk since it started (a rebuild), naming the fix.
std::string SelfBinary();

}  // namespace lcagent::reproduce
