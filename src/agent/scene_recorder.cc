#include "agent/scene_recorder.h"

#include "io/image_ops.h"

namespace lcagent::agent {

int TiledWidth(const RenderConfig& render, int scale) {
  return render.width * static_cast<int>(render.cameras.size()) * scale;
}
int TiledHeight(const RenderConfig& render, int scale) { return render.height * scale; }

TextStyle BandStyle(int scale) {
  TextStyle style;
  style.pixel_height = scale == 1 ? 10 : 14;
  style.margin = scale == 1 ? 2 : 4;
  return style;
}

SceneRecorder::SceneRecorder(const mjModel* model, SceneRecording spec)
    : spec_(std::move(spec)), renderer_(model, spec_.render) {
  if (!spec_.video.empty() && !spec_.open_at_first_frame) {
    video_ = std::make_unique<VideoWriter>(spec_.video, width(), height(), spec_.fps);
  }
}

SceneRecorder::~SceneRecorder() = default;

std::vector<RgbImage> SceneRecorder::Views(const mjModel* m, const mjData* d) { return renderer_.Render(m, d); }

RgbImage SceneRecorder::Frame(const mjModel* m, const mjData* d, int scale) {
  return Upscale(TileHorizontally(renderer_.Render(m, d)), scale > 0 ? scale : spec_.scale);
}

RgbImage SceneRecorder::Blank(int scale) const {
  const int s = scale > 0 ? scale : spec_.scale;
  return RgbImage(TiledWidth(spec_.render, s), TiledHeight(spec_.render, s));
}

RgbImage SceneRecorder::WithBand(const RgbImage& frame, const std::vector<std::string>& lines, int scale) const {
  if (!text_) text_.emplace();
  return WithTextBand(frame, lines, *text_, BandStyle(scale > 0 ? scale : spec_.scale));
}

void SceneRecorder::OpenVideo(int width, int height) {
  if (!spec_.video.empty() && !video_) video_ = std::make_unique<VideoWriter>(spec_.video, width, height, spec_.fps);
}

void SceneRecorder::AddToVideo(const RgbImage& frame, int repeat) {
  if (spec_.video.empty()) return;
  if (!video_) video_ = std::make_unique<VideoWriter>(spec_.video, frame.width, frame.height, spec_.fps);
  for (int i = 0; i < repeat; ++i) video_->AddFrame(frame);
}

void SceneRecorder::Close() {
  if (video_) video_->Close();
}

}  // namespace lcagent::agent
