#include "eval/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "scenarios/io_util.hpp"

namespace lct::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.45;
constexpr double kLabelFontScale = 0.55;
constexpr double kTitleFontScale = 0.65;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  /// Makes the range non-degenerate: a constant series gets ±1 (or ±|v|/10).
  void widen() {
    if (!valid()) {
      lo = 0.0;
      hi = 1.0;
      return;
    }
    if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
      const double pad = std::abs(hi) > 0 ? std::abs(hi) * 0.1 : 1.0;
      lo -= pad;
      hi += pad;
    }
  }
};

void draw_dashed(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int thickness) {
  const double len = cv::norm(b - a);
  constexpr double kDash = 8.0, kGap = 5.0;
  for (double s = 0.0; s < len; s += kDash + kGap) {
    const double e = std::min(len, s + kDash);
    const cv::Point2d p0 = a + (b - a) * (s / len);
    const cv::Point2d p1 = a + (b - a) * (e / len);
    cv::line(img, p0, p1, c, thickness, cv::LINE_AA);
  }
}

cv::Size text_size(const std::string& s, double scale, int* baseline = nullptr) {
  int base = 0;
  cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (baseline) *baseline = base;
  return sz;
}

}  // namespace

cv::Scalar palette(int i) {
  static const cv::Scalar kColors[] = {
      {180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return kColors[((i % 10) + 10) % 10];
}

std::vector<double> nice_ticks(double lo, double hi, int target_count) {
  if (!(lo < hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
    throw std::invalid_argument("nice_ticks: expected finite lo < hi");
  }
  target_count = std::max(target_count, 1);
  const double raw = (hi - lo) / target_count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string format_tick(double value, double step) {
  int decimals = 0;
  if (step > 0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  decimals = std::clamp(decimals, 0, 6);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

cv::Mat render(const Figure& fig) {
  const int W = std::max(fig.width_px, 200), H = std::max(fig.height_px, 150);
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));

  Range rx, ry;
  for (const Series& s : fig.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        rx.add(s.x[i]);
        ry.add(s.y[i]);
      }
    }
  }
  rx.widen();
  ry.widen();
  // A little headroom in y so lines do not run along the frame.
  const double pad_y = 0.05 * (ry.hi - ry.lo);
  ry.lo -= pad_y;
  ry.hi += pad_y;
  const std::vector<double> xt = nice_ticks(rx.lo, rx.hi, 8);
  const std::vector<double> yt = nice_ticks(ry.lo, ry.hi, 6);
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double y_step = yt.size() > 1 ? yt[1] - yt[0] : 1.0;

  int y_label_w = 0;
  for (double t : yt) y_label_w = std::max(y_label_w, text_size(format_tick(t, y_step), kTickFontScale).width);
  const int left = 30 + y_label_w + 12;
  const int right = 20;
  const int top = fig.title.empty() ? 20 : 44;
  const int bottom = 62;
  const cv::Rect area(left, top, W - left - right, H - top - bottom);

  auto to_px = [&](double x, double y) {
    return cv::Point2d(area.x + (x - rx.lo) / (rx.hi - rx.lo) * area.width,
                       area.y + area.height - (y - ry.lo) / (ry.hi - ry.lo) * area.height);
  };

  const cv::Scalar grid(225, 225, 225), axis(40, 40, 40), text(20, 20, 20);
  for (double t : xt) {
    const cv::Point2d p = to_px(t, ry.lo);
    cv::line(img, {static_cast<int>(std::lround(p.x)), area.y}, {static_cast<int>(std::lround(p.x)), area.br().y}, grid, 1);
    const std::string s = format_tick(t, x_step);
    const cv::Size sz = text_size(s, kTickFontScale);
    cv::line(img, {static_cast<int>(std::lround(p.x)), area.br().y}, {static_cast<int>(std::lround(p.x)), area.br().y + 5}, axis, 1);
    cv::putText(img, s, {static_cast<int>(std::lround(p.x)) - sz.width / 2, area.br().y + 8 + sz.height}, kFont,
                kTickFontScale, text, 1, cv::LINE_AA);
  }
  for (double t : yt) {
    const cv::Point2d p = to_px(rx.lo, t);
    const int py = static_cast<int>(std::lround(p.y));
    if (py < area.y || py > area.br().y) continue;
    cv::line(img, {area.x, py}, {area.br().x, py}, grid, 1);
    cv::line(img, {area.x - 5, py}, {area.x, py}, axis, 1);
    const std::string s = format_tick(t, y_step);
    const cv::Size sz = text_size(s, kTickFontScale);
    cv::putText(img, s, {area.x - 8 - sz.width, py + sz.height / 2}, kFont, kTickFontScale, text, 1, cv::LINE_AA);
  }

  // Series, clipped to the plot area.
  cv::Mat canvas = img(area);
  for (const Series& s : fig.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    bool have_prev = false;
    cv::Point2d prev;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        have_prev = false;
        continue;
      }
      const cv::Point2d p = to_px(s.x[i], s.y[i]) - cv::Point2d(area.x, area.y);
      if (have_prev) {
        if (s.dashed) {
          draw_dashed(canvas, prev, p, s.color_bgr, s.thickness_px);
        } else {
          cv::line(canvas, prev, p, s.color_bgr, s.thickness_px, cv::LINE_AA);
        }
      } else if (n == 1) {
        cv::circle(canvas, p, s.thickness_px + 1, s.color_bgr, cv::FILLED, cv::LINE_AA);
      }
      prev = p;
      have_prev = true;
    }
  }
  cv::rectangle(img, area, axis, 1);

  if (!fig.title.empty()) {
    const cv::Size sz = text_size(fig.title, kTitleFontScale);
    cv::putText(img, fig.title, {area.x + (area.width - sz.width) / 2, 14 + sz.height}, kFont, kTitleFontScale,
                text, 1, cv::LINE_AA);
  }
  if (!fig.x_label.empty()) {
    const cv::Size sz = text_size(fig.x_label, kLabelFontScale);
    cv::putText(img, fig.x_label, {area.x + (area.width - sz.width) / 2, H - 12}, kFont, kLabelFontScale, text, 1,
                cv::LINE_AA);
  }
  if (!fig.y_label.empty()) {
    int base = 0;
    const cv::Size sz = text_size(fig.y_label, kLabelFontScale, &base);
    cv::Mat label(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, fig.y_label, {2, sz.height + 2}, kFont, kLabelFontScale, text, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = 6;
    const int y0 = std::max(0, area.y + (area.height - rotated.rows) / 2);
    if (x0 + rotated.cols <= W && y0 + rotated.rows <= H) rotated.copyTo(img(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
  }

  // Legend, top right inside the plot area.
  std::vector<const Series*> named;
  for (const Series& s : fig.series) {
    if (!s.label.empty()) named.push_back(&s);
  }
  if (!named.empty()) {
    int w = 0;
    for (const Series* s : named) w = std::max(w, text_size(s->label, kTickFontScale).width);
    const int row = 18;
    const cv::Rect box(area.br().x - (w + 48) - 8, area.y + 8, w + 48, row * static_cast<int>(named.size()) + 8);
    cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, box, cv::Scalar(160, 160, 160), 1);
    for (std::size_t i = 0; i < named.size(); ++i) {
      const int y = box.y + 4 + row * static_cast<int>(i) + row / 2;
      const cv::Point2d a(box.x + 6, y), b(box.x + 32, y);
      if (named[i]->dashed) {
        draw_dashed(img, a, b, named[i]->color_bgr, named[i]->thickness_px);
      } else {
        cv::line(img, a, b, named[i]->color_bgr, named[i]->thickness_px, cv::LINE_AA);
      }
      cv::putText(img, named[i]->label, {box.x + 38, y + 5}, kFont, kTickFontScale, text, 1, cv::LINE_AA);
    }
  }
  return img;
}

void write_png(const Figure& figure, const std::string& path) {
  const cv::Mat img = render(figure);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", img, bytes)) throw std::runtime_error("cannot encode plot " + path);
  write_bytes_atomic(path, bytes.data(), bytes.size());
}

}  // namespace lct::plot
