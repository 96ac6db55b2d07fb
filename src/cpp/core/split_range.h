// Splitting a loop over [0, n) between two threads.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>
#if defined(_WIN32)
#include <process.h>
#else
#include <unistd.h>
#endif

namespace geodesia {

// Runs body(begin, end, half) on the two halves of [0, n) (half 0 and 1), the upper one on a
// second thread when n reaches min_parallel and the machine has two cores; else body(0, n, 0).
// The lower half's exception is rethrown first, so an error names the first bad item there.
template <class Body>
void for_halves(std::int64_t n, std::int64_t min_parallel, Body&& body) {
  if (n < min_parallel || std::thread::hardware_concurrency() < 2) {
    body(std::int64_t(0), n, 0);
    return;
  }
  const std::int64_t mid = n / 2;
  std::exception_ptr error[2];
  auto run = [&](int half, std::int64_t begin, std::int64_t end) {
    try {
      body(begin, end, half);
    } catch (...) {
      error[half] = std::current_exception();
    }
  };
  std::thread helper;
  try {
    helper = std::thread(run, 1, mid, n);
  } catch (const std::system_error&) {  // no second thread to be had
    body(std::int64_t(0), n, 0);
    return;
  }
  run(0, 0, mid);
  helper.join();
  for (const std::exception_ptr& e : error)
    if (e) std::rethrow_exception(e);
}

// The same split for a loop run many times over (an iterative solver's per-iteration pass): the
// second thread is started once and woken per call (a wake-up costs about a third of starting a
// thread here, ~20 against ~60 µs). As `for_halves`: body(0, n, 0) alone when the split does not
// pay, and also for a concurrent call, in a process forked from the one that started the thread
// (which has no such thread), or with no thread to be had.
class HelperThread {
 public:
  HelperThread() = default;
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;
  ~HelperThread() {
    if (!shared_ || pid_ != current_pid()) return;  // in a forked child: leave the copy alone
    {
      std::lock_guard<std::mutex> lock(shared_->mutex);
      shared_->stop = true;
    }
    shared_->wake.notify_all();
  }

  template <class Body>
  void for_halves(std::int64_t n, std::int64_t min_parallel, Body&& body) {
    const std::int64_t mid = n / 2;
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (n < min_parallel || std::thread::hardware_concurrency() < 2 || !busy.owns_lock() || !started()) {
      body(std::int64_t(0), n, 0);
      return;
    }
    const std::function<void()> upper = [&] { body(mid, n, 1); };
    Shared& s = *shared_;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.job = &upper;
      s.error = nullptr;
      ++s.posted;
    }
    s.wake.notify_all();
    std::exception_ptr lower_error;
    try {
      body(std::int64_t(0), mid, 0);
    } catch (...) {
      lower_error = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(s.mutex);
    s.wake.wait(lock, [&] { return s.finished == s.posted; });
    if (lower_error) std::rethrow_exception(lower_error);
    if (s.error) std::rethrow_exception(s.error);
  }

 private:
  struct Shared {  // owned by the helper too: it outlives this object until the helper sees stop
    std::mutex mutex;
    std::condition_variable wake;
    const std::function<void()>* job = nullptr;
    std::uint64_t posted = 0, finished = 0;
    std::exception_ptr error;
    bool stop = false;
  };

  static long current_pid() {
#if defined(_WIN32)
    return static_cast<long>(_getpid());
#else
    return static_cast<long>(getpid());
#endif
  }

  // Whether the helper runs in this process (started on first use).
  bool started() {
    if (shared_) return pid_ == current_pid();
    auto shared = std::make_shared<Shared>();
    try {
      std::thread([shared] {
        Shared& s = *shared;
        std::uint64_t seen = 0;
        std::unique_lock<std::mutex> lock(s.mutex);
        for (;;) {
          s.wake.wait(lock, [&] { return s.stop || s.posted != seen; });
          if (s.stop) return;
          seen = s.posted;
          const std::function<void()>* job = s.job;
          lock.unlock();
          std::exception_ptr error;
          try {
            (*job)();
          } catch (...) {
            error = std::current_exception();
          }
          lock.lock();
          s.error = error;
          s.finished = seen;
          s.wake.notify_all();
        }
      }).detach();
    } catch (const std::system_error&) {
      return false;  // no second thread to be had: stay on one
    }
    shared_ = std::move(shared);
    pid_ = current_pid();
    return true;
  }

  std::shared_ptr<Shared> shared_;
  long pid_ = 0;
  std::mutex busy_;
};

}  // namespace geodesia
