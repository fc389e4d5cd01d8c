"""Rollouts per second of the pusher from Python (`reprise_pusher.rollouts`) against the Rust
program (`reprise bench rollout`), on the same batch, with 1 and 2 threads.

The batch is `reprise bench rollout`'s: 64 rollouts of dataset A's skill 1, its mean and 63
perturbations `mu + 0.02 xi` (the core's PRNG, seed 0xBE9C, through `reprise.Rng`). Each thread
count's figure is the best of `--rounds` passes over the whole batch (the machine is shared: the
best pass is the least disturbed one), as the Rust benchmark keeps its best parallel pass. The
rewards are checked to be the same for every thread count.

    python3 clients/python/pusher/bench_pusher.py [--rust target/release/reprise] [--rounds 15]
"""

import argparse
import json
import os
import subprocess
import time

import numpy as np

import reprise
import reprise_pusher as rp


def batch(n=64):
    means, _, _ = rp.library("A")
    rng = reprise.Rng(0xBE9C)
    ws = np.tile(means[0], (n, 1))
    for i in range(1, n):
        ws[i] += 0.02 * rng.normal(rp.WEIGHTS)
    return ws


def python_rate(ws, threads, rounds):
    rp.rollouts(ws[:2], "A", task=1, threads=threads)  # warm-up
    best, rewards = float("inf"), None
    for _ in range(rounds):
        t0 = time.perf_counter()
        r, _, _ = rp.rollouts(ws, "A", task=1, threads=threads)
        best = min(best, time.perf_counter() - t0)
        rewards = r
    return len(ws) / best, rewards


def rust_rate(binary, threads, rounds):
    done = subprocess.run(
        [binary, "bench", "rollout", "--dataset", "A", "--threads", str(threads),
         "--rounds", str(rounds), "--json"],
        capture_output=True, text=True, check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])["rollouts_per_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rust", help="the `reprise` binary (release) to compare with")
    ap.add_argument("--rounds", type=int, default=15)
    args = ap.parse_args()
    ws = batch()
    rows, rewards = [], {}
    for threads in (1, 2):
        py, rewards[threads] = python_rate(ws, threads, args.rounds)
        rust = rust_rate(args.rust, threads, args.rounds) if args.rust else float("nan")
        rows.append((threads, py, rust))
    assert (rewards[1] == rewards[2]).all(), "the rewards depend on the thread count"
    print(f"batch of {len(ws)} rollouts of {rp.TICKS} ticks, best of {args.rounds} passes; "
          f"load average {os.getloadavg()[0]:.2f}")
    print("threads | Python rollouts/s | Rust rollouts/s | Python / Rust")
    for threads, py, rust in rows:
        print(f"{threads:7d} | {py:17.1f} | {rust:15.1f} | {py / rust:13.3f}")


if __name__ == "__main__":
    main()
