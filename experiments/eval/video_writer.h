#pragma once
// MP4 episode videos through OpenCV's VideoWriter (built only with OpenCV: MDQN_HAVE_OPENCV).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mdqn::experiments {

/// Whether this build can write videos.
bool can_write_video();

/// Appends RGB frames (row-major (height, width, 3) uint8) to an MP4 file ('mp4v' codec).
class VideoWriter {
 public:
  /// Throws std::runtime_error when built without OpenCV or the file cannot be opened;
  /// std::invalid_argument for a non-positive size or fps.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  /// rgb.size() must be width * height * 3 (std::invalid_argument otherwise).
  void write(const std::vector<uint8_t>& rgb);
  int64_t frames() const { return frames_; }
  /// Flushes and closes the file (also done by the destructor).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // Read only by the OpenCV build's write(); the build without OpenCV only stores them.
  [[maybe_unused]] int width_, height_;
  int64_t frames_ = 0;
};

/// Frame count, width and height of a video file as OpenCV reads it back (for tests and checks).
struct VideoInfo {
  int64_t frames = 0;
  int width = 0, height = 0;
};
VideoInfo probe_video(const std::string& path);

}  // namespace mdqn::experiments
