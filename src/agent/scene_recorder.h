// What a person watches of a scene: the cameras' views side by side (RenderConfig's, two 128x128
// views: a 256x128 frame), upscaled, optionally with lines of text in a band under them, into an
// MP4 and PNG files. One implementation for `lcagent episode` / `render` (recorded_episode.h),
// demonstrations (skills/demonstration.h), `lcagent run --video` and `lcagent imitate`'s
// pictures. Here in agent/ because it needs env/ (the renderer) and io/ (images, text, video).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "env/renderer.h"
#include "io/text_overlay.h"
#include "io/video_writer.h"

namespace lcagent::agent {

// Where and how a recorder writes.
struct SceneRecording {
  std::string video;   // MP4 path; "" for no video
  int scale = 2;       // upscale of the tiled views
  int fps = 30;
  RenderConfig render;
  // false: the video is opened at construction, at the tiled size (a bad path fails before any
  // frame is made); true: at the first frame, whose size then sets the video's (frames with a band).
  bool open_at_first_frame = false;
};

// The tiled frame's size for `render`'s views at `scale`.
int TiledWidth(const RenderConfig& render, int scale);
int TiledHeight(const RenderConfig& render, int scale);

// The text style of a band under a frame at `scale` (smaller type for the 1x strips).
TextStyle BandStyle(int scale);

class SceneRecorder {
 public:
  // Creates the renderer for `model` (throws lcagent::Error naming an EGL failure) and, unless
  // open_at_first_frame, the video (throws naming the path).
  SceneRecorder(const mjModel* model, SceneRecording spec);
  ~SceneRecorder();

  // The views of (m, d), as rendered.
  std::vector<RgbImage> Views(const mjModel* m, const mjData* d);
  // The views tiled side by side and upscaled by `scale` (spec.scale when 0).
  RgbImage Frame(const mjModel* m, const mjData* d, int scale = 0);
  // A black frame of the tiled size at `scale` (spec.scale when 0).
  RgbImage Blank(int scale = 0) const;
  // `frame` with `lines` in a band under it, in BandStyle(scale).
  RgbImage WithBand(const RgbImage& frame, const std::vector<std::string>& lines, int scale = 0) const;
  // Opens the video now at width x height (open_at_first_frame: when the size is known before the
  // first frame, so a bad path fails before any work); throws naming the path.
  void OpenVideo(int width, int height);
  // Appends `frame` to the video `repeat` times (a no-op without a video).
  void AddToVideo(const RgbImage& frame, int repeat = 1);
  // Finishes the video (throws naming the path on a failed final write); a no-op without one.
  void Close();

  // The video written so far; null without one (or before its first frame).
  const VideoWriter* video() const { return video_.get(); }
  int scale() const { return spec_.scale; }
  int width() const { return TiledWidth(spec_.render, spec_.scale); }
  int height() const { return TiledHeight(spec_.render, spec_.scale); }
  const RenderConfig& render_config() const { return spec_.render; }
  std::string vendor() const { return renderer_.Vendor(); }

 private:
  SceneRecording spec_;
  Renderer renderer_;
  mutable std::optional<TextRenderer> text_;  // loaded at the first band
  std::unique_ptr<VideoWriter> video_;
};

}  // namespace lcagent::agent
