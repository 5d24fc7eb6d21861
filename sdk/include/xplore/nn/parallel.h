// SPDX-License-Identifier: MIT
// The SDK's compute threads, for plugins: run independent pieces of work (the twin
// critics of TD3, say) side by side on the pool that the SDK's networks use.
#pragma once

namespace xplore::nn {

// The job: run(context, part, worker) for every part in [0, parts); worker is in
// [0, threads) and no two parts run at once on the same worker, so per-worker scratch
// needs no lock.
using PartFn = void (*)(void* context, int part, int worker);

// Runs every part on up to `threads` threads (the caller included; a learner passes the
// run's LearnerContext::threads) and returns when all are done. threads <= 1 or parts <= 1
// runs them on the caller, in order, and so does a job started from inside a part: the
// networks a part trains run their products on that part's thread alone. Parts must be
// independent, each writing only its own outputs; then results never depend on which
// thread ran which part. Jobs from several calling threads take turns. An exception from a
// part is rethrown here (the first one; the other parts still run). A warm pool allocates
// nothing per job.
void parallel_for(int threads, int parts, PartFn run, void* context);

// The same for a callable f(part, worker), without a heap allocation.
template <typename F>
void parallel_for(int threads, int parts, F& f) {
  parallel_for(threads, parts, [](void* c, int part, int worker) { (*static_cast<F*>(c))(part, worker); }, &f);
}

// Workers the pool keeps (at most 63); the pool grows to threads - 1 on first use.
constexpr int kMaxThreads = 64;

}  // namespace xplore::nn
