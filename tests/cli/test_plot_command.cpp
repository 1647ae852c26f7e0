// `foos plot`: each kind writes a PNG of the stated size holding the series' colours; a missing
// column, a cell that is not a number or a missing file is refused naming what is wrong.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

namespace {

int run(const std::string& args, std::string* output) {
  FILE* p = popen((std::string(FOOS_BIN_DIR) + "/foos plot " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) *output += buf;
  const int status = p ? pclose(p) : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class PlotCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "plot-" + std::to_string(getpid());
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ + "/a.csv") << "steps,mean_return,opponent\n0,0.5,tracking\n100,2,"
                                      "oscillating\n200,4.5,deceptive\n";
    std::ofstream(dir_ + "/b.csv") << "steps,mean_return,opponent\n0,1,tracking\n100,1.5,"
                                      "oscillating\n200,x,deceptive\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // Pixels of the palette's first colour (BGR 178, 114, 0).
  static int first_colour_pixels(const cv::Mat& img) {
    int n = 0;
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c) {
        const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
        n += p[0] == 178 && p[1] == 114 && p[2] == 0;
      }
    return n;
  }
  std::string dir_;
};

TEST_F(PlotCommand, EachKindWritesAPngWithTheSeries) {
  for (const std::string kind : {"lines", "dist", "bars"}) {
    std::string out;
    const std::string png = dir_ + "/" + kind + ".png";
    ASSERT_EQ(run(kind + " " + png + " --series " + dir_ + "/a.csv:curriculum --y mean_return" +
                      " --category opponent --title T",
                  &out),
              0)
        << out;
    const cv::Mat img = cv::imread(png);
    ASSERT_FALSE(img.empty()) << kind;
    EXPECT_EQ(img.cols, 900);
    EXPECT_EQ(img.rows, 540);
    EXPECT_GT(first_colour_pixels(img), 100) << kind;  // the series itself, beyond its legend
  }
}

TEST_F(PlotCommand, RefusesAMissingColumnABadCellAndAMissingFile) {
  std::string out;
  EXPECT_EQ(run("lines " + dir_ + "/x.png --series " + dir_ + "/a.csv --y nope", &out), 2);
  EXPECT_NE(out.find("a.csv: no column \"nope\""), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("lines " + dir_ + "/x.png --series " + dir_ + "/b.csv --y mean_return", &out), 2);
  EXPECT_NE(out.find("data row 3: \"x\" is not a number"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("dist " + dir_ + "/x.png --series " + dir_ + "/none.csv --y mean_return", &out), 2);
  EXPECT_NE(out.find("none.csv: cannot read"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/x.png"));
}

}  // namespace
