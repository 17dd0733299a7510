#!/usr/bin/env python3
"""Cost of driving the environment from Python: keep-only episodes stepped by a Python loop
(replan.ReplanEnv, and gymnasium.make with its wrappers) versus the same episodes stepped by a
Rust loop over the same environment type (replan._core._keep_only_loop, one thread) and versus
replan.evaluate("no-replan", threads=1) (the runner, plus the summary's bootstrap). Runs are
interleaved, median of --repeats. A benchmark, not a test; the target is a ratio of at most
1.25 against the Rust loop.

    python crates/replan-py/bench/step_bench.py [--episodes 20] [--repeats 5] [--map 16]
"""

import argparse
import statistics
import time

import gymnasium as gym

import replan


def timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def python_loop(env, seeds):
    steps = 0
    for seed in seeds:
        env.reset(seed=seed)
        while True:
            _, _, term, trunc, info = env.step(0)
            if term or trunc:
                steps += info["control_steps"]
                break
    return steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--map", default="16")
    a = ap.parse_args()
    seeds = range(a.episodes)

    ref = replan.evaluate("no-replan", map=a.map, seeds=seeds, threads=1)
    steps = sum(r["control_steps"] for r in ref.episodes)
    raw = replan.ReplanEnv(map=a.map)
    made = gym.make(replan.ENV_ID, map=a.map)
    assert python_loop(raw, seeds) == steps and python_loop(made, seeds) == steps
    assert replan._core._keep_only_loop(list(seeds), a.map)[0] == steps

    runs = {"rust": [], "eval": [], "raw": [], "made": []}
    for _ in range(a.repeats):  # interleaved, so that a burst of load hits every variant
        runs["rust"].append(replan._core._keep_only_loop(list(seeds), a.map)[1])
        runs["eval"].append(timed(lambda: replan.evaluate("no-replan", map=a.map, seeds=seeds, threads=1)))
        runs["raw"].append(timed(lambda: python_loop(raw, seeds)))
        runs["made"].append(timed(lambda: python_loop(made, seeds)))
    med = {k: statistics.median(v) for k, v in runs.items()}
    rust = med["rust"]

    us = lambda t: t * 1e6 / steps
    print(f"{a.episodes} keep-only episodes on map {a.map}, {steps} control steps, median of {a.repeats}")
    rows = [
        ("Rust loop (_keep_only_loop)", "rust"),
        ("Rust runner (evaluate no-replan, 1 thread)", "eval"),
        ("Python loop, replan.ReplanEnv", "raw"),
        ("Python loop, gymnasium.make wrappers", "made"),
    ]
    for label, k in rows:
        print(f"  {label:44s} {med[k] * 1e3:8.1f} ms  {us(med[k]):6.1f} us/step  ratio {med[k] / rust:.3f}")
    print("  target: Python loop / Rust loop <= 1.25")


if __name__ == "__main__":
    main()
