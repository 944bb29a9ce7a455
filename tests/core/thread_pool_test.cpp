#include "core/thread_pool.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace lct;

namespace {

std::atomic<long> g_allocations{0};

/// Holds the tasks that call wait() until open() (or 10 s, so that a broken
/// pool fails a test instead of hanging it).
class Gate {
 public:
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    ++waiting_;
    changed_.notify_all();
    changed_.wait_for(lock, std::chrono::seconds(10), [this] { return open_; });
  }
  void open() {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }
  /// Blocks until n callers are inside wait().
  void await_waiting(int n) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return waiting_ >= n; });
  }
  bool is_open() {
    std::lock_guard<std::mutex> lock(mutex_);
    return open_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int waiting_ = 0;
  bool open_ = false;
};

}  // namespace

// Every form of the global new and delete is replaced, so that all of them
// agree on malloc/free: replacing only some lets a nothrow new (Catch's test
// registry uses one) be freed by this delete, a mismatch that ASan reports.
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

TEST_CASE("thread pool: every task runs exactly once", "[thread_pool]") {
  for (int workers : {0, 1, 3}) {
    ThreadPool pool(workers);
    CHECK(pool.workers() == workers);
    std::vector<std::atomic<int>> runs(500);
    for (int round = 0; round < 3; ++round) {
      for (std::size_t i = 0; i < runs.size(); ++i) pool.submit([&runs, i] { runs[i].fetch_add(1); });
      pool.wait();
      int wrong = 0;
      for (const auto& r : runs) wrong += r.load() != round + 1;
      CHECK(wrong == 0);
    }
  }
}

TEST_CASE("thread pool: with 0 workers, wait() runs the tasks on the caller, in order", "[thread_pool]") {
  ThreadPool pool(0);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<int> order;
  int elsewhere = 0;
  for (int i = 0; i < 20; ++i) {
    pool.submit([&, i] {
      order.push_back(i);
      elsewhere += std::this_thread::get_id() != caller;
    });
  }
  CHECK(order.empty());
  pool.wait();
  REQUIRE(order.size() == 20);
  for (int i = 0; i < 20; ++i) CHECK(order[static_cast<std::size_t>(i)] == i);
  CHECK(elsewhere == 0);
}

TEST_CASE("thread pool: the caller of wait() helps run queued tasks", "[thread_pool]") {
  ThreadPool pool(1);
  Gate gate;
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> on_caller{0}, after_open{0};
  pool.submit([&] { gate.wait(); });
  gate.await_waiting(1);  // the only worker is busy until the gate opens
  // The worker is held until the last of these opens the gate: only the caller can run them.
  for (int i = 0; i < 5; ++i) {
    pool.submit([&, i] {
      after_open += gate.is_open();
      on_caller += std::this_thread::get_id() == caller;
      if (i == 4) gate.open();
    });
  }
  pool.wait();
  CHECK(on_caller.load() == 5);
  CHECK(after_open.load() == 0);
}

TEST_CASE("thread pool: a task's exception is rethrown once by wait(), the others still run", "[thread_pool]") {
  for (int workers : {0, 2}) {
    ThreadPool pool(workers);
    std::atomic<int> ran{0};
    for (int i = 0; i < 10; ++i) {
      pool.submit([&ran, i] {
        ++ran;
        if (i == 3 || i == 7) throw std::runtime_error("task " + std::to_string(i));
      });
    }
    std::string what;
    try {
      pool.wait();
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    CHECK((what == "task 3" || what == "task 7"));
    if (workers == 0) CHECK(what == "task 3");
    CHECK(ran.load() == 10);
    CHECK_NOTHROW(pool.wait());
    pool.submit([&ran] { ++ran; });
    CHECK_NOTHROW(pool.wait());
    CHECK(ran.load() == 11);
  }
}

TEST_CASE("thread pool: rethrow_if_failed reports a finished task's exception without waiting", "[thread_pool]") {
  ThreadPool pool(1);
  pool.submit([] { throw std::logic_error("broken"); });
  Gate gate;
  pool.submit([&] { gate.wait(); });
  gate.await_waiting(1);  // the failing task has finished, the worker is held
  CHECK_THROWS_WITH(pool.rethrow_if_failed(), "broken");
  CHECK_NOTHROW(pool.rethrow_if_failed());
  gate.open();
  CHECK_NOTHROW(pool.wait());
}

TEST_CASE("thread pool: max_queued bounds the tasks waiting to start", "[thread_pool]") {
  ThreadPool pool(1, 2);
  Gate gate;
  std::atomic<int> submitted{0}, done{0};
  pool.submit([&] { gate.wait(); });
  gate.await_waiting(1);
  std::thread producer([&] {
    for (int i = 0; i < 6; ++i) {
      pool.submit([&] { ++done; });
      ++submitted;
    }
  });
  for (int i = 0; i < 1000 && submitted.load() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK(submitted.load() == 2);  // two wait to start, the third submit() blocks
  CHECK(done.load() == 0);
  gate.open();
  producer.join();
  pool.wait();
  CHECK(submitted.load() == 6);
  CHECK(done.load() == 6);
}

TEST_CASE("thread pool: with 0 workers a full queue makes submit() run the oldest task", "[thread_pool]") {
  ThreadPool pool(0, 3);
  std::vector<int> order;
  for (int i = 0; i < 5; ++i) pool.submit([&order, i] { order.push_back(i); });
  CHECK(order == std::vector<int>{0, 1});
  pool.wait();
  CHECK(order == std::vector<int>{0, 1, 2, 3, 4});
}

TEST_CASE("thread pool: the destructor finishes every submitted task", "[thread_pool]") {
  for (int workers : {0, 1, 4}) {
    std::atomic<int> done{0};
    {
      ThreadPool pool(workers);
      for (int i = 0; i < 50; ++i) {
        pool.submit([&done] {
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          ++done;
        });
      }
    }
    CHECK(done.load() == 50);
  }
}

TEST_CASE("thread pool: submitting small tasks does not allocate once the queue has grown", "[thread_pool]") {
  ThreadPool pool(2);
  std::atomic<int> sum{0};
  const auto round = [&] {
    for (int i = 0; i < 64; ++i) pool.submit([&sum, i] { sum += i; });
    pool.wait();
  };
  // Grow the queue to its working size: all 64 tasks queued while both workers are held.
  Gate gate;
  for (int w = 0; w < 2; ++w) pool.submit([&gate] { gate.wait(); });
  gate.await_waiting(2);
  for (int i = 0; i < 64; ++i) pool.submit([&sum, i] { sum += i; });
  gate.open();
  pool.wait();
  const long before = g_allocations.load();
  for (int r = 0; r < 20; ++r) round();
  const long allocations = g_allocations.load() - before;
  CHECK(allocations == 0);
  CHECK(sum.load() == 21 * (63 * 64 / 2));
}
