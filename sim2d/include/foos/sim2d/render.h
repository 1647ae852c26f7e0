// Draws a table state top-down with OpenCV (field, goal mouths, rods, figures with the
// projection of their feet, ball, score), to images, PNG files and MP4 videos.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "foos/sim2d/table_state.h"

namespace foos::sim2d {

struct RenderOptions {
  int pixels_per_metre = 800;  // 1.2 m field -> 960 px
  int margin_px = 40;          // around the field, room for the goal pockets and text
  bool show_text = true;       // time and score
};

// Image size for a model and options.
cv::Size render_size(const TableModel& model, const RenderOptions& options = {});
// Draws into `image` (allocated to render_size if empty or of another size), BGR 8-bit.
void render(const TableModel& model, const TableState& state, cv::Mat& image,
            const RenderOptions& options = {});
// Renders and writes a PNG; throws std::runtime_error naming the path when it cannot.
void write_png(const TableModel& model, const TableState& state, const std::string& path,
               const RenderOptions& options = {});

// Writes frames of states to an MP4 (mp4v) at a fixed frame rate.
class VideoRecorder {
 public:
  // Throws std::runtime_error naming the path when the file cannot be opened.
  VideoRecorder(const std::string& path, const TableModel& model, double fps = 50.0,
                const RenderOptions& options = {});
  void add(const TableState& state);
  int frames() const { return frames_; }
  void close();
  ~VideoRecorder();

 private:
  const TableModel& model_;
  RenderOptions options_;
  cv::VideoWriter writer_;
  cv::Mat frame_;
  std::string path_;
  int frames_ = 0;
};

}  // namespace foos::sim2d
