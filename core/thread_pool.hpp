#pragma once
/// The one worker pool of lctrack (the sequence prefetch, the synth PNG
/// writer; made to carry the tracker's per-camera jobs too): std only.
/// A task that throws does not stop the pool: the first exception is kept
/// for wait() (or rethrow_if_failed()); one still unreported when the pool
/// is destroyed is dropped.
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lct {

/// A fixed set of worker threads running queued tasks (FIFO).
class ThreadPool {
 public:
  /// `workers` >= 0 threads. With 0, tasks run on the thread that calls wait().
  /// `max_queued` > 0 bounds the tasks waiting to start: submit() blocks while that many wait (0: unbounded).
  /// With 0 workers a full queue does not block: submit() first runs the oldest task itself.
  /// Throws std::runtime_error with the OS reason when the threads cannot be
  /// started (the ones already started are joined first).
  explicit ThreadPool(int workers, int max_queued = 0);
  ~ThreadPool();                 ///< runs or finishes every submitted task, then joins
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int workers() const;
  /// Queues a task. Does not allocate once the queue has grown to its working size (std::function small-buffer: captures of up to two pointers).
  void submit(std::function<void()> task);
  /// Runs queued tasks on the calling thread too, then blocks until every task submitted so far has finished;
  /// rethrows the first exception a task threw since the last wait() (and forgets it).
  void wait();
  /// Rethrows at once, without waiting, the first exception a task threw since
  /// the last wait() or rethrow_if_failed() (and forgets it); else returns.
  void rethrow_if_failed();

 private:
  void run_front(std::unique_lock<std::mutex>& lock);
  void grow_queue();
  void worker_loop();
  void stop_and_join();

  std::mutex mutex_;
  std::condition_variable has_task_, has_room_, all_done_;
  std::vector<std::function<void()>> queue_;  ///< ring buffer of queued_ tasks from head_
  std::size_t head_ = 0;
  std::size_t queued_ = 0;
  std::size_t max_queued_;     ///< 0: unbounded
  std::size_t unfinished_ = 0; ///< queued or running
  bool stopping_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

/// CPU time of the calling thread, ms (CLOCK_THREAD_CPUTIME_ID: excludes the
/// time the thread waits for a core, so on a loaded machine this is the
/// work, the wall clock is not).
double thread_cpu_ms();

}  // namespace lct
