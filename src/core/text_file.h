// Whole-file text output with every failure reported: a result file that silently stays empty
// (full disk, missing directory) would pass for a finished run.
#pragma once

#include <string>

namespace lcagent {

// Writes `text` to `path` (truncating it), checking the open, the write and the final flush;
// throws lcagent::Error naming the path and the reason.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace lcagent
