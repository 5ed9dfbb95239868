// Where lcagent finds its data files (scene, prompts).
#pragma once

#include <string>

namespace lcagent {

// The asset directory: $LCAGENT_ASSETS when set, else the source tree's assets/ (set at build time).
std::string AssetDir();

// Path of a file inside the asset directory; throws lcagent::Error when it does not exist.
std::string AssetPath(const std::string& relative);

}  // namespace lcagent
