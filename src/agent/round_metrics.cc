#include "agent/round_metrics.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>

#include "core/error.h"
#include "core/run_directory.h"

namespace lcagent::agent {

bool MetricsHeaderReadable(const std::string& header, const MetricsColumns& columns) {
  const std::vector<std::string> names = SplitCsvLine(header);
  RoundMetrics m;
  m.success.resize(columns.goal_slugs.size());
  bool readable = true;
  VisitMetricsColumns(m, columns, [&](const std::string& name, const auto&, bool added) {
    if (!added && std::find(names.begin(), names.end(), name) == names.end()) readable = false;
  });
  return readable;
}

std::string MetricsCsvHeader(const MetricsColumns& columns) {
  RoundMetrics m;
  m.success.resize(columns.goal_slugs.size());
  std::string header;
  VisitMetricsColumns(m, columns, [&](const std::string& name, const auto&, bool) {
    header += (header.empty() ? "" : ",") + name;
  });
  return header;
}

std::string MetricsCsvRow(const RoundMetrics& m, const MetricsColumns& columns) {
  RoundMetrics row = m;
  row.success.resize(columns.goal_slugs.size());
  std::ostringstream s;
  bool first = true;
  VisitMetricsColumns(row, columns, [&](const std::string&, const auto& field, bool) {
    if (!first) s << ',';
    first = false;
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(field)>>) {
      s << CsvNumber(field);
    } else {
      s << field;
    }
  });
  return s.str();
}

RoundMetrics ParseMetricsRow(const std::string& header, const std::string& line, const MetricsColumns& columns,
                             const std::string& source) {
  const std::vector<std::string> names = SplitCsvLine(header), cells = SplitCsvLine(line);
  if (cells.size() != names.size()) {
    throw Error(source + ": a metrics row with " + std::to_string(cells.size()) + " columns, expected " +
                std::to_string(names.size()));
  }
  std::map<std::string, const std::string*> by_name;
  for (size_t i = 0; i < names.size(); ++i) by_name[names[i]] = &cells[i];
  RoundMetrics m;
  m.success.resize(columns.goal_slugs.size());
  VisitMetricsColumns(m, columns, [&](const std::string& name, auto& field, bool added) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) {
      if constexpr (std::is_floating_point_v<std::decay_t<decltype(field)>>) {
        if (added) {
          field = std::numeric_limits<double>::quiet_NaN();
          return;
        }
      }
      throw Error(source + ": no column '" + name + "' in the metrics header");
    }
    const std::string& cell = *it->second;
    using T = std::decay_t<decltype(field)>;
    try {
      size_t used = 0;
      if constexpr (std::is_floating_point_v<T>) {
        field = cell == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(cell, &used);
        if (cell == "nan") used = cell.size();
      } else {
        field = static_cast<T>(std::stoll(cell, &used));
      }
      if (used != cell.size()) throw std::invalid_argument(cell);
    } catch (const std::exception&) {
      throw Error(source + ": cannot parse the metrics row '" + line + "' (column " + name + ")");
    }
  });
  if (columns.goal_slugs.empty()) {
    m.success = {m.eval_success};
    m.min_success = m.eval_success;
  }
  return m;
}

}  // namespace lcagent::agent
