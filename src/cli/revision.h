// The source tree's commit this binary was built from (cmake/revision.cmake), "-dirty" appended
// when a tracked file differed from it; "unknown" outside a git checkout.
#pragma once

namespace lcagent::cli {

const char* BuildRevision();

}  // namespace lcagent::cli
