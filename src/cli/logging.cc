#include "cli/logging.h"

#include <filesystem>
#include <memory>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/run_directory.h"

namespace lcagent::cli {
namespace {

// "%*": the level and a colon for everything but notices ("warning: ", "debug: "), so that a
// notice reads as a plain line and the rest as the CLI's error line does.
class LevelPrefix : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    if (msg.level == spdlog::level::info) return;
    const spdlog::string_view_t name =
        msg.level == spdlog::level::warn ? spdlog::string_view_t("warning") : spdlog::level::to_string_view(msg.level);
    dest.append(name.data(), name.data() + name.size());
    const spdlog::string_view_t colon(": ");
    dest.append(colon.data(), colon.data() + colon.size());
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<LevelPrefix>(); }
};

}  // namespace

void AddLogFlags(CLI::App& app, GlobalOptions& global) {
  app.fallthrough();
  app.add_flag("-q,--quiet", global.quiet, "Only warnings and errors on stderr, no progress line");
  app.add_flag("-v,--verbose", global.verbose, "Debug detail on stderr");
}

void ConfigureLogging(const std::string& command, const GlobalOptions& global) {
  if (global.quiet && global.verbose) throw Error("--quiet and --verbose contradict each other; give one");
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<LevelPrefix>('*').set_pattern("lcagent " + command + ": %*%v");
  sink->set_formatter(std::move(formatter));
  sink->set_level(global.quiet ? spdlog::level::warn : global.verbose ? spdlog::level::debug : spdlog::level::info);
  auto logger = std::make_shared<spdlog::logger>(command, sink);
  logger->set_level(spdlog::level::debug);  // each sink filters for itself
  logger->flush_on(spdlog::level::debug);   // a killed run keeps its log
  spdlog::set_default_logger(logger);
}

void LogToRunDirectory(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / run_file::kLog).string();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create the run directory '" + dir + "' for its log file: " + ec.message());
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink;
  try {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
  } catch (const spdlog::spdlog_ex& e) {
    throw Error("cannot open the run's log file '" + path + "': " + e.what());
  }
  sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %l %v");
  sink->set_level(spdlog::level::debug);
  spdlog::default_logger()->sinks().push_back(sink);
}

}  // namespace lcagent::cli
