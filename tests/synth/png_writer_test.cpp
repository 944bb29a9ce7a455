#include "synth/png_writer.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

using namespace lct::synth;
namespace fs = std::filesystem;

TEST_CASE("the writer pool writes every image exactly and leaves no temporary files", "[png]") {
  const fs::path dir = fs::path(LCTRACK_TEST_TMP) / "png_writer_pool";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<cv::Mat> images;
  {
    PngWriterPool pool(2, 3);
    for (int i = 0; i < 12; ++i) {
      cv::Mat img(37, 53, CV_8UC3);
      cv::randu(img, 0, 256);
      images.push_back(img);
      pool.submit(dir / (std::to_string(i) + ".png"), img);
    }
    pool.finish();
    CHECK(pool.busy_seconds() > 0.0);
  }
  for (int i = 0; i < 12; ++i) {
    const cv::Mat back = cv::imread((dir / (std::to_string(i) + ".png")).string(), cv::IMREAD_UNCHANGED);
    REQUIRE_FALSE(back.empty());
    CHECK(cv::norm(back, images[static_cast<std::size_t>(i)], cv::NORM_INF) == 0.0);
  }
  int tmp_files = 0;
  for (const auto& e : fs::directory_iterator(dir)) tmp_files += e.path().filename().string().find(".tmp") != std::string::npos;
  CHECK(tmp_files == 0);
}

TEST_CASE("a failed write surfaces as an exception naming the file", "[png]") {
  PngWriterPool pool(1, 2);
  pool.submit(fs::path(LCTRACK_TEST_TMP) / "no_such_dir" / "x.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)));
  try {
    pool.finish();
    FAIL("expected an exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("no_such_dir") != std::string::npos);
  }
}

TEST_CASE("the default encoding is OpenCV's default PNG, byte for byte, and huffman-only decodes to the same pixels", "[png]") {
  const fs::path dir = fs::path(LCTRACK_TEST_TMP) / "png_writer_encodings";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Colour and 16-bit depth images half noise, half flat (runs, which the
  // default's Z_RLE codes and Huffman-only does not: other bytes), and a
  // label image with long runs.
  cv::Mat colour(48, 64, CV_8UC3, cv::Scalar(40, 80, 120)), depth(48, 64, CV_16UC1, cv::Scalar(5000));
  cv::randu(colour(cv::Rect(0, 0, 32, 48)), 0, 256);
  cv::randu(depth(cv::Rect(0, 0, 32, 48)), 0, 65536);
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 5, 30, 20)).setTo(3);
  const std::vector<cv::Mat> images = {colour, mask, depth};
  {
    PngWriterPool pool(2, 4);
    for (std::size_t i = 0; i < images.size(); ++i) {
      pool.submit(dir / ("default" + std::to_string(i) + ".png"), images[i]);
      pool.submit(dir / ("huffman" + std::to_string(i) + ".png"), images[i], PngEncoding::kHuffmanOnly);
    }
    pool.finish();
  }
  const auto read_bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (std::size_t i = 0; i < images.size(); ++i) {
    std::vector<unsigned char> expected;
    REQUIRE(cv::imencode(".png", images[i], expected));  // what synth wrote before the option
    const std::vector<unsigned char> written = read_bytes(dir / ("default" + std::to_string(i) + ".png"));
    CHECK(written == expected);
    const std::vector<unsigned char> huffman = read_bytes(dir / ("huffman" + std::to_string(i) + ".png"));
    CHECK(huffman != expected);  // another deflate stream ...
    const cv::Mat back = cv::imread((dir / ("huffman" + std::to_string(i) + ".png")).string(), cv::IMREAD_UNCHANGED);
    REQUIRE(back.type() == images[i].type());
    REQUIRE(back.size() == images[i].size());
    CHECK(cv::norm(back, images[i], cv::NORM_INF) == 0.0);  // ... of the same pixels
  }
}
