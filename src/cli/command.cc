#include "cli/command.h"

#include <cmath>
#include <iostream>

namespace lcagent::cli {

void PrintResult(const GlobalOptions& global, const nlohmann::json& result, const std::string& human) {
  if (global.json) {
    std::cout << result.dump(2) << std::endl;
  } else if (!human.empty()) {
    std::cout << human << std::flush;
  }
}

nlohmann::json FiniteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

void AddJsonFlag(CLI::App& sub, const GlobalOptions& global) {
  sub.add_flag("--json", const_cast<GlobalOptions&>(global).json,
               "Print one JSON object with the figures on stdout (progress stays on stderr)");
}

}  // namespace lcagent::cli
