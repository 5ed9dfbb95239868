// Where lcagent finds its data files (scene, prompts).
#pragma once

#include <string>

namespace lcagent {

// The asset directory: $LCAGENT_ASSETS when set; else share/lcagent/assets beside an installed
// lcagent (InstalledPath); else the source tree's assets/ (set at build time).
std::string AssetDir();

// `relative` (e.g. "share/lcagent/assets") under the install prefix of the file that holds this
// code, when that file lies where `cmake --install` puts it (PREFIX/bin/lcagent, or the Python
// module in PREFIX/lib/python3.X/dist-packages/lcagent/) and the prefix has it; "" otherwise. How
// an installed lcagent finds what was installed beside it, wherever the prefix.
std::string InstalledPath(const std::string& relative);

// The directory of the Python scripts the binary runs (the report writer, scripts/report.py):
// $LCAGENT_SCRIPTS when set; else share/lcagent/scripts beside an installed lcagent; else the
// source tree's scripts/ (set at build time).
std::string ScriptDir();

// Path of a file inside the asset directory; throws lcagent::Error when it does not exist.
std::string AssetPath(const std::string& relative);

// The trained artefacts shipped under assets/models/ (each directory's README says the command and
// commit that made it and its measured success): the skills library that `lcagent run` and
// `lcagent imitate` use when given no --skills, and the stack policy `lcagent eval` evaluates
// when given no run directory.
inline constexpr const char kShippedSkills[] = "models/skills";
inline constexpr const char kShippedStackPolicy[] = "models/policy_stack";

}  // namespace lcagent
