// SPDX-License-Identifier: MIT
// The SDK's thread pool: workers spin briefly between jobs (the products of one training
// step come microseconds apart), then sleep on a condition variable.
#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace xplore::nn {
namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// how long a worker spins for the next job before it sleeps: longer than the serial gaps
// between the products of one training step, far shorter than a step between two
// training phases (waking a sleeping worker costs tens of microseconds in a VM)
constexpr auto kSpin = std::chrono::microseconds(300);

// set while this thread runs a part: a job started from inside a part runs inline, as
// the pool's threads are all taken by the outer job
thread_local bool t_in_part = false;

struct InPart {
  InPart() { t_in_part = true; }
  ~InPart() { t_in_part = false; }
};

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard lock(wake_mutex_);
      stop_.store(true, std::memory_order_relaxed);
      bump(0);
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }

  void run(int threads, int parts, PartFn fn, void* context) {
    std::lock_guard job_lock(job_mutex_);
    const int participants = std::min({threads, parts, kMaxThreads});
    while (static_cast<int>(workers_.size()) < participants - 1) {
      // the new worker starts from the generation before this job's, so however late it
      // starts, it sees this job as new
      const int index = static_cast<int>(workers_.size()) + 1;
      const std::uint64_t seen = generation_.load(std::memory_order_relaxed);
      workers_.emplace_back([this, index, seen] { work(index, seen); });
    }
    fn_ = fn;
    context_ = context;
    parts_ = parts;
    error_ = nullptr;
    next_.store(0, std::memory_order_relaxed);
    pending_.store(participants - 1, std::memory_order_relaxed);
    {
      std::lock_guard lock(wake_mutex_);
      bump(participants);
    }
    wake_.notify_all();

    take_parts(0);
    while (pending_.load(std::memory_order_acquire) != 0) cpu_relax();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Publishes a new job: the sequence number moves on, and the low byte says how many
  // threads take part. One word, so a worker that sits a job out reads nothing else
  // of it (the caller does not wait for such workers before the next job).
  void bump(int participants) {
    const std::uint64_t sequence = (generation_.load(std::memory_order_relaxed) >> 8) + 1;
    generation_.store(sequence << 8 | static_cast<std::uint64_t>(participants), std::memory_order_release);
  }

  void take_parts(int worker) {
    for (int part; (part = next_.fetch_add(1, std::memory_order_relaxed)) < parts_;) {
      try {
        const InPart in_part;
        fn_(context_, part, worker);
      } catch (...) {
        std::lock_guard lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
      }
    }
  }

  void work(int index, std::uint64_t seen) {
    for (;;) {
      std::uint64_t now;
      const auto spin_until = std::chrono::steady_clock::now() + kSpin;
      int spins = 0;
      while ((now = generation_.load(std::memory_order_acquire)) == seen) {
        cpu_relax();
        if (++spins % 64 != 0 || std::chrono::steady_clock::now() < spin_until) continue;
        std::unique_lock lock(wake_mutex_);
        wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      }
      seen = now;
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < static_cast<int>(now & 0xff)) {
        take_parts(index);
        pending_.fetch_sub(1, std::memory_order_release);
      }
    }
  }

  std::mutex job_mutex_;  // one job at a time
  std::vector<std::thread> workers_;

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::atomic<std::uint64_t> generation_{0};  // sequence << 8 | participants
  std::atomic<bool> stop_{false};

  // the current job, written before generation_ moves on
  PartFn fn_ = nullptr;
  void* context_ = nullptr;
  int parts_ = 0;
  std::atomic<int> next_{0}, pending_{0};
  std::mutex error_mutex_;
  std::exception_ptr error_;
};

}  // namespace

void parallel_for(int threads, int parts, PartFn run, void* context) {
  if (parts <= 0) return;
  if (threads <= 1 || parts == 1 || t_in_part) {
    for (int p = 0; p < parts; ++p) run(context, p, 0);
    return;
  }
  static Pool pool;
  pool.run(threads, parts, run, context);
}

}  // namespace xplore::nn
