#include "eval/plot.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

using namespace lct::plot;

namespace {
int count_color(const cv::Mat& img, const cv::Scalar& c) {
  cv::Mat m;
  cv::inRange(img, c, c, m);
  return cv::countNonZero(m);
}
int count_color_in_columns(const cv::Mat& img, const cv::Scalar& c, int x0, int x1) {
  return count_color(img.colRange(x0, x1), c);
}
}  // namespace

TEST_CASE("nice_ticks uses 1-2-5 steps that cover the range", "[plot]") {
  const auto t = nice_ticks(0.0, 730.0, 8);
  REQUIRE(t.size() >= 5);
  const double step = t[1] - t[0];
  CHECK(step == Approx(100.0));
  CHECK(t.front() >= 0.0);
  CHECK(t.back() <= 730.0);
  for (std::size_t i = 1; i < t.size(); ++i) CHECK(t[i] - t[i - 1] == Approx(step));

  const auto s = nice_ticks(-0.013, 0.021, 8);  // raw step 0.00425 -> 0.005
  CHECK(s[1] - s[0] == Approx(0.005));
  CHECK(s.front() == Approx(-0.01));
  CHECK(nice_ticks(-1.0, 1.0, 4)[2] == 0.0);  // zero is exact, not 1e-17
  CHECK_THROWS_AS(nice_ticks(1.0, 1.0, 5), std::invalid_argument);
  CHECK_THROWS_AS(nice_ticks(0.0, std::numeric_limits<double>::infinity(), 5), std::invalid_argument);
}

TEST_CASE("format_tick shows the decimals the step needs", "[plot]") {
  CHECK(format_tick(100.0, 50.0) == "100");
  CHECK(format_tick(0.25, 0.05) == "0.25");
  CHECK(format_tick(-0.5, 0.5) == "-0.5");
}

TEST_CASE("render draws each series in its colour where its data are", "[plot]") {
  Figure fig;
  fig.title = "test";
  fig.x_label = "frame";
  fig.y_label = "angle [deg]";
  const cv::Scalar red(0, 0, 255), blue(255, 0, 0);
  Series rising{"rising", {0, 10}, {0, 10}, red, 2, false};
  // The second series only exists over the left half of the x range.
  Series flat_left{"flat", {0, 5}, {5, 5}, blue, 2, false};
  fig.series = {rising, flat_left};
  const cv::Mat img = render(fig);
  REQUIRE(img.type() == CV_8UC3);
  REQUIRE(img.cols == fig.width_px);
  CHECK(count_color(img, red) > 100);
  const int w = img.cols;
  // The blue line stays in the left part (plus its legend sample on the right).
  CHECK(count_color_in_columns(img, blue, 0, w / 2) > 50);
  CHECK(count_color_in_columns(img, blue, static_cast<int>(w * 0.6), static_cast<int>(w * 0.8)) == 0);
}

TEST_CASE("render breaks lines at non-finite values and survives degenerate data", "[plot]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const cv::Scalar green(0, 200, 0);
  Figure gap;
  gap.series = {{"", {0, 1, 2, 3}, {0, 0, nan, 0}, green, 2, false}};
  Figure solid;
  solid.series = {{"", {0, 1, 2, 3}, {0, 0, 0, 0}, green, 2, false}};
  const int with_gap = count_color(render(gap), green);
  const int without_gap = count_color(render(solid), green);
  CHECK(with_gap > 0);
  CHECK(with_gap < without_gap);

  Figure empty;
  empty.series = {{"nothing", {}, {}, green, 2, false}};
  CHECK_FALSE(render(empty).empty());
}

TEST_CASE("write_png writes a readable PNG atomically", "[plot]") {
  const std::filesystem::path dir = std::filesystem::path(LCTRACK_TEST_TMP) / "plot_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "p.png").string();
  Figure fig;
  fig.series = {{"a", {0, 1, 2}, {1, 4, 9}, palette(0), 2, true}};
  write_png(fig, path);
  const cv::Mat back = cv::imread(path);
  REQUIRE_FALSE(back.empty());
  CHECK(back.cols == fig.width_px);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);  // no temporary left
  }
  CHECK_THROWS(write_png(fig, (dir / "no_such_dir" / "p.png").string()));
}
