#include "core/assets.h"

#include <cstdlib>
#include <filesystem>

#include "core/error.h"

namespace lcagent {

std::string AssetDir() {
  if (const char* env = std::getenv("LCAGENT_ASSETS"); env && *env) return env;
  return LCAGENT_ASSET_DIR;
}

std::string AssetPath(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(AssetDir()) / relative;
  if (!std::filesystem::exists(p)) {
    throw Error("asset '" + p.string() + "' not found; set LCAGENT_ASSETS to the assets/ folder of " +
                "the lcagent source tree");
  }
  return p.string();
}

}  // namespace lcagent
