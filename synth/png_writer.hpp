#pragma once
/// Parallel PNG encoding with bounded memory: images are queued to a
/// ThreadPool whose workers encode and write them atomically (temporary name,
/// then rename), so a sequence of any length streams through a fixed number
/// of in-flight frames.
#include <atomic>
#include <filesystem>

#include <opencv2/core.hpp>

#include "core/thread_pool.hpp"
#include "synth/png_encoding.hpp"

namespace lct::synth {

class PngWriterPool {
 public:
  /// threads >= 1 encoder threads; at most max_queued images wait at once
  /// (submit blocks beyond that).
  PngWriterPool(int threads, int max_queued);
  PngWriterPool(const PngWriterPool&) = delete;
  PngWriterPool& operator=(const PngWriterPool&) = delete;

  /// Queues an image (the pool keeps a reference to the Mat's data: do not
  /// modify it afterwards). Rethrows an earlier worker error.
  void submit(std::filesystem::path path, cv::Mat image, PngEncoding encoding = PngEncoding::kDefault);

  /// Waits until every queued image is written; rethrows the first error.
  void finish();

  /// Seconds the workers spent encoding and writing, summed over threads.
  double busy_seconds() const;

 private:
  void write(const std::filesystem::path& path, const cv::Mat& image, PngEncoding encoding);

  std::atomic<double> busy_seconds_{0.0};
  ThreadPool pool_;  ///< last member: joined (every queued image written) first
};

}  // namespace lct::synth
