#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The PyTorch peer of tests/bench/nn_bench.cc: the same five network workloads, written
the natural way in PyTorch (nn.Sequential of nn.Linear, autograd, torch.optim.Adam,
torch.no_grad for inference; float32 on the CPU, nothing hand-fused).

    tests/bench/peer/torch_peer.py [--threads N] [--mode warmed|default|tuned] [--json]

HalfCheetah sizes: observation 17, action 6, critic input 23; every network is
23-256-256-1 with ReLU. CEM: per problem a per-dimension Gaussian over pre-squash values
(mean 0, std 1 at the start), `samples` candidates squashed with tanh into [-1, 1] and
scored by Q(s, a), the `elites` best refit mean and std (std floored at 1e-3); the answer is
the best candidate seen in any iteration.

  mlp_train          one Adam step of a 23-256-256-1 MLP on a batch of 256 (MSE on random targets)
  cem_act            CEM for one state: 64 samples, 6 elites, 2 iterations (2 forwards of 64 rows)
  cem_targets        the same CEM for 128 states at once (2 forwards of 8192 rows)
  td3_critic_update  TD3-CEM critic update, batch 128: a' = CEM over target Q1 at s' plus
                     clipped smoothing noise, y from the twin targets, an MSE Adam step per
                     critic, a polyak update of both targets (here every call; the C++
                     learner does it every 2nd call, < 1% of the FLOPs)
  qxplore_iteration  a td3_critic_update of Q on batch B1; r_x = |Q1(s, a) - y| on batch B2
                     (y by the same CEM over Q's targets, no noise); a td3_critic_update of a
                     second learner Qx on B2 with reward r_x

Modes (see README.md); every mode sets the thread count with torch.set_num_threads:
  warmed   one 512x512x512 product before anything is timed, and OMP_WAIT_POLICY=PASSIVE
           at 2 or more threads
  default  neither (OMP_WAIT_POLICY removed from the environment)
  tuned    warmed, plus OPENBLAS_NUM_THREADS = --threads (OpenBLAS otherwise runs a thread
           per core even at torch.set_num_threads(1)) and GLIBC_TUNABLES that keep glibc's
           malloc from unmapping and re-faulting the large buffers every call

Timing: per workload a few warm-up calls, then 5 repeats, each of as many calls as fill
--min-time seconds; the figure is the median over the repeats of wall seconds per call
(time.perf_counter) and, separately, of process CPU seconds per call (time.process_time,
all threads).
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

OBS, ACT = 17, 6
CRITIC = (OBS + ACT, 256, 256, 1)
BATCH_TRAIN = 256
BATCH = 128
SAMPLES, ELITES, ITERATIONS, MIN_STD = 64, 6, 2, 1e-3
GAMMA, TAU, LR = 0.99, 0.005, 1e-3
TARGET_NOISE, TARGET_NOISE_CLIP = 0.2, 0.5
WORKLOADS = ("mlp_train", "cem_act", "cem_targets", "td3_critic_update", "qxplore_iteration")


# ---- FLOP count (matrix products only, as nn_bench.cc counts them) ----------------------
#
# A layer with `fin` inputs, `fout` outputs and `rows` rows costs
#   forward                        2 * rows * fin * fout
#   backward, weight gradient dW   2 * rows * fin * fout
#   backward, input gradient dX    2 * rows * fin * fout, except in the first layer
#                                  (the network's input needs no gradient)
# Bias, activations, loss, Adam, CEM's sampling and sorting and the soft update are not
# counted (their time is).
#
# CEM: nn_bench.cc counts the first layer of a CEM forward as Xplore computes it, the state
# part (17 inputs) once per state and the action part (6 inputs) once per candidate; the
# natural PyTorch code concatenates the state to every candidate and runs all 23 inputs
# per candidate, 6% more products over the whole forward. "gflop" is the workload's count
# (nn_bench's, so GFLOP/s compare directly); "gflop_torch" counts what this program runs.

def layer_flops(rows, fin, fout):
    return 2 * rows * fin * fout


def mlp_flops(rows, sizes=CRITIC, train=False):
    flops = 0
    for layer, (fin, fout) in enumerate(zip(sizes[:-1], sizes[1:])):
        flops += layer_flops(rows, fin, fout)  # forward
        if train:
            flops += layer_flops(rows, fin, fout)  # dW
            if layer > 0:
                flops += layer_flops(rows, fin, fout)  # dX
    return flops


def cem_flops(groups, concatenated=False):
    rows = groups * SAMPLES
    if concatenated:
        return ITERATIONS * mlp_flops(rows)
    first = layer_flops(groups, OBS, CRITIC[1]) + layer_flops(rows, ACT, CRITIC[1])
    return ITERATIONS * (first + mlp_flops(rows, sizes=CRITIC[1:]))


def critic_update_flops(rows=BATCH, concatenated=False):
    # CEM over target Q1, then target Q1 and Q2 at (s', a'), then one training step per critic
    return cem_flops(rows, concatenated) + 2 * mlp_flops(rows) + 2 * mlp_flops(rows, train=True)


def qxplore_flops(rows=BATCH, concatenated=False):
    # Q's update on B1; y on B2 (CEM and both targets) and Q1(s, a) on B2; Qx's update on B2
    return (critic_update_flops(rows, concatenated) + cem_flops(rows, concatenated) + 3 * mlp_flops(rows)
            + critic_update_flops(rows, concatenated))


def workload_flops(concatenated):
    return {
        "mlp_train": mlp_flops(BATCH_TRAIN, train=True),
        "cem_act": cem_flops(1, concatenated),
        "cem_targets": cem_flops(BATCH, concatenated),
        "td3_critic_update": critic_update_flops(concatenated=concatenated),
        "qxplore_iteration": qxplore_flops(concatenated=concatenated),
    }


FLOPS = workload_flops(concatenated=False)
TORCH_FLOPS = workload_flops(concatenated=True)


# glibc malloc settings of the `tuned` mode: blocks up to 32 MiB come from the heap, and the
# heap is not trimmed below 256 MiB, so the buffers of one call are reused by the next
# instead of being mapped, faulted in page by page and unmapped again every time
KEEP_HEAP = "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456"
MODES = ("warmed", "default", "tuned")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=1, help="torch.set_num_threads (default 1)")
    p.add_argument("--mode", choices=MODES, default="warmed",
                   help="warmed: one 512^3 product first, OMP_WAIT_POLICY=PASSIVE at >= 2 threads; "
                        "default: neither; tuned: warmed plus OPENBLAS_NUM_THREADS=--threads and "
                        "glibc malloc keeping its heap (see README.md) (default: warmed)")
    p.add_argument("--workloads", default=",".join(WORKLOADS),
                   help="comma-separated subset of " + ", ".join(WORKLOADS))
    p.add_argument("--min-time", type=float, default=1.0, help="seconds per repeat (default 1)")
    p.add_argument("--repeats", type=int, default=5, help="repeats per workload (default 5)")
    p.add_argument("--warmup", type=int, default=5, help="untimed calls first (default 5)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = p.parse_args()
    args.workloads = [w for w in args.workloads.split(",") if w]
    for w in args.workloads:
        if w not in WORKLOADS:
            p.error(f"unknown workload {w!r}")
    if args.threads < 1:
        p.error("--threads must be at least 1")
    return args


args = parse_args()

# The environment must be set before torch (and with it libgomp and OpenBLAS) is loaded;
# GLIBC_TUNABLES even before the process starts, so the tuned mode runs itself again.
if args.mode == "tuned" and "glibc.malloc.trim_threshold" not in os.environ.get("GLIBC_TUNABLES", ""):
    env = dict(os.environ)
    env["GLIBC_TUNABLES"] = ":".join(t for t in (env.get("GLIBC_TUNABLES"), KEEP_HEAP) if t)
    os.execve(sys.executable, [sys.executable, os.path.abspath(__file__)] + sys.argv[1:], env)
if args.mode == "default":
    os.environ.pop("OMP_WAIT_POLICY", None)
elif args.threads > 1:
    # Without it, the OpenMP threads PyTorch leaves spinning after each parallel region
    # compete for the two cores with OpenBLAS's own threads.
    os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
if args.mode == "tuned":
    # OpenBLAS starts one thread per core whatever torch.set_num_threads says
    os.environ["OPENBLAS_NUM_THREADS"] = str(args.threads)
ENV_SHOWN = ("OMP_WAIT_POLICY", "OPENBLAS_NUM_THREADS", "GLIBC_TUNABLES", "OPENBLAS_CORETYPE")

import copy  # noqa: E402
import ctypes  # noqa: E402

import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402
from torch import nn  # noqa: E402


# ---- the networks and algorithms ----------------------------------------------------------

def critic():
    return nn.Sequential(
        nn.Linear(CRITIC[0], CRITIC[1]), nn.ReLU(),
        nn.Linear(CRITIC[1], CRITIC[2]), nn.ReLU(),
        nn.Linear(CRITIC[2], CRITIC[3]),
    )


@torch.no_grad()
def cem(q, obs):
    """Best action in [-1, 1]^ACT for each row of obs [B, OBS] under q, by CEM."""
    groups = obs.shape[0]
    mean = torch.zeros(groups, ACT)
    std = torch.ones(groups, ACT)
    obs_rep = obs.unsqueeze(1).expand(groups, SAMPLES, OBS)
    rows = torch.arange(groups)
    best = torch.zeros(groups, ACT)
    best_score = torch.full((groups,), -math.inf)
    for it in range(ITERATIONS):
        raw = mean.unsqueeze(1) + std.unsqueeze(1) * torch.randn(groups, SAMPLES, ACT)
        cand = torch.tanh(raw)
        scores = q(torch.cat([obs_rep, cand], dim=2)).squeeze(-1)  # [B, SAMPLES]
        top, idx = scores.topk(ELITES, dim=1)
        better = top[:, 0] > best_score
        best = torch.where(better.unsqueeze(1), cand[rows, idx[:, 0]], best)
        best_score = torch.where(better, top[:, 0], best_score)
        if it + 1 < ITERATIONS:
            elite = raw.gather(1, idx.unsqueeze(-1).expand(groups, ELITES, ACT))
            mean = elite.mean(dim=1)
            std = elite.std(dim=1, unbiased=False).clamp(min=MIN_STD)
    return best


class Td3Cem:
    """TD3's twin critics with CEM in place of the actor (the critic side only)."""

    def __init__(self):
        self.critics = [critic(), critic()]
        self.targets = [copy.deepcopy(q) for q in self.critics]
        self.optims = [torch.optim.Adam(q.parameters(), lr=LR) for q in self.critics]

    @torch.no_grad()
    def target_values(self, next_obs, reward, done, smooth):
        next_act = cem(self.targets[0], next_obs)
        if smooth:
            noise = (torch.randn_like(next_act) * TARGET_NOISE).clamp(-TARGET_NOISE_CLIP, TARGET_NOISE_CLIP)
            next_act = (next_act + noise).clamp(-1.0, 1.0)
        x = torch.cat([next_obs, next_act], dim=1)
        q_next = torch.min(self.targets[0](x), self.targets[1](x))
        return reward + GAMMA * (1.0 - done) * q_next

    def update(self, obs, act, reward, next_obs, done):
        y = self.target_values(next_obs, reward, done, smooth=True)
        x = torch.cat([obs, act], dim=1)
        for q, opt in zip(self.critics, self.optims):
            loss = F.mse_loss(q(x), y)
            opt.zero_grad()
            loss.backward()
            opt.step()
        with torch.no_grad():
            for q, target in zip(self.critics, self.targets):
                for p, tp in zip(q.parameters(), target.parameters()):
                    tp.mul_(1.0 - TAU).add_(p, alpha=TAU)

    @torch.no_grad()
    def abs_td_error(self, obs, act, reward, next_obs, done):
        y = self.target_values(next_obs, reward, done, smooth=False)
        return (self.critics[0](torch.cat([obs, act], dim=1)) - y).abs()


def blas_info():
    """Which BLAS torch's products run on (torch has loaded it: the same library)."""
    try:
        lib = ctypes.CDLL("libblas.so.3")
        lib.openblas_get_corename.restype = ctypes.c_char_p
        return f"OpenBLAS {lib.openblas_get_corename().decode()} kernels, {lib.openblas_get_num_threads()} threads"
    except (OSError, AttributeError):
        return "not OpenBLAS"


def random_batch(rows):
    return (
        torch.randn(rows, OBS),                        # s
        torch.rand(rows, ACT) * 2 - 1,                 # a in [-1, 1]
        torch.randn(rows, 1),                          # r
        torch.randn(rows, OBS),                        # s'
        (torch.rand(rows, 1) < 0.05).float(),          # done
    )


def make_workload(name):
    """The workload as a function of no arguments, on fixed data drawn now."""
    if name == "mlp_train":
        net = critic()
        opt = torch.optim.Adam(net.parameters(), lr=LR)
        x, target = torch.randn(BATCH_TRAIN, CRITIC[0]), torch.randn(BATCH_TRAIN, 1)

        def step():
            loss = F.mse_loss(net(x), target)
            opt.zero_grad()
            loss.backward()
            opt.step()
        return step
    if name == "cem_act":
        q, state = critic(), torch.randn(1, OBS)
        return lambda: cem(q, state)
    if name == "cem_targets":
        q, states = critic(), torch.randn(BATCH, OBS)
        return lambda: cem(q, states)
    if name == "td3_critic_update":
        learner, b1 = Td3Cem(), random_batch(BATCH)
        return lambda: learner.update(*b1)
    if name == "qxplore_iteration":
        q, qx = Td3Cem(), Td3Cem()
        b1, b2 = random_batch(BATCH), random_batch(BATCH)

        def iteration():
            q.update(*b1)
            s, a, _, s2, d = b2
            r_x = q.abs_td_error(*b2)
            qx.update(s, a, r_x, s2, d)
        return iteration
    raise KeyError(name)


def time_workload(fn, warmup, repeats, min_time):
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeats):
        calls = 0
        c0, t0 = time.process_time(), time.perf_counter()
        while True:
            fn()
            calls += 1
            t1 = time.perf_counter()
            if t1 - t0 >= min_time:
                break
        c1 = time.process_time()
        wall.append((t1 - t0) / calls)
        cpu.append((c1 - c0) / calls)
    return statistics.median(wall), statistics.median(cpu)


def main():
    blas = blas_info()
    if blas == "not OpenBLAS":
        print("torch_peer: torch's BLAS is not OpenBLAS (the reference BLAS is some 25 times slower); "
              "apt-get install libopenblas0", file=sys.stderr)
    if os.environ.get("OPENBLAS_CORETYPE"):
        print(f"torch_peer: OPENBLAS_CORETYPE={os.environ['OPENBLAS_CORETYPE']} overrides OpenBLAS's choice "
              "of kernels for this CPU", file=sys.stderr)
    if not args.json:
        print(f"torch {torch.__version__}, {blas};", ", ".join(f"{k}={os.environ.get(k, '(unset)')}" for k in ENV_SHOWN))
        print(f"{'workload':<18} {'threads':>7} {'mode':>7} {'wall ms':>10} {'cpu ms':>10} "
              f"{'GFLOP':>8} {'GFLOP/s':>8}")
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    if args.mode != "default":
        # small products run several times slower until one large product has run in the
        # process (README.md: glibc's malloc maps their buffers afresh until then)
        a = torch.randn(512, 512)
        torch.mm(a, a)
    results = []
    for name in args.workloads:
        fn = make_workload(name)
        wall, cpu = time_workload(fn, args.warmup, args.repeats, args.min_time)
        results.append({"name": name, "threads": args.threads, "mode": args.mode,
                        "s_per_call": wall, "cpu_s_per_call": cpu, "gflop": FLOPS[name] / 1e9,
                        "gflop_torch": TORCH_FLOPS[name] / 1e9,
                        "blas": blas, "env": {k: os.environ.get(k) for k in ENV_SHOWN}})
        if not args.json:
            r = results[-1]
            print(f"{name:<18} {args.threads:>7} {args.mode:>7} {1e3 * wall:>10.3f} {1e3 * cpu:>10.3f} "
                  f"{r['gflop']:>8.4f} {r['gflop'] / wall:>8.1f}", flush=True)
    if args.json:
        print("[\n" + ",\n".join(json.dumps(r) for r in results) + "\n]")


if __name__ == "__main__":
    sys.exit(main())
