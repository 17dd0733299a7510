#!/usr/bin/env python3
"""The verdict tables of docs/findings.md from a finished `scripts/findings.sh` folder.

    python3 scripts/findings_summary.py RUN_DIR [REPLAN_BINARY]

For every (map, planner pair) block: the DQN row (mean over training seeds, two-stage interval,
seed spread) against the best rule of the block (highest SR, then lowest CR), with the paired
difference DQN - rule within each training seed (`replan table --paired`), its two-stage interval,
the sign test over seeds, the pooled McNemar p, and the smallest SR difference the design could
detect (80 % power, two-sided 5 %: 2.8 standard errors, the standard error read off the interval).
Table III compares the replay variants with each other the same way. Prints Markdown on stdout.
"""

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

RULES = ["no-replan", "distance-based", "stuck-based", "time-based", "time-with-patience"]
# z(0.975) + z(0.8): a true difference this many standard errors away is found 80 % of the time.
MDE_SE = 1.959964 + 0.841621


def table(replan, folder, *args):
    out = subprocess.run([replan, "table", str(folder), *args], check=True, capture_output=True, text=True)
    return out.stdout


def paired(replan, folder, a, b):
    """{(map, global, local): {metric: (mean, lo, hi), 'sr_sign': (wins, losses, p), ...}}"""
    text = table(replan, folder, "--paired", f"{a},{b}", "--format", "csv")
    body = text[text.index("map,global,local,a,b,pairs,metric"):]
    out = {}
    for r in csv.DictReader(io.StringIO(body)):
        if r["pairs"] == "pairs":  # the test rows' own header
            continue
        key = (r["map"], r["global"], r["local"])
        d = out.setdefault(key, {"pairs": int(r["pairs"])})
        if r["metric"] in ("sr_mcnemar", "cr_mcnemar", "sr_sign_seeds", "cr_sign_seeds"):
            d[r["metric"]] = (int(r["mean"]), int(r["lo"]), float(r["hi"]))
        else:
            d[r["metric"]] = (float(r["mean"]), float(r["lo"]), float(r["hi"]))
    return out


def mde(lo, hi):
    return MDE_SE * (hi - lo) / (2 * 1.959964)


def verdict(a, b, lo, hi, mde_pp):
    if lo > 0:
        return f"{a} higher"
    if hi < 0:
        return f"{b} higher"
    return f"no difference detected (could detect {mde_pp:.1f} pp)"


def fmt(m, lo, hi, d=1):
    return f"{m:+.{d}f} [{lo:+.{d}f}, {hi:+.{d}f}]"


def row_sr(r):
    spread = ""
    if r.get("seeds"):
        spread = f" (SD {r['sr_seed_sd']:.1f}, {r['sr_seed_min']:.1f}-{r['sr_seed_max']:.1f})"
    return f"{r['sr']:.1f} [{r['sr_lo']:.1f}, {r['sr_hi']:.1f}]{spread}"


def compare(replan, folder, rows, a, b, header):
    by = {(r["map"], r["global"], r["local"], r["strategy"]): r for r in rows}
    diffs = paired(replan, folder, a, b)
    lines = [header, "",
             f"| Map | Planners | {a} SR | {b} SR | ΔSR [pp] | sign test (seeds A>B/A<B, p) | McNemar p | ΔCR [pp] | ΔSGT | verdict on SR |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for key, d in diffs.items():
        ra, rb = by.get((*key, a)), by.get((*key, b))
        if ra is None or rb is None:
            continue
        s, c, g = d["success"], d["collision"], d["sgt"]
        sign = d.get("sr_sign_seeds")
        sign_txt = f"{sign[0]}/{sign[1]}, p = {sign[2]:.3g}" if sign else "-"
        mc = d["sr_mcnemar"][2]
        lines.append(
            f"| {key[0]} | {key[1]} + {key[2]} | {row_sr(ra)} | {row_sr(rb)} | {fmt(*s)} | {sign_txt} | {mc:.2g} "
            f"| {fmt(*c)} | {fmt(*g, d=3)} | {verdict(a, b, s[1], s[2], mde(s[1], s[2]))} |")
    return "\n".join(lines) + "\n"


def best_rules(rows):
    """{(map, global, local): best rule label} by SR, then lower CR."""
    best = {}
    for r in rows:
        if r["strategy"] not in RULES:
            continue
        key = (r["map"], r["global"], r["local"])
        cur = best.get(key)
        if cur is None or (r["sr"], -r["cr"]) > (cur["sr"], -cur["cr"]):
            best[key] = r
    return {k: v["strategy"] for k, v in best.items()}


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: findings_summary.py RUN_DIR [REPLAN_BINARY]")
    run = Path(sys.argv[1])
    replan = sys.argv[2] if len(sys.argv) > 2 else "target/release/replan"
    out = []
    for t in ["table1", "table2", "table3"]:
        folder = run / t
        if not folder.is_dir():
            out.append(f"({t}: {folder} missing, not run yet)\n")
            continue
        try:
            rows = json.loads(table(replan, folder, "--format", "json"))
        except subprocess.CalledProcessError as e:
            out.append(f"({t}: no table yet: {e.stderr.strip()})\n")
            continue
        if t == "table3":
            for a, b in [("dqn-per-q", "dqn-per-td"), ("dqn-per-q", "dqn-no-per"), ("dqn-per-td", "dqn-no-per"),
                         ("dqn-per-q", "time-based")]:
                out.append(compare(replan, folder, rows, a, b, f"#### {t}: {a} − {b}"))
            continue
        # One comparison per distinct best rule (each block keeps its own best).
        best = best_rules(rows)
        for rule in sorted(set(best.values())):
            blocks = [k for k, v in best.items() if v == rule]
            text = compare(replan, folder, rows, "dqn", rule,
                           f"#### {t}: dqn − {rule} (the best rule by SR of: "
                           + ", ".join(f"{k[0]} {k[1]}+{k[2]}" for k in blocks) + ")")
            keep = [ln for ln in text.splitlines()
                    if not ln.startswith("| ") or ln.startswith("| Map") or any(
                        ln.startswith(f"| {k[0]} | {k[1]} + {k[2]} |") for k in blocks)]
            out.append("\n".join(keep) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
