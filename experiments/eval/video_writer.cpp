// OpenCV-backed MP4 writer; without OpenCV every entry point reports that videos are unavailable.
#include "experiments/eval/video_writer.h"

#include <stdexcept>

#ifdef MDQN_HAVE_OPENCV
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#endif

namespace mdqn::experiments {
#ifdef MDQN_HAVE_OPENCV
struct VideoWriter::Impl {
  cv::VideoWriter writer;
};

bool can_write_video() { return true; }

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("video: frame size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (!(fps > 0)) throw std::invalid_argument("video: fps must be > 0, got " + std::to_string(fps));
  impl_->writer.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(width, height));
  if (!impl_->writer.isOpened())
    throw std::runtime_error("video: OpenCV cannot open '" + path + "' for writing (mp4v codec)");
}

VideoWriter::~VideoWriter() { close(); }

void VideoWriter::write(const std::vector<uint8_t>& rgb) {
  const size_t want = static_cast<size_t>(width_) * height_ * 3;
  if (rgb.size() != want)
    throw std::invalid_argument("video: frame must have " + std::to_string(want) + " bytes (" + std::to_string(height_) +
                                "x" + std::to_string(width_) + "x3), got " + std::to_string(rgb.size()));
  // OpenCV writes BGR; the frame is only read, but cv::Mat wants a non-const pointer.
  const cv::Mat frame(height_, width_, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(frame, bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(bgr);
  ++frames_;
}

void VideoWriter::close() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
}

VideoInfo probe_video(const std::string& path) {
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) throw std::runtime_error("video: OpenCV cannot open '" + path + "' for reading");
  VideoInfo info;
  info.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  // Count decoded frames: the container's frame-count property is only an estimate for some codecs.
  cv::Mat f;
  while (cap.read(f)) ++info.frames;
  return info;
}
#else
namespace {
[[noreturn]] void no_opencv() {
  throw std::runtime_error("video: this mdqn was built without OpenCV (configure with libopencv-dev installed, "
                           "MDQN_WITH_RENDER=AUTO or ON)");
}
}  // namespace

struct VideoWriter::Impl {};

bool can_write_video() { return false; }
VideoWriter::VideoWriter(const std::string&, int width, int height, double) : width_(width), height_(height) { no_opencv(); }
VideoWriter::~VideoWriter() = default;
void VideoWriter::write(const std::vector<uint8_t>&) { no_opencv(); }
void VideoWriter::close() {}
VideoInfo probe_video(const std::string&) { no_opencv(); }
#endif

}  // namespace mdqn::experiments
