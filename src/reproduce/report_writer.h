// The report pages (report.md and one self-contained report.html) are written by
// scripts/report.py, since their figures are matplotlib's; this runs it and waits.
#pragma once

#include <string>

namespace lcagent::reproduce {

// The Python that runs the scripts: $LCAGENT_PYTHON, else /usr/bin/python3 (Debian's, with the
// matplotlib and numpy of scripts/install-deps.sh), else python3 on PATH.
std::string ReportPython();

struct ReportOptions {
  bool reproduction = false;  // DIR is a reproduction's (`--reproduce`)
  bool quiet = false;
  std::string binary;  // films the episodes (LCAGENT_BIN): a reproduction's pinned copy, so a rebuild meanwhile does not matter
  std::string docs_dir;  // a reproduction only: also DOCS_DIR/reproduction.md with its figures beside it
  std::string readme;  // a reproduction only: the Markdown file whose verdicts region is rewritten
};

// Runs `python ScriptDir()/report.py DIR` and returns the path of DIR/report.html. Throws
// lcagent::Error naming the command and its exit when it fails (the script prints why on stderr).
std::string WriteReport(const std::string& dir, const ReportOptions& options);

// This process's binary (/proc/self/exe); throws lcagent::Error when it cannot be read or was
// replaced on disk since it started (a rebuild), naming the fix.
std::string SelfBinary();

}  // namespace lcagent::reproduce
