#!/usr/bin/env python3
"""The ladder tables of docs/findings.md from the folders of `scripts/ladder.sh`.

    python3 scripts/ladder_summary.py RUN_DIR

For every folder (one map and planner pair): each row's SR, CR, SGT and replans per episode,
the paired SR difference with the best rule of the folder (highest SR, then lowest CR, among
the five rules) on common seeds with a 95 % percentile bootstrap interval (2000 resamples of
seeds, fixed seed), the headroom share (SR_x - SR_rule) / (SR_oracle - SR_rule) with the same
resamples, and the strategy's own cost per decision (timings.csv: decide_ms / decisions, wall
time on this host). Prints Markdown on stdout.
"""

import csv
import random
import sys
from collections import defaultdict
from pathlib import Path

RULES = ["no-replan", "distance-based", "stuck-based", "time-based", "time-with-patience"]
ORACLE = "oracle:continue=time-based"
RESAMPLES = 2000


def load(folder):
    eps = defaultdict(dict)
    for r in csv.DictReader(open(folder / "episodes.csv")):
        eps[r["strategy"]][int(r["seed"])] = r
    cost = defaultdict(lambda: [0.0, 0])
    for r in csv.DictReader(open(folder / "timings.csv")):
        c = cost[r["strategy"]]
        c[0] += float(r.get("decide_ms") or 0.0)
        c[1] += int(r.get("decisions") or 0)
    return eps, cost


def succ(r):
    return 1.0 if r["outcome"] == "success" else 0.0


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def block(folder):
    eps, cost = load(folder)
    names = list(eps)
    rules = [n for n in RULES if n in eps]
    stat = {n: (mean([succ(r) for r in eps[n].values()]),
                mean([1.0 if r["collided"] == "true" else 0.0 for r in eps[n].values()]))
            for n in names}
    best = max(rules, key=lambda n: (stat[n][0], -stat[n][1]))
    seeds = sorted(set.intersection(*(set(eps[n]) for n in names)))
    rng = random.Random(20261224)
    draws = [[rng.randrange(len(seeds)) for _ in seeds] for _ in range(RESAMPLES)]
    s = {n: [succ(eps[n][k]) for k in seeds] for n in names}
    g = list(eps[folder_first(eps)].values())[0]
    title = f"{folder.name}: map {g['map']}, {g['global']} + {g['local']}, {len(seeds)} common seeds, best rule {best}"
    lines = [f"### {title}", "",
             "| strategy | SR % | CR % | SGT | NR/ep | SR - best rule, pp [95 %] | headroom share [95 %] | decision ms |",
             "|:--|--:|--:|--:|--:|--:|--:|--:|"]
    have_oracle = ORACLE in eps
    for n in names:
        rows = [eps[n][k] for k in seeds]
        sr = 100 * mean(s[n])
        cr = 100 * mean([1.0 if r["collided"] == "true" else 0.0 for r in rows])
        sgt = mean([float(r["sgt"]) for r in rows])
        nr = mean([float(r["nr"]) for r in rows])
        diff = [100 * (a - b) for a, b in zip(s[n], s[best])]
        boot = [mean([diff[i] for i in d]) for d in draws]
        d_txt = "-" if n == best else f"{mean(diff):+.1f} [{pct(boot, 0.025):+.1f}, {pct(boot, 0.975):+.1f}]"
        share_txt = "-"
        if have_oracle and n not in (best, ORACLE):
            gap = [a - b for a, b in zip(s[ORACLE], s[best])]
            gain = [a - b for a, b in zip(s[n], s[best])]
            if mean(gap) > 0:
                shares = []
                for d in draws:
                    gp = mean([gap[i] for i in d])
                    if gp > 0:
                        shares.append(mean([gain[i] for i in d]) / gp)
                share_txt = f"{mean(gain) / mean(gap):.2f} [{pct(shares, 0.025):.2f}, {pct(shares, 0.975):.2f}]"
        c = cost[n]
        ms = f"{c[0] / c[1]:.2f}" if c[1] else "-"
        lines.append(f"| {n} | {sr:.1f} | {cr:.1f} | {sgt:.3f} | {nr:.1f} | {d_txt} | {share_txt} | {ms} |")
    return "\n".join(lines)


def folder_first(eps):
    return next(iter(eps))


def main():
    run = Path(sys.argv[1])
    folders = sorted(p.parent for p in run.glob("*/episodes.csv"))
    if not folders:
        sys.exit(f"ladder_summary: no */episodes.csv under {run}")
    print("\n\n".join(block(f) for f in folders))


if __name__ == "__main__":
    main()
