#!/usr/bin/env python3
"""Seed-paired comparison of distilled triggers with a reference strategy (docs/imitation.md).

usage: distill_summary.py REFERENCE_DIR STUDENT_DIR... [--reference time-based] [--label NAME]

Each directory is a `replan eval` results folder (episodes.csv). REFERENCE_DIR holds the
reference strategy's episodes (and, optionally, more strategies to print beside it); each
STUDENT_DIR holds one training seed's student as strategy `dqn`, on the same evaluation seeds.
Prints one Markdown row per student (SR, CR, NR/ep, the paired SR difference with its exact
McNemar p) and a summary row: the mean difference over training seeds, how many seeds are
above the reference, the exact two-sided sign test, and the pooled McNemar test over all
(training seed, evaluation seed) pairs. Standard library only.
"""
import argparse
import csv
import math
import os
import sys


def read(folder):
    path = os.path.join(folder, "episodes.csv")
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"distill_summary: {path}: {e}")


def by_strategy(rows):
    out = {}
    for r in rows:
        out.setdefault(r["strategy"], {})[(r["map"], int(r["seed"]))] = r
    return out


def binom_two_sided(k, n):
    """Exact two-sided binomial test of k successes in n at p = 1/2."""
    if n == 0:
        return 1.0
    k = min(k, n - k)
    tail = sum(math.comb(n, i) for i in range(0, k + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def rates(rows):
    n = len(rows)
    sr = 100 * sum(r["outcome"] == "success" for r in rows) / n
    cr = 100 * sum(r["outcome"] == "collision" for r in rows) / n
    nr = sum(int(r["nr"]) for r in rows) / n
    return sr, cr, nr


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference_dir")
    ap.add_argument("students", nargs="+")
    ap.add_argument("--reference", default="time-based")
    ap.add_argument("--label", default="distilled")
    a = ap.parse_args()
    ref_all = by_strategy(read(a.reference_dir))
    if a.reference not in ref_all:
        sys.exit(f"distill_summary: {a.reference_dir}: no strategy {a.reference!r} "
                 f"(has {', '.join(sorted(ref_all))})")
    ref = ref_all[a.reference]
    print("| row | episodes | SR % | CR % | NR/ep | SR diff (pp) | only row / only ref | McNemar p |")
    print("|:--|--:|--:|--:|--:|--:|--:|--:|")
    for name, eps in sorted(ref_all.items()):
        sr, cr, nr = rates(list(eps.values()))
        print(f"| {name} | {len(eps)} | {sr:.1f} | {cr:.1f} | {nr:.1f} | | | |")
    diffs, pooled_b, pooled_c = [], 0, 0
    for folder in a.students:
        st = by_strategy(read(folder)).get("dqn")
        if st is None:
            sys.exit(f"distill_summary: {folder}: no strategy 'dqn'")
        keys = sorted(set(st) & set(ref))
        if len(keys) != len(st):
            sys.exit(f"distill_summary: {folder}: {len(st) - len(keys)} episodes without a "
                     f"reference episode of the same seed")
        b = sum(st[k]["outcome"] == "success" and ref[k]["outcome"] != "success" for k in keys)
        c = sum(st[k]["outcome"] != "success" and ref[k]["outcome"] == "success" for k in keys)
        pooled_b, pooled_c = pooled_b + b, pooled_c + c
        sr, cr, nr = rates([st[k] for k in keys])
        ref_sr = rates([ref[k] for k in keys])[0]
        diffs.append(sr - ref_sr)
        print(f"| {a.label} {os.path.basename(os.path.normpath(folder))} | {len(keys)} | {sr:.1f} "
              f"| {cr:.1f} | {nr:.1f} | {sr - ref_sr:+.1f} | {b} / {c} | {binom_two_sided(b, b + c):.3g} |")
    above = sum(d > 0 for d in diffs)
    below = sum(d < 0 for d in diffs)
    mean = sum(diffs) / len(diffs)
    sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1)) if len(diffs) > 1 else 0
    print()
    print(f"{a.label} vs {a.reference}: mean SR difference {mean:+.2f} pp over {len(diffs)} "
          f"training seeds (sd {sd:.2f}); {above} above, {below} below, "
          f"sign test p = {binom_two_sided(above, above + below):.3g}; pooled McNemar "
          f"{pooled_b} / {pooled_c}, p = {binom_two_sided(pooled_b, pooled_b + pooled_c):.3g}")


if __name__ == "__main__":
    main()
