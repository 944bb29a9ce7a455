#include "synth/png_writer.hpp"

#include <chrono>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "scenarios/io_util.hpp"

namespace lct::synth {

PngWriterPool::PngWriterPool(int threads, int max_queued) : max_queued_(std::max(1, max_queued)) {
  const int n = std::max(1, threads);
  threads_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) threads_.emplace_back([this] { worker(); });
}

PngWriterPool::~PngWriterPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  has_work_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void PngWriterPool::rethrow_if_failed() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void PngWriterPool::submit(std::filesystem::path path, cv::Mat image) {
  std::unique_lock<std::mutex> lock(mutex_);
  has_room_.wait(lock, [this] { return static_cast<int>(queue_.size()) < max_queued_ || error_; });
  rethrow_if_failed();
  queue_.push_back({std::move(path), std::move(image)});
  lock.unlock();
  has_work_.notify_one();
}

void PngWriterPool::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return (queue_.empty() && active_ == 0) || error_; });
  rethrow_if_failed();
}

double PngWriterPool::busy_seconds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return busy_seconds_;
}

void PngWriterPool::worker() {
  std::vector<unsigned char> bytes;
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      has_work_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping
      job = std::move(queue_.front());
      queue_.pop_front();
      ++active_;
    }
    has_room_.notify_one();
    const auto t0 = std::chrono::steady_clock::now();
    std::exception_ptr failure;
    try {
      if (!cv::imencode(".png", job.image, bytes)) throw std::runtime_error("cannot encode " + job.path.string());
      write_bytes_atomic(job.path, bytes.data(), bytes.size());
    } catch (...) {
      failure = std::current_exception();
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --active_;
      busy_seconds_ += dt;
      if (failure && !error_) error_ = failure;
    }
    idle_.notify_all();
    has_room_.notify_all();
  }
}

}  // namespace lct::synth
