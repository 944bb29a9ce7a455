// The frame reader (scenarios/frame_io.hpp): PNG only, the header checked
// before decoding, each refusal naming the file and what was expected; the
// decoded pixels compared with what cv::imwrite wrote.
#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/frame_io.hpp"

namespace {
/// An empty folder of this test under the build's test scratch space.
std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(LCTRACK_TEST_TMP) / "frame_io" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}
}  // namespace

namespace lct {
namespace {
namespace fs = std::filesystem;

std::string colour_error(const fs::path& file, cv::Size expected) {
  try {
    read_colour_frame(file, expected);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string depth_error(const fs::path& file, cv::Size expected) {
  try {
    read_depth_frame(file, expected, "the test's");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

cv::Mat gradient(int type, int width = 40, int height = 20) {
  cv::Mat m(height, width, type);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < m.channels(); ++c) {
        const int v = (x * 7 + y * 13 + c * 50) % 256;
        if (m.depth() == CV_8U) m.ptr<std::uint8_t>(y)[x * m.channels() + c] = static_cast<std::uint8_t>(v);
        else m.ptr<std::uint16_t>(y)[x * m.channels() + c] = static_cast<std::uint16_t>(v * 256);
      }
  return m;
}

TEST_CASE("frame reader: colour, grey and 16-bit PNGs decode to the pixels written", "[frames]") {
  const fs::path dir = scratch("frame_io_ok");
  const cv::Mat bgr = gradient(CV_8UC3), grey = gradient(CV_8UC1), wide = gradient(CV_16UC3);
  cv::imwrite((dir / "bgr.png").string(), bgr);
  cv::imwrite((dir / "grey.png").string(), grey);
  cv::imwrite((dir / "wide.png").string(), wide);
  CHECK(cv::norm(read_colour_frame(dir / "bgr.png", {40, 20}), bgr, cv::NORM_INF) == 0.0);
  cv::Mat grey_bgr;
  cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
  CHECK(cv::norm(read_colour_frame(dir / "grey.png", cv::Size()), grey_bgr, cv::NORM_INF) == 0.0);
  // 16-bit v * 256 scaled by 1/256 is v again.
  CHECK(cv::norm(read_colour_frame(dir / "wide.png", {40, 20}), bgr, cv::NORM_INF) == 0.0);

  const cv::Mat wide_grey = gradient(CV_16UC1);
  cv::imwrite((dir / "wide_grey.png").string(), wide_grey);
  cv::Mat grey8;
  wide_grey.convertTo(grey8, CV_8U, 1.0 / 256.0);
  cv::cvtColor(grey8, grey_bgr, cv::COLOR_GRAY2BGR);
  CHECK(cv::norm(read_colour_frame(dir / "wide_grey.png", {40, 20}), grey_bgr, cv::NORM_INF) == 0.0);

  const cv::Mat depth = gradient(CV_16UC1);
  cv::imwrite((dir / "depth.png").string(), depth);
  CHECK(cv::norm(read_depth_frame(dir / "depth.png", {40, 20}, "the test's"), depth, cv::NORM_INF) == 0.0);
}

TEST_CASE("frame reader: what is no PNG, or claims another size, is refused before decoding", "[frames]") {
  const fs::path dir = scratch("frame_io_bad");
  cv::imwrite((dir / "ok.png").string(), gradient(CV_8UC3));
  const std::vector<std::uint8_t> ok = file_bytes(dir / "ok.png");
  REQUIRE(ok.size() > 33);

  // Another format behind the name: OpenCV would decode it by its signature.
  cv::imwrite((dir / "frame.bmp").string(), gradient(CV_8UC3));
  fs::rename(dir / "frame.bmp", dir / "bmp.png");
  CHECK(colour_error(dir / "bmp.png", {40, 20}) ==
        (dir / "bmp.png").string() + ": unreadable image: no PNG signature (" +
            std::to_string(fs::file_size(dir / "bmp.png")) + " bytes) (expected an 8-bit PNG)");

  write_bytes(dir / "short.png", {ok.begin(), ok.begin() + 20});
  CHECK(colour_error(dir / "short.png", {40, 20}) ==
        (dir / "short.png").string() + ": unreadable image: truncated PNG header (20 bytes) (expected an 8-bit PNG)");

  std::vector<std::uint8_t> not_ihdr = ok;
  not_ihdr[12] = 'X';
  write_bytes(dir / "not_ihdr.png", not_ihdr);
  CHECK_THAT(colour_error(dir / "not_ihdr.png", {40, 20}),
             Catch::Contains("not_ihdr.png: unreadable image: the PNG does not start with its 13-byte IHDR chunk"));

  // Width 30000 (then height 0) in the IHDR; the CRC is not even looked at.
  std::vector<std::uint8_t> huge = ok;
  const std::uint8_t wide[8] = {0, 0, 0x75, 0x30, 0, 0, 0, 20};
  std::copy(wide, wide + 8, huge.begin() + 16);
  write_bytes(dir / "huge.png", huge);
  CHECK_THAT(colour_error(dir / "huge.png", cv::Size()),
             Catch::Contains("huge.png: unreadable image: its header claims 30000x20 pixels (1..4096 per side at most)"));
  CHECK_THAT(depth_error(dir / "huge.png", {40, 20}),
             Catch::Contains("huge.png: unreadable depth image: its header claims 30000x20 pixels"));
  huge[18] = 0;  // width 40
  huge[19] = 40;
  huge[23] = 0;   // height 0
  write_bytes(dir / "flat.png", huge);
  CHECK_THAT(colour_error(dir / "flat.png", cv::Size()), Catch::Contains("flat.png: unreadable image: its header claims 40x0 pixels"));

  // A valid header, a corrupt body: the decoder's refusal.
  std::vector<std::uint8_t> body = ok;
  body.resize(40);
  write_bytes(dir / "body.png", body);
  CHECK(colour_error(dir / "body.png", {40, 20}) == (dir / "body.png").string() + ": unreadable image (expected an 8-bit PNG)");

  CHECK(colour_error(dir / "ok.png", {40, 21}) ==
        (dir / "ok.png").string() + ": image size 40x20 differs from the calibration's 40x21");
  CHECK(colour_error(dir / "ok.png", cv::Size()).empty());
  cv::imwrite((dir / "small.png").string(), gradient(CV_8UC3, 40, limits::kMinImageSide - 1));
  CHECK(colour_error(dir / "small.png", cv::Size()) ==
        (dir / "small.png").string() + ": 40x15 pixels (expected at least 16 per side)");

  cv::imwrite((dir / "rgba.png").string(), gradient(CV_8UC4));
  CHECK_THAT(colour_error(dir / "rgba.png", {40, 20}), Catch::Contains("got 4 channels (an alpha channel"));
  CHECK(depth_error(dir / "ok.png", {40, 20}) ==
        (dir / "ok.png").string() + ": expected a 16-bit single-channel depth PNG, got 3 channel(s) of 8 bits");
  CHECK(depth_error(dir / "ok.png", {40, 21}) ==
        (dir / "ok.png").string() + ": depth image size 40x20 differs from the calibration's 40x21 (the test's)");

  // What is no regular file is not read: /dev/zero would never end.
  fs::create_symlink("/dev/zero", dir / "zero.png");
  CHECK(colour_error(dir / "zero.png", {40, 20}) == (dir / "zero.png").string() + ": not a regular file (expected a PNG file)");

  // A file bigger than any frame is not read into memory (a sparse file).
  const fs::path big = dir / "big.png";
  write_bytes(big, ok);
  fs::resize_file(big, static_cast<std::uintmax_t>(limits::kMaxImageFileBytes) + 1);
  CHECK(colour_error(big, {40, 20}) == big.string() + ": " + std::to_string(limits::kMaxImageFileBytes + 1) +
                                           " bytes, more than any frame (expected a PNG of 256 MiB at most)");
  CHECK(colour_error(dir / "missing.png", {40, 20}) ==
        (dir / "missing.png").string() + ": cannot open the file for reading (expected a readable file)");
}

}  // namespace
}  // namespace lct
