#!/usr/bin/env python3
"""Continuous clearance against the grid's collision flag (docs/metrics.md): for each results
folder written by `replan eval --replan-metrics`, the minimum clearance of the episodes the grid
counts as collided and of the others. Usage: scripts/clearance_stats.py DIR..."""
import csv
import statistics
import sys
from pathlib import Path


def main(dirs):
    print("| Folder | Episodes | Grid collisions | Min clearance, collided: median [min, max] (m) | Collision-free with contact (c <= 0) | Min clearance, collision-free: median (m) |")
    print("|---|---|---|---|---|---|")
    for d in map(Path, dirs):
        eps = {(r["map"], r["strategy"], r["seed"]): r for r in csv.DictReader(open(d / "episodes.csv"))}
        rows = list(csv.DictReader(open(d / "replanning.csv")))
        hit, free = [], []
        for r in rows:
            e = eps[(r["map"], r["strategy"], r["seed"])]
            (hit if e["collided"] == "true" else free).append(float(r["min_clearance_m"]))
        contact = sum(1 for c in free if c <= 0.0)
        h = f"{statistics.median(hit):.3f} [{min(hit):.3f}, {max(hit):.3f}]" if hit else "-"
        print(f"| {d.name} | {len(rows)} | {len(hit)} | {h} | {contact} of {len(free)} | {statistics.median(free):.3f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
