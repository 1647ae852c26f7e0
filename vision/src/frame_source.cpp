#include "foos/vision/frame_source.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace foos::vision {

namespace {

namespace fs = std::filesystem;

constexpr double kDefaultFps = 200;  // docs/spec.md's camera

std::string lower_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_image_file(const fs::path& p) {
  const std::string ext = lower_extension(p);
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".pnm"})
    if (ext == e) return true;
  return false;
}

bool is_video_file(const fs::path& p) {
  const std::string ext = lower_extension(p);
  for (const char* e : {".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg", ".wmv",
                        ".flv", ".mjpeg", ".mjpg", ".y4m", ".ogv", ".ts"})
    if (ext == e) return true;
  return false;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
}

// A printf integer field, as cv::VideoCapture's image sequences take it: %d, %04d, ...
bool has_printf_field(const std::string& s) {
  for (size_t i = s.find('%'); i != std::string::npos; i = s.find('%', i + 1)) {
    size_t j = i + 1;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    if (j < s.size() && s[j] == 'd') return true;
  }
  return false;
}

void sort_natural(std::vector<std::string>& files) {
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
}

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      // Compare the runs' values: without leading zeros, the longer is larger, else by digits.
      size_t ie = i, je = j;
      while (ie < a.size() && digit(a[ie])) ++ie;
      while (je < b.size() && digit(b[je])) ++je;
      size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      const size_t la = ie - is, lb = je - js;
      if (la != lb) return la < lb;
      const int c = a.compare(is, la, b, js, lb);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if (i < a.size() || j < b.size()) return i >= a.size();  // a prefix comes first
  return a < b;  // the same in natural order ("f01" and "f1"): a strict order all the same
}

cv::Mat as_detector_image(const cv::Mat& image, const std::string& name) {
  if (image.depth() != CV_8U)
    throw FrameSourceError(name + ": only 8-bit images are read, this one has " +
                           std::to_string(8 * image.elemSize1()) + "-bit channels");
  if (image.channels() == 1 || image.channels() == 3) return image;
  if (image.channels() == 4) {
    cv::Mat out;
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
    return out;
  }
  throw FrameSourceError(name + ": an image with " + std::to_string(image.channels()) +
                         " channels (1 grey, 3 BGR or 4 BGRA)");
}

cv::Mat read_image_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw FrameSourceError(path + ": no such image file");
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw FrameSourceError(path + ": cannot read the image");
  return as_detector_image(image, path);
}

// ---- video file ----

VideoFileSource::VideoFileSource(const std::string& path, double fps) : path_(path) {
  if (!capture_.open(path, cv::CAP_ANY) || !capture_.isOpened())
    throw FrameSourceError(path + ": cannot open it as a video");
  const double own = capture_.get(cv::CAP_PROP_FPS);
  fps_ = fps > 0 ? fps : own > 0 && own < 1e5 ? own : kDefaultFps;
}

std::optional<Frame> VideoFileSource::next() {
  if (!capture_.read(raw_) || raw_.empty()) return std::nullopt;
  Frame f;
  f.index = index_++;
  f.name = "frame " + std::to_string(f.index);
  f.image = as_detector_image(raw_, path_ + ", " + f.name);
  f.capture_time_s = static_cast<double>(f.index) / fps_;
  return f;
}

std::string VideoFileSource::describe() const {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps_);
  return "video " + path_ + " at " + rate + " fps";
}

// ---- image files ----

ImageFilesSource::ImageFilesSource(std::vector<std::string> files, std::string what, double fps)
    : files_(std::move(files)), what_(std::move(what)), fps_(fps > 0 ? fps : kDefaultFps) {}

std::unique_ptr<ImageFilesSource> ImageFilesSource::folder(const std::string& dir, double fps) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && is_image_file(e.path())) files.push_back(e.path().string());
  if (ec) throw FrameSourceError(dir + ": cannot list the folder: " + ec.message());
  if (files.empty())
    throw FrameSourceError(dir + ": the folder holds no images (.png, .jpg, .bmp, .tif, .pgm)");
  sort_natural(files);
  return std::make_unique<ImageFilesSource>(std::move(files), "folder " + dir, fps);
}

std::unique_ptr<ImageFilesSource> ImageFilesSource::glob(const std::string& pattern, double fps) {
  const fs::path p(pattern);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string name = p.filename().string();
  if (dir.string().find_first_of("*?[") != std::string::npos)
    throw FrameSourceError(pattern + ": wildcards only in the file name, not in folders");
  std::vector<std::string> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && fnmatch(name.c_str(), e.path().filename().c_str(), 0) == 0)
      files.push_back(e.path().string());
  if (files.empty()) throw FrameSourceError(pattern + ": no file matches");
  sort_natural(files);
  return std::make_unique<ImageFilesSource>(std::move(files), "glob '" + pattern + "'", fps);
}

std::optional<Frame> ImageFilesSource::next() {
  if (index_ >= files_.size()) return std::nullopt;
  Frame f;
  f.index = index_;
  f.name = fs::path(files_[index_]).filename().string();
  f.image = read_image_file(files_[index_]);
  f.capture_time_s = static_cast<double>(index_) / fps_;
  ++index_;
  return f;
}

std::string ImageFilesSource::describe() const {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps_);
  return std::to_string(files_.size()) + " images of " + what_ + " at " + rate + " fps";
}

// ---- camera ----

DeviceSource::DeviceSource(const std::string& device, double fps, double exposure)
    : device_(device) {
  const bool opened = all_digits(device) ? capture_.open(std::stoi(device), cv::CAP_V4L2) ||
                                               capture_.open(std::stoi(device), cv::CAP_ANY)
                                         : capture_.open(device, cv::CAP_V4L2) ||
                                               capture_.open(device, cv::CAP_ANY);
  if (!opened || !capture_.isOpened())
    throw FrameSourceError(device + ": cannot open the camera" +
                           (all_digits(device) ? " of this index" : ""));
  if (fps > 0) capture_.set(cv::CAP_PROP_FPS, fps);
  if (exposure != 0) capture_.set(cv::CAP_PROP_EXPOSURE, exposure);
  opened_ = std::chrono::steady_clock::now();
}

std::optional<Frame> DeviceSource::next() {
  if (!capture_.read(raw_) || raw_.empty()) return std::nullopt;
  Frame f;
  f.capture_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  f.index = index_++;
  f.name = "frame " + std::to_string(f.index);
  f.image = as_detector_image(raw_, device_ + ", " + f.name);
  return f;
}

std::string DeviceSource::describe() const {
  return "camera " + device_;
}

// ---- pushed frames ----

PushedFrameSource::PushedFrameSource(size_t capacity) : capacity_(std::max<size_t>(1, capacity)) {}

bool PushedFrameSource::push(Frame frame) {
  bool pushed_out = false;
  {
    std::lock_guard lock(mutex_);
    if (closed_) return false;
    if (queue_.size() >= capacity_) {
      queue_.pop_front();
      ++dropped_;
      pushed_out = true;
    }
    queue_.push_back(std::move(frame));
  }
  cv_.notify_one();
  return !pushed_out;
}

void PushedFrameSource::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::optional<Frame> PushedFrameSource::next() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return closed_ || !queue_.empty(); });
  if (queue_.empty()) return std::nullopt;
  Frame f = std::move(queue_.front());
  queue_.pop_front();
  return f;
}

uint64_t PushedFrameSource::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

// ---- the factory ----

std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, double fps_hint,
                                               double camera_exposure) {
  if (spec.empty()) throw FrameSourceError("an empty source: give a file, folder or camera");
  if (all_digits(spec) || spec.rfind("/dev/", 0) == 0)
    return std::make_unique<DeviceSource>(spec, fps_hint, camera_exposure);
  if (has_printf_field(spec)) return std::make_unique<VideoFileSource>(spec, fps_hint);
  if (spec.find_first_of("*?[") != std::string::npos) return ImageFilesSource::glob(spec, fps_hint);
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return ImageFilesSource::folder(spec, fps_hint);
  if (!fs::exists(spec, ec))
    throw FrameSourceError(spec +
                           ": no such file, folder or camera (a camera is an index or "
                           "/dev/videoN)");
  if (is_image_file(spec))
    return std::make_unique<ImageFilesSource>(std::vector<std::string>{spec}, "file " + spec,
                                              fps_hint);
  if (is_video_file(spec)) return std::make_unique<VideoFileSource>(spec, fps_hint);
  throw FrameSourceError(spec +
                         ": neither a video (.mp4, .avi, .mkv, .mov, ...), an image, a folder "
                         "nor a camera");
}

}  // namespace foos::vision
