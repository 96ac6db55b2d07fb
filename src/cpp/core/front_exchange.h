// Two threads sharing one front propagation (a label-correcting continuous Dijkstra): each owns
// part of the mesh and its own queue, mails the other the work that crosses into its part, may
// run at most `lag` ahead of the other's front (so neither wastes work on paths the other would
// have pruned), and stops once both are idle with no mail in flight.
#pragma once
#include <atomic>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <vector>

namespace geodesia {

template <class Work, class News>
class FrontExchange {
 public:
  explicit FrontExchange(double lag) : lag_(lag) {}

  // Hands `work` and `news` to thread `to` (and empties them).
  void post(int to, std::vector<Work>& work, std::vector<News>& news) {
    if (work.empty() && news.empty()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      Box& box = boxes_[to];
      box.work.insert(box.work.end(), work.begin(), work.end());
      box.news.insert(box.news.end(), news.begin(), news.end());
      box.has_mail.store(true, std::memory_order_release);
    }
    changed_.notify_all();
    work.clear();
    news.clear();
  }

  // Thread `me`'s mail, swapped into the (empty) lists; false when there was none.
  bool collect(int me, std::vector<Work>& work, std::vector<News>& news) {
    Box& box = boxes_[me];
    if (!box.has_mail.load(std::memory_order_acquire)) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    work.swap(box.work);
    news.swap(box.news);
    box.has_mail.store(false, std::memory_order_relaxed);
    return !(work.empty() && news.empty());
  }

  // Thread `me` has nothing left to do: waits for mail. True when the sweep is over (both idle
  // and no mail waiting) or aborted; false when mail came.
  bool idle(int me) {
    std::unique_lock<std::mutex> lock(mutex_);
    fronts_[me].key.store(kInf, std::memory_order_relaxed);
    if (boxes_[me].holds_mail()) return false;
    idle_[me] = true;
    if (idle_[1 - me] && !boxes_[1 - me].holds_mail()) finished_ = true;
    changed_.notify_all();
    changed_.wait(lock, [&] { return finished_ || aborted_.load() || boxes_[me].holds_mail(); });
    idle_[me] = false;
    return finished_ || aborted_.load();
  }

  // Thread `me` works at `key` now.
  void publish(int me, double key) { fronts_[me].key.store(key, std::memory_order_relaxed); }
  // Whether `key` is more than `lag` ahead of the other thread's published front.
  bool ahead(int me, double key) const { return key > fronts_[1 - me].key.load(std::memory_order_relaxed) + lag_; }

  void abort() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      aborted_.store(true);
    }
    changed_.notify_all();
  }
  bool aborted() const { return aborted_.load(std::memory_order_relaxed); }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Box {
    std::vector<Work> work;
    std::vector<News> news;
    std::atomic<bool> has_mail{false};  // a hint read without the lock
    bool holds_mail() const { return !work.empty() || !news.empty(); }
  };
  struct alignas(64) Front {  // one cache line each: written often by one thread, read by the other
    std::atomic<double> key{0.0};
  };
  const double lag_;
  std::mutex mutex_;
  std::condition_variable changed_;
  Box boxes_[2];
  Front fronts_[2];
  bool idle_[2] = {false, false};
  bool finished_ = false;
  std::atomic<bool> aborted_{false};
};

}  // namespace geodesia
