// `foos vision calibrate`: a camera's intrinsics from checkerboard images (files, folders or a
// video), and the ball's plane from pixel/table point pairs or ArUco markers at known places;
// writes a calibration file (vision/README.md, "Calibration file").
#include "vision_calibrate_command.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/config/yaml_config.h"
#include "foos/vision/calibration.h"

namespace foos::cli {

namespace {

namespace fs = std::filesystem;

struct CalibrateOptions {
  std::string checkerboard;  // COLSxROWS inner corners
  double square_m = 0;
  std::vector<std::string> images;  // files, folders or videos
  int every = 10;                   // video frames
  std::string points_file;
  std::string aruco_file;
  std::string plane_image;
  std::string intrinsics_file;
  double plane_z_m = 0.0175;
  std::string out;
};

// Refused input: the command line, a file's content, an image without what it should show.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Silences stderr (file descriptor 2) while it lives.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

struct LabelledImage {
  std::string label;  // the file, or "file, frame N"
  cv::Mat grey;
};

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp"})
    if (ext == e) return true;
  return false;
}

cv::Mat read_image(const std::string& file) {
  if (!fs::exists(file)) throw BadInput(file + ": no such file");
  cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw BadInput(file + ": cannot read the image");
  return image;
}

void read_video(const std::string& file, int every, std::vector<LabelledImage>* out) {
  cv::VideoCapture video;
  {
    // FFmpeg only, and silenced: each backend prints its own complaint about a file it cannot
    // read; ours names the file.
    const QuietStderr quiet;
    video.open(file, cv::CAP_FFMPEG);
  }
  if (!video.isOpened())
    throw BadInput(file + ": neither an image (.png, .jpg, ...) nor a video OpenCV can open");
  cv::Mat frame;
  int taken = 0;
  for (int n = 0; video.read(frame); ++n) {
    if (n % every != 0) continue;
    cv::Mat grey;
    if (frame.channels() == 1)
      grey = frame.clone();
    else
      cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    out->push_back({file + ", frame " + std::to_string(n), grey});
    ++taken;
  }
  if (taken == 0) throw BadInput(file + ": the video has no frames");
}

std::vector<LabelledImage> read_images(const std::vector<std::string>& sources, int every) {
  std::vector<LabelledImage> out;
  for (const std::string& source : sources) {
    if (!fs::exists(source)) throw BadInput(source + ": no such file or folder");
    if (fs::is_directory(source)) {
      std::vector<std::string> files;
      for (const auto& entry : fs::directory_iterator(source))
        if (entry.is_regular_file() && is_image_file(entry.path()))
          files.push_back(entry.path().string());
      if (files.empty()) throw BadInput(source + ": no images (.png, .jpg, ...) in the folder");
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) out.push_back({f, read_image(f)});
    } else if (is_image_file(source)) {
      out.push_back({source, read_image(source)});
    } else {
      read_video(source, every, &out);
    }
  }
  for (const LabelledImage& im : out)
    if (im.grey.size() != out.front().grey.size())
      throw BadInput(im.label + ": " + std::to_string(im.grey.cols) + "x" +
                     std::to_string(im.grey.rows) + ", but " + out.front().label + " is " +
                     std::to_string(out.front().grey.cols) + "x" +
                     std::to_string(out.front().grey.rows));
  return out;
}

cv::Size parse_board(const std::string& text) {
  static const std::regex pattern(R"((\d+)[xX](\d+))");
  std::smatch m;
  if (!std::regex_match(text, m, pattern))
    throw BadInput("--checkerboard: expected COLSxROWS inner corners such as 9x6, got '" + text +
                   "'");
  return {std::stoi(m[1]), std::stoi(m[2])};
}

std::string format_list(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

struct PointPairs {
  std::vector<cv::Point2d> pixels;
  std::vector<Eigen::Vector2d> table;
  std::optional<double> z_m;  // the points' height, when the file gives it
};

// The optional top-level `z_m` of a points or markers file.
std::optional<double> read_z(const config::Node& root) {
  const bool given = root.has("z_m");
  const double z = root.number("z_m", 0);
  return given ? std::optional<double>(z) : std::nullopt;
}

// Two numbers at `key` of `node`, read earlier with numbers(): every key of an item is read and
// finish() run first, so that a misspelt key is named as such rather than reported missing.
void check_pair(const config::Node& node, const std::string& key, const std::vector<double>& v,
                const std::string& what) {
  if (!node.has(key)) node.fail(key, "is required (" + what + ")");
  if (v.size() != 2)
    node.fail(key, "must be " + what + ", got " + std::to_string(v.size()) + " numbers");
}

// points: [{pixel: [u, v], table: [x, y]}, ...]
PointPairs read_points(const std::string& file) {
  const config::Node root = config::Node::load_file(file);
  const std::vector<config::Node> items = root.items("points");
  PointPairs pairs;
  pairs.z_m = read_z(root);
  root.finish();
  if (items.empty()) root.fail("points", "is required (a list of {pixel: [u, v], table: [x, y]})");
  for (const config::Node& item : items) {
    const std::vector<double> px = item.numbers("pixel");
    const std::vector<double> xy = item.numbers("table");
    item.finish();
    check_pair(item, "pixel", px, "[u, v] in pixels");
    check_pair(item, "table", xy, "[x, y] in metres");
    pairs.pixels.emplace_back(px[0], px[1]);
    pairs.table.emplace_back(xy[0], xy[1]);
  }
  return pairs;
}

// markers: [{id: 0, table: [x, y]}, ...] -> id -> table point
std::map<int, Eigen::Vector2d> read_markers(const std::string& file, std::optional<double>* z_m) {
  const config::Node root = config::Node::load_file(file);
  const std::vector<config::Node> items = root.items("markers");
  *z_m = read_z(root);
  root.finish();
  if (items.empty()) root.fail("markers", "is required (a list of {id: N, table: [x, y]})");
  std::map<int, Eigen::Vector2d> markers;
  for (const config::Node& item : items) {
    // DICT_4X4_50 has ids 0 to 49.
    const int id = item.integer("id", -1, config::in_range(0, 49));
    const std::vector<double> xy = item.numbers("table");
    item.finish();
    if (!item.has("id")) item.fail("id", "is required (a marker id, 0 to 49)");
    check_pair(item, "table", xy, "[x, y] in metres");
    if (!markers.emplace(id, Eigen::Vector2d(xy[0], xy[1])).second)
      item.fail("id", "marker " + std::to_string(id) + " is listed twice");
  }
  return markers;
}

PointPairs find_markers(const CalibrateOptions& o, const vision::Intrinsics& intrinsics) {
  PointPairs pairs;
  const std::map<int, Eigen::Vector2d> markers = read_markers(o.aruco_file, &pairs.z_m);
  const cv::Mat image = read_image(o.plane_image);
  if (image.cols != intrinsics.width || image.rows != intrinsics.height)
    throw BadInput(o.plane_image + ": " + std::to_string(image.cols) + "x" +
                   std::to_string(image.rows) + ", but the intrinsics are for " +
                   std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height));
  std::vector<int> seen;
  for (const vision::MarkerSighting& s : vision::find_aruco_markers(image)) {
    const std::string where = "marker " + std::to_string(s.id) + " at (" +
                              config::format_number(std::round(s.centre.x * 10) / 10) + ", " +
                              config::format_number(std::round(s.centre.y * 10) / 10) + ")";
    const auto known = markers.find(s.id);
    if (known == markers.end())
      throw BadInput(o.plane_image + ": " + where + " is not in " + o.aruco_file);
    if (std::find(seen.begin(), seen.end(), s.id) != seen.end())
      throw BadInput(o.plane_image + ": " + where + " is seen twice");
    seen.push_back(s.id);
    pairs.pixels.push_back(s.centre);
    pairs.table.push_back(known->second);
  }
  std::vector<std::string> missing;
  for (const auto& [id, xy] : markers)
    if (std::find(seen.begin(), seen.end(), id) == seen.end())
      missing.push_back(std::to_string(id));
  if (seen.size() < 4)
    throw BadInput(o.plane_image + ": found " + std::to_string(seen.size()) + " of the " +
                   std::to_string(markers.size()) + " markers in " + o.aruco_file + " (missing " +
                   format_list(missing) + "); the plane needs at least 4");
  if (!missing.empty())
    std::printf("markers not found in %s: %s\n", o.plane_image.c_str(),
                format_list(missing).c_str());
  return pairs;
}

int run(const CalibrateOptions& o) {
  try {
    const bool fit_intrinsics = !o.checkerboard.empty();
    const bool fit_plane = !o.points_file.empty() || !o.aruco_file.empty();
    if (!fit_intrinsics && !o.images.empty())
      throw BadInput("images are given (" + o.images.front() + ", ...) but no --checkerboard");
    if (!fit_intrinsics && o.intrinsics_file.empty())
      throw BadInput("give --checkerboard COLSxROWS with images, or --intrinsics CAM.yaml");
    if (!fit_intrinsics && !fit_plane)
      throw BadInput("nothing to fit: give --points FILE or --aruco FILE with --plane-image IMG");

    vision::Calibration calibration;
    if (fit_intrinsics) {
      const cv::Size board = parse_board(o.checkerboard);
      if (o.images.empty())
        throw BadInput("--checkerboard needs images: files, folders or a video");
      const std::vector<LabelledImage> images = read_images(o.images, o.every);
      std::vector<cv::Mat> greys;
      for (const LabelledImage& im : images) greys.push_back(im.grey);
      vision::CheckerboardResult r;
      try {
        r = vision::calibrate_checkerboard(greys, board, o.square_m);
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string(e.what()) + " (images from " + format_list(o.images) + ")");
      }
      const vision::Intrinsics& in = r.intrinsics;
      std::printf("intrinsics: board %s found in %d of %zu images, rms %.3f px\n",
                  o.checkerboard.c_str(), r.views_used, images.size(), r.rms_px);
      for (int i : r.rejected) std::printf("  not found in %s\n", images[i].label.c_str());
      std::printf("  fx %.2f fy %.2f cx %.2f cy %.2f, k1 %.5f k2 %.5f p1 %.5f p2 %.5f k3 %.5f\n",
                  in.fx, in.fy, in.cx, in.cy, in.distortion[0], in.distortion[1], in.distortion[2],
                  in.distortion[3], in.distortion[4]);
      calibration.intrinsics = in;
      calibration.reprojection_rms_px = r.rms_px;
    } else {
      const vision::Calibration start = vision::load_calibration(o.intrinsics_file);
      calibration.intrinsics = start.intrinsics;
      calibration.reprojection_rms_px = start.reprojection_rms_px;
    }

    if (fit_plane) {
      const std::string source = o.points_file.empty() ? o.aruco_file : o.points_file;
      const PointPairs pairs = o.points_file.empty() ? find_markers(o, calibration.intrinsics)
                                                     : read_points(o.points_file);
      // Fitted at the points' own height, then (if the file names another) moved to the plane
      // the ball's centre moves in.
      const double points_z = pairs.z_m.value_or(o.plane_z_m);
      vision::Calibration plane;
      try {
        plane = vision::fit_plane(calibration.intrinsics, pairs.pixels, pairs.table, points_z);
      } catch (const std::invalid_argument& e) {
        throw BadInput(source + ": " + e.what());
      }
      plane.reprojection_rms_px = calibration.reprojection_rms_px;
      calibration = plane.with_plane_z(o.plane_z_m);
      std::printf("plane: %zu points at z = %s m from %s, rms %.2f mm\n", pairs.pixels.size(),
                  config::format_number(points_z).c_str(), source.c_str(),
                  calibration.plane_rms_m * 1e3);
      if (points_z != o.plane_z_m)
        std::printf("  moved to the plane z = %s m\n", config::format_number(o.plane_z_m).c_str());
    } else {
      calibration.plane_z_m = o.plane_z_m;
      std::printf(
          "plane: not fitted, the homography is the identity; fit it later with\n"
          "  foos vision calibrate --intrinsics %s --points FILE (or --aruco FILE --plane-image "
          "IMG) --out %s\n",
          o.out.c_str(), o.out.c_str());
    }
    vision::save_calibration(calibration, o.out);
    std::printf("wrote %s\n", o.out.c_str());
    return kExitOk;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "foos vision calibrate: %s\n", e.what());
    return kExitBadInput;
  } catch (const BadInput& e) {
    std::fprintf(stderr, "foos vision calibrate: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "foos vision calibrate: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foos vision calibrate: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Command add_vision_calibrate_command(CLI::App& vision) {
  // Shared with the callback, which runs after parsing, when this function has returned.
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* app = vision.add_subcommand(
      "calibrate",
      "Calibrate a camera: intrinsics from checkerboard images, the ball's plane from point "
      "pairs or ArUco markers; writes a calibration file (see vision/README.md)");
  app->add_option("images", options->images,
                  "Checkerboard images: image files, folders of them, or a video file");
  CLI::Option* board =
      app->add_option("--checkerboard", options->checkerboard,
                      "Fit the intrinsics to a checkerboard of COLSxROWS inner corners (9x6)");
  CLI::Option* square =
      app->add_option("--square-m", options->square_m, "The side of one square, in metres")
          ->check(CLI::PositiveNumber);
  board->needs(square);
  square->needs(board);
  app->add_option("--every", options->every, "Take every Nth frame of a video (default 10)")
      ->check(CLI::PositiveNumber);
  CLI::Option* points = app->add_option(
      "--points", options->points_file,
      "Fit the plane to pixel/table point pairs: points: [{pixel: [u, v], table: [x, y]}, ...]");
  CLI::Option* aruco = app->add_option(
      "--aruco", options->aruco_file,
      "Fit the plane to ArUco markers (DICT_4X4_50) at known places: markers: [{id: N, table: "
      "[x, y]}, ...]");
  CLI::Option* plane_image = app->add_option("--plane-image", options->plane_image,
                                             "The image in which the --aruco markers are found");
  points->excludes(aruco);
  aruco->needs(plane_image);
  plane_image->needs(aruco);
  app->add_option("--intrinsics", options->intrinsics_file,
                  "Take the intrinsics from this calibration file (fit only the plane)")
      ->excludes(board);
  app->add_option("--plane-z-m", options->plane_z_m,
                  "Height of the plane the ball's centre moves in, in metres (default 0.0175)");
  app->add_option("--out", options->out, "The calibration file to write")->required();
  return {app, [options] { return run(*options); }};
}

}  // namespace foos::cli
