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

// The words the caller and the workers share sit in two cache lines, so a job moves as few
// lines between cores as it can (each move costs a few hundred nanoseconds in a VM): the
// job's description and its generation, written by the caller and read by the workers,
// and the claims and check-ins, written by both.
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
      const std::uint64_t seen = job_.generation.load(std::memory_order_relaxed);
      workers_.emplace_back([this, index, seen] { work(index, seen); });
    }
    job_.fn = fn;
    job_.context = context;
    job_.parts = parts;
    error_ = nullptr;
    // participant i takes part i first, then the parts after the participants' first ones
    // one at a time, so uneven parts still share out
    progress_.next.store(participants, std::memory_order_relaxed);
    progress_.pending.store(participants - 1, std::memory_order_relaxed);
    bump(participants);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) {
      // a worker counted as sleeping holds the mutex until it waits: taking it here makes
      // sure the notification finds it waiting
      { std::lock_guard lock(wake_mutex_); }
      wake_.notify_all();
    }

    take_parts(0);
    while (progress_.pending.load(std::memory_order_acquire) != 0) cpu_relax();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Publishes a new job: the sequence number moves on, and the low byte says how many
  // threads take part. One word, so a worker that sits a job out reads nothing else
  // of it (the caller does not wait for such workers before the next job).
  void bump(int participants) {
    const std::uint64_t sequence = (job_.generation.load(std::memory_order_relaxed) >> 8) + 1;
    job_.generation.store(sequence << 8 | static_cast<std::uint64_t>(participants), std::memory_order_seq_cst);
  }

  void take_parts(int worker) {
    for (int part = worker; part < job_.parts; part = progress_.next.fetch_add(1, std::memory_order_relaxed)) {
      try {
        const InPart in_part;
        job_.fn(job_.context, part, worker);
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
      while ((now = job_.generation.load(std::memory_order_acquire)) == seen) {
        cpu_relax();
        if (++spins % 64 != 0 || std::chrono::steady_clock::now() < spin_until) continue;
        // Sleep. The caller reads sleepers_ after it publishes a job and wakes the workers
        // only when some sleep; both sides use sequentially consistent operations, so
        // either it sees this increment or this thread sees its job before waiting.
        std::unique_lock lock(wake_mutex_);
        sleepers_.fetch_add(1, std::memory_order_seq_cst);
        wake_.wait(lock, [&] { return job_.generation.load(std::memory_order_seq_cst) != seen; });
        sleepers_.fetch_sub(1, std::memory_order_relaxed);
      }
      seen = now;
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < static_cast<int>(now & 0xff)) {
        take_parts(index);
        progress_.pending.fetch_sub(1, std::memory_order_release);
      }
    }
  }

  std::mutex job_mutex_;  // one job at a time
  std::vector<std::thread> workers_;

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::atomic<int> sleepers_{0};  // workers waiting on wake_
  std::atomic<bool> stop_{false};

  // the current job: written by the caller before the generation moves on
  struct alignas(64) Job {
    std::atomic<std::uint64_t> generation{0};  // sequence << 8 | participants
    PartFn fn = nullptr;
    void* context = nullptr;
    int parts = 0;
  } job_;
  // the next part to claim after the participants' first ones, and the workers still
  // taking parts
  struct alignas(64) Progress {
    std::atomic<int> next{0}, pending{0};
  } progress_;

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
