#include <cstdarg>
#include <cstring>
#include <string>

#include <spdlog/spdlog.h>

#include "io/ffmpeg_handles.h"

extern "C" {
#include <libavutil/log.h>
}

namespace lcagent::ffmpeg {
namespace {

void ToSpdlog(void* avcl, int level, const char* fmt, va_list args) {
  if (level > AV_LOG_WARNING) return;  // FFmpeg's info and debug chatter
  char line[1024];
  int print_prefix = 1;
  av_log_format_line2(avcl, level, fmt, args, line, sizeof(line), &print_prefix);
  std::string text(line);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (!text.empty()) spdlog::debug("ffmpeg: {}", text);
}

}  // namespace

void RouteLogsToSpdlog() { av_log_set_callback(&ToSpdlog); }

}  // namespace lcagent::ffmpeg
