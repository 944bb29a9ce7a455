#pragma once
/// Parallel PNG encoding with bounded memory: images are queued to a pool of
/// worker threads that encode and write them atomically (temporary name, then
/// rename), so a sequence of any length streams through a fixed number of
/// in-flight frames.
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace lct::synth {

class PngWriterPool {
 public:
  /// threads >= 1 encoder threads; at most max_queued images wait at once
  /// (submit blocks beyond that).
  PngWriterPool(int threads, int max_queued);
  ~PngWriterPool();
  PngWriterPool(const PngWriterPool&) = delete;
  PngWriterPool& operator=(const PngWriterPool&) = delete;

  /// Queues an image (the pool keeps a reference to the Mat's data: do not
  /// modify it afterwards). Rethrows an earlier worker error.
  void submit(std::filesystem::path path, cv::Mat image);

  /// Waits until every queued image is written; rethrows the first error.
  void finish();

  /// Seconds the workers spent encoding and writing, summed over threads.
  double busy_seconds() const;

 private:
  struct Job {
    std::filesystem::path path;
    cv::Mat image;
  };
  void worker();
  void rethrow_if_failed();

  mutable std::mutex mutex_;
  std::condition_variable has_work_;
  std::condition_variable has_room_;
  std::condition_variable idle_;
  std::deque<Job> queue_;
  std::vector<std::thread> threads_;
  std::exception_ptr error_;
  int max_queued_;
  int active_ = 0;
  bool stopping_ = false;
  double busy_seconds_ = 0.0;
};

}  // namespace lct::synth
