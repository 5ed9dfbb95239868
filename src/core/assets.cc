#include "core/assets.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"

namespace lcagent {

std::string InstalledPath(const std::string& relative) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&InstalledPath), &info) == 0 || info.dli_fname == nullptr) return "";
  std::error_code ec;
  const std::filesystem::path here = std::filesystem::weakly_canonical(info.dli_fname, ec).parent_path();
  // The layout `cmake --install` writes, and no other (a build tree inside a prefix must not pick
  // up an older install): bin/lcagent one level below the prefix, the Python module
  // lib/python3.X/dist-packages/lcagent/_lcagent*.so four.
  for (const char* up : {"..", "../../../.."}) {
    const std::filesystem::path candidate = (here / up / relative).lexically_normal();
    if (std::filesystem::exists(candidate, ec)) return candidate.string();
  }
  return "";
}

std::string AssetDir() {
  if (const char* env = std::getenv("LCAGENT_ASSETS"); env && *env) return env;
  if (std::string installed = InstalledPath("share/lcagent/assets"); !installed.empty()) return installed;
  return LCAGENT_ASSET_DIR;
}

std::string ScriptDir() {
  if (const char* env = std::getenv("LCAGENT_SCRIPTS"); env && *env) return env;
  if (std::string installed = InstalledPath("share/lcagent/scripts"); !installed.empty()) return installed;
  return LCAGENT_SCRIPT_DIR;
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
