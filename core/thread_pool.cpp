#include "core/thread_pool.hpp"

namespace lct {

ThreadPool::ThreadPool(int workers, int max_queued) : max_queued_(max_queued) {
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { loop(); });
}

ThreadPool::~ThreadPool() {
  try {
    wait();
  } catch (...) {
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ThreadPool::submit(std::function<void()> task) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (max_queued_ > 0) space_.wait(lock, [this] { return static_cast<int>(queue_.size()) < max_queued_; });
    queue_.push_back(std::move(task));
    ++pending_;
  }
  wake_.notify_one();
}

void ThreadPool::run(std::function<void()>& task) {
  std::exception_ptr error;
  try {
    task();
  } catch (...) {
    error = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (error && !error_) error_ = error;
  if (--pending_ == 0) done_.notify_all();
}

void ThreadPool::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!queue_.empty()) {
    std::function<void()> task = std::move(queue_.front());
    queue_.pop_front();
    space_.notify_one();
    lock.unlock();
    run(task);
    lock.lock();
  }
  done_.wait(lock, [this] { return pending_ == 0; });
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void ThreadPool::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;
    std::function<void()> task = std::move(queue_.front());
    queue_.pop_front();
    space_.notify_one();
    lock.unlock();
    run(task);
    lock.lock();
  }
}

}  // namespace lct
