// Where camera frames come from: a video file, a folder (or glob) of images, a V4L2 camera, or
// frames pushed in by another thread (foos-vision pushes the decoded `foos/camera_frame`
// samples; the DDS types stay in services/). foos-vision and `foos vision track` open their
// input with open_frame_source and feed it, frame by frame, to a TrackingLoop (pipeline.h).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace foos::vision {

struct Frame {
  cv::Mat image;              // CV_8UC1 (grey) or CV_8UC3 (BGR)
  double capture_time_s = 0;  // the end of the exposure
  double exposure_s = 0;      // shutter time; a moving ball is measured at its middle. 0: unknown
  uint64_t index = 0;         // 0, 1, 2, ... in the source's order (or the sender's number)
  // Which frame it is, for the CSV and messages: the file name for images, "frame N" else.
  std::string name;
  // Lockstep: the simulator's tick (and its epoch) that carried the frame (0: none), and
  // whether it was the tick's last frame (the one the simulator waits an ack for).
  uint64_t tick = 0;
  uint32_t epoch = 0;
  bool last_in_tick = false;
};

// A source that cannot be opened or read: the message names the argument (or file) and why.
struct FrameSourceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame; nothing at the end (the last file or video frame, a camera that stopped, a
  // closed queue). Throws FrameSourceError for a frame that cannot be read or converted.
  virtual std::optional<Frame> next() = 0;
  // What it reads, for logs: "video match.mp4 at 200 fps", "14 images in run/", ...
  virtual std::string describe() const = 0;
  // The rate its frames are timed at (time = index / fps); 0: timed by the clock or the pusher.
  virtual double fps() const { return 0; }
  // Frames arrive as they happen (a camera, pushed frames) rather than as fast as they are read.
  virtual bool live() const { return false; }
};

// Frames of a video file, or of an image sequence cv::VideoCapture reads as one
// ("frame_%04d.png"), timed index / fps.
class VideoFileSource : public FrameSource {
 public:
  // fps <= 0: the file's own rate, else 200 fps. Throws FrameSourceError naming `path`.
  explicit VideoFileSource(const std::string& path, double fps = 0);
  std::optional<Frame> next() override;
  std::string describe() const override;
  double fps() const override { return fps_; }

 private:
  std::string path_;
  cv::VideoCapture capture_;
  cv::Mat raw_;
  double fps_ = 0;
  uint64_t index_ = 0;
};

// Image files in natural order (numbers by value: img_2.png before img_10.png), timed
// index / fps. Each frame's name is its file name.
class ImageFilesSource : public FrameSource {
 public:
  // A folder's image files (.png, .jpg, .jpeg, .bmp, .tif, .tiff, .pgm, .ppm, .pnm).
  static std::unique_ptr<ImageFilesSource> folder(const std::string& dir, double fps = 0);
  // The files matching a glob in the file name part ("run/f*.png").
  static std::unique_ptr<ImageFilesSource> glob(const std::string& pattern, double fps = 0);
  // These files, in this order (fps <= 0: 200 fps).
  ImageFilesSource(std::vector<std::string> files, std::string what, double fps = 0);

  std::optional<Frame> next() override;
  std::string describe() const override;
  double fps() const override { return fps_; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::vector<std::string> files_;
  std::string what_;  // "folder run/" or "glob 'run/*.png'"
  double fps_ = 0;
  size_t index_ = 0;
};

// A camera through cv::VideoCapture (V4L2 first, else any backend): an index or a device path.
// Frames are timed by the steady clock when read, in seconds since the source was opened (a
// camera that drops frames keeps true times). Not testable without a camera.
class DeviceSource : public FrameSource {
 public:
  // fps > 0 and exposure != 0 are requested from the driver (CAP_PROP_FPS, CAP_PROP_EXPOSURE,
  // exposure in driver units). Throws FrameSourceError naming `device`.
  DeviceSource(const std::string& device, double fps = 0, double exposure = 0);
  std::optional<Frame> next() override;
  std::string describe() const override;
  bool live() const override { return true; }

 private:
  std::string device_;
  cv::VideoCapture capture_;
  cv::Mat raw_;
  std::chrono::steady_clock::time_point opened_;
  uint64_t index_ = 0;
};

// Frames handed over by another thread (foos-vision's DDS reader): next() waits for one. When
// the consumer falls behind, the oldest queued frame is dropped, as a DDS reader keeping the
// last `capacity` samples drops them.
class PushedFrameSource : public FrameSource {
 public:
  explicit PushedFrameSource(size_t capacity = 4);
  // Any thread. False when the frame was not queued (closed) or pushed out an older one.
  bool push(Frame frame);
  // next() returns the queued frames, then nothing; later pushes are refused.
  void close();
  std::optional<Frame> next() override;
  std::string describe() const override { return "pushed frames"; }
  bool live() const override { return true; }
  uint64_t dropped() const;  // frames pushed out by newer ones

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  bool closed_ = false;
  uint64_t dropped_ = 0;
};

// Opens `spec` by what it is:
// - an integer ("0") or a path under /dev/ ("/dev/video0"): a camera (DeviceSource);
// - a name with a printf field ("run/f_%04d.png"): an image sequence (VideoFileSource);
// - wildcards in the file name ("run/*.png"): those images (ImageFilesSource::glob);
// - an existing folder: its images; an existing image file: that one image;
// - an existing file with a video extension (.mp4, .avi, .mkv, .mov, .m4v, .webm, .mpg, .mpeg,
//   .wmv, .flv, .mjpeg, .mjpg, .y4m, .ogv, .ts): a video (VideoFileSource).
// fps_hint > 0: the rate files are timed at, and the rate requested from a camera. Throws
// FrameSourceError naming `spec` when it is none of these or cannot be opened.
std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, double fps_hint = 0,
                                               double camera_exposure = 0);

// a < b in natural order: runs of digits compare by value ("img_2" < "img_10"), the rest by
// character; equal values with different zero padding fall back to the plain comparison.
bool natural_less(const std::string& a, const std::string& b);

// An image as the detector takes it: 8-bit grey or BGR (BGRA loses its alpha). Throws
// FrameSourceError naming `name` otherwise.
cv::Mat as_detector_image(const cv::Mat& image, const std::string& name);

// An image file read as it is stored, then as_detector_image. Throws FrameSourceError.
cv::Mat read_image_file(const std::string& path);

}  // namespace foos::vision
