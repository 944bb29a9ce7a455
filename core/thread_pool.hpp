#pragma once
/// A fixed set of worker threads running queued tasks (FIFO).
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lct {

class ThreadPool {
 public:
  explicit ThreadPool(int workers, int max_queued = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int workers() const { return static_cast<int>(threads_.size()); }
  void submit(std::function<void()> task);
  void wait();

 private:
  void loop();
  void run(std::function<void()>& task);
  std::mutex mutex_;
  std::condition_variable wake_, done_, space_;
  std::deque<std::function<void()>> queue_;
  int max_queued_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace lct
