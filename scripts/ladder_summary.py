#!/usr/bin/env python3
"""The ladder tables of docs/findings.md from the folders of `scripts/ladder.sh`.

    python3 scripts/ladder_summary.py RUN_DIR [--steps A,B,C,...]

For every folder (one map and planner pair): each row's SR, CR, SGT and replans per episode,
the paired SR difference with the best rule of the folder (highest SR, then lowest CR, among
the five rules) on common seeds with a 95 % percentile bootstrap interval (2000 resamples of
seeds, fixed seed), the headroom share (SR_x - SR_rule) / (SR_oracle - SR_rule) with the same
resamples, and the strategy's own cost per decision (timings.csv: decide_ms / decisions, wall
time on this host). Prints Markdown on stdout.

With --steps, each folder also gets the paired SR difference of each strategy of the list with
the one before it (a path up the ladder: A -> B, B -> C, ...), with the same resamples and the
episodes won and lost, so a decomposition of one gap into steps adds up on common seeds.
Strategies are separated by semicolons or by commas followed by "lookahead" or "oracle", as
names hold colons and commas may not.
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


def block(folder, steps=None):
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
    if steps:
        missing = [n for n in steps if n not in eps]
        if missing:
            sys.exit(f"ladder_summary: --steps: {folder} has no {', '.join(missing)}")
        lines += ["", "| step | SR % | paired difference, pp [95 %] | episodes won / lost |",
                  "|:--|--:|--:|--:|"]
        for a, b in zip(steps, steps[1:]):
            diff = [100 * (y - x) for x, y in zip(s[a], s[b])]
            boot = [mean([diff[i] for i in d]) for d in draws]
            won = sum(1 for x in diff if x > 0)
            lost = sum(1 for x in diff if x < 0)
            lines.append(f"| {a} -> {b} | {100 * mean(s[a]):.1f} -> {100 * mean(s[b]):.1f} | "
                         f"{mean(diff):+.1f} [{pct(boot, 0.025):+.1f}, {pct(boot, 0.975):+.1f}] | {won} / {lost} |")
    return "\n".join(lines)


def folder_first(eps):
    return next(iter(eps))


def parse_steps(text):
    import re
    parts = re.split(r";|,(?=lookahead|oracle|no-replan|distance-based|stuck-based|time-based|time-with-patience)", text)
    steps = [p.strip() for p in parts if p.strip()]
    if len(steps) < 2:
        sys.exit("ladder_summary: --steps expects at least two strategies")
    return steps


def main():
    args = sys.argv[1:]
    steps = None
    if "--steps" in args:
        i = args.index("--steps")
        if i + 1 >= len(args):
            sys.exit("ladder_summary: --steps expects a list of strategies")
        steps = parse_steps(args[i + 1])
        del args[i:i + 2]
    if len(args) != 1:
        sys.exit("usage: ladder_summary.py RUN_DIR [--steps A,B,C,...]")
    run = Path(args[0])
    folders = sorted(p.parent for p in run.glob("*/episodes.csv"))
    if not folders:
        sys.exit(f"ladder_summary: no */episodes.csv under {run}")
    print("\n\n".join(block(f, steps) for f in folders))


if __name__ == "__main__":
    main()
