#include "synth/png_writer.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <stdexcept>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/stopwatch.hpp"
#include "scenarios/io_util.hpp"

namespace lct::synth {

PngWriterPool::PngWriterPool(int threads, int max_queued) : pool_(std::max(1, threads), std::max(1, max_queued)) {}

void PngWriterPool::submit(std::filesystem::path path, cv::Mat image, PngEncoding encoding) {
  pool_.rethrow_if_failed();
  pool_.submit([this, path = std::move(path), image = std::move(image), encoding] { write(path, image, encoding); });
}

void PngWriterPool::finish() { pool_.wait(); }

double PngWriterPool::busy_seconds() const { return busy_seconds_.load(); }

void PngWriterPool::write(const std::filesystem::path& path, const cv::Mat& image, PngEncoding encoding) {
  thread_local std::vector<unsigned char> bytes;
  // Only the strategy is set: OpenCV keeps its fast defaults (level 1, SUB
  // filter) unless IMWRITE_PNG_COMPRESSION is given, which would switch
  // libpng to its adaptive filters (2.4x the CPU on a noisy colour image).
  static const std::vector<int> kDefaultParams;
  static const std::vector<int> kHuffmanParams = {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  const std::vector<int>& params = encoding == PngEncoding::kHuffmanOnly ? kHuffmanParams : kDefaultParams;
  const auto t0 = std::chrono::steady_clock::now();
  std::exception_ptr failure;
  try {
    if (!cv::imencode(".png", image, bytes, params)) throw std::runtime_error("cannot encode " + path.string());
    write_bytes_atomic(path, bytes.data(), bytes.size());
  } catch (...) {
    failure = std::current_exception();
  }
  busy_seconds_ += seconds_since(t0);
  if (failure) std::rethrow_exception(failure);
}

}  // namespace lct::synth
