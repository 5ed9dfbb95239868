// Alone in its translation unit (no unity batch): a new commit recompiles this file only.
#include "cli/revision.h"

#include "lcagent_revision.h"

namespace lcagent::cli {

const char* BuildRevision() { return LCAGENT_REVISION; }

}  // namespace lcagent::cli
