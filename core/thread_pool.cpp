#include "core/thread_pool.hpp"

#include <algorithm>
#include <ctime>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace lct {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

ThreadPool::ThreadPool(int workers, int max_queued) {
  if (workers < 0) throw std::logic_error("ThreadPool: expected workers >= 0, got " + std::to_string(workers));
  if (max_queued < 0)
    throw std::logic_error("ThreadPool: expected max_queued >= 0, got " + std::to_string(max_queued));
  max_queued_ = static_cast<std::size_t>(max_queued);
  queue_.resize(std::max<std::size_t>(max_queued_, 8));
  threads_.reserve(static_cast<std::size_t>(workers));
  try {
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { worker_loop(); });
  } catch (const std::system_error& e) {
    // Joinable threads must not be destroyed: stop the ones started.
    const std::size_t started = threads_.size();
    stop_and_join();
    throw std::runtime_error("ThreadPool: cannot start " + std::to_string(workers) + " threads (started " +
                             std::to_string(started) + "): " + e.code().message());
  }
}

ThreadPool::~ThreadPool() { stop_and_join(); }

void ThreadPool::stop_and_join() {
  std::unique_lock<std::mutex> lock(mutex_);
  stopping_ = true;
  if (threads_.empty()) {
    while (queued_ > 0) run_front(lock);
  }
  lock.unlock();
  has_task_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

int ThreadPool::workers() const { return static_cast<int>(threads_.size()); }

void ThreadPool::submit(std::function<void()> task) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (max_queued_ > 0) {
    if (threads_.empty()) {
      while (queued_ >= max_queued_) run_front(lock);
    } else {
      has_room_.wait(lock, [this] { return queued_ < max_queued_; });
    }
  }
  if (queued_ == queue_.size()) grow_queue();
  queue_[(head_ + queued_) % queue_.size()] = std::move(task);
  ++queued_;
  ++unfinished_;
  lock.unlock();
  has_task_.notify_one();
}

void ThreadPool::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (queued_ > 0) run_front(lock);
  all_done_.wait(lock, [this] { return unfinished_ == 0; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void ThreadPool::rethrow_if_failed() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void ThreadPool::run_front(std::unique_lock<std::mutex>& lock) {
  std::function<void()> task = std::move(queue_[head_]);
  queue_[head_] = nullptr;
  head_ = (head_ + 1) % queue_.size();
  --queued_;
  lock.unlock();
  has_room_.notify_one();
  std::exception_ptr error;
  try {
    task();
  } catch (...) {
    error = std::current_exception();
  }
  task = nullptr;
  lock.lock();
  if (error && !error_) error_ = error;
  if (--unfinished_ == 0) all_done_.notify_all();
}

void ThreadPool::grow_queue() {
  std::vector<std::function<void()>> bigger(queue_.size() * 2);
  for (std::size_t i = 0; i < queued_; ++i) bigger[i] = std::move(queue_[(head_ + i) % queue_.size()]);
  queue_ = std::move(bigger);
  head_ = 0;
}

void ThreadPool::worker_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    has_task_.wait(lock, [this] { return stopping_ || queued_ > 0; });
    if (queued_ == 0) return;
    run_front(lock);
  }
}

}  // namespace lct
