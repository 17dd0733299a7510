#!/usr/bin/env python3
"""Cost of driving the environment from Python: keep-only episodes stepped by a Python loop
versus the same episodes stepped in Rust (replan.evaluate with the no-replan strategy on one
thread: the same episodes, control step for control step). A benchmark, not a test; the
target is a ratio of at most 1.25.

    python crates/replan-py/bench/step_bench.py [--episodes 20] [--repeats 5] [--map 16]
"""

import argparse
import statistics
import time

import gymnasium as gym

import replan


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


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

    rust = median_time(lambda: replan.evaluate("no-replan", map=a.map, seeds=seeds, threads=1), a.repeats)
    py_raw = median_time(lambda: python_loop(raw, seeds), a.repeats)
    py_made = median_time(lambda: python_loop(made, seeds), a.repeats)

    us = lambda t: t * 1e6 / steps
    print(f"{a.episodes} keep-only episodes on map {a.map}, {steps} control steps, median of {a.repeats}")
    print(f"  Rust (evaluate no-replan, 1 thread)   {rust * 1e3:8.1f} ms  {us(rust):6.1f} us/step")
    print(f"  Python loop, replan.ReplanEnv         {py_raw * 1e3:8.1f} ms  {us(py_raw):6.1f} us/step  ratio {py_raw / rust:.3f}")
    print(f"  Python loop, gymnasium.make wrappers  {py_made * 1e3:8.1f} ms  {us(py_made):6.1f} us/step  ratio {py_made / rust:.3f}")
    print("  target: ratio <= 1.25")


if __name__ == "__main__":
    main()
