"""Tables of docs/results.md's "Nav2 triggers" section (see nav2-results.sh).

Reads the sweep runs/nav2-triggers through `replan table` (its table and its paired
differences, computed by the library) and the tuning report runs/nav2-tune-expiring/tune.md,
and splices them between the markers of docs/results.md.
"""
import os
import re
import subprocess
import sys

replan = sys.argv[1]
sweep, tune = "runs/nav2-triggers", "runs/nav2-tune-expiring"
TRIGGERS = ["nav2-rate", "nav2-distance", "nav2-speed", "nav2-path-expiring",
            "nav2-path-invalid", "nav2-consistent"]


def run(*args):
    return subprocess.run([replan, *args], check=True, capture_output=True, text=True).stdout


def paired(a, b):
    """{map: [dSR, dCR, dSGT, dNR per episode]} from `replan table --paired a,b`."""
    out = run("table", sweep, "--paired", f"{a},{b}")
    rows = {}
    for line in out.split("### Paired difference", 1)[1].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 9 and cells[0].isdigit():
            rows[cells[0]] = [cells[3], cells[4], cells[5], cells[8]]
    return rows


table = run("table", sweep).split("Point estimate")[0].strip()
lines = [
    "| Map | Trigger | ΔSR vs time-based [pp] | ΔSGT vs time-based | ΔNR/ep vs time-based | ΔSR vs DQN [pp] | ΔSGT vs DQN | ΔNR/ep vs DQN |",
    "|:--|:--|--:|--:|--:|--:|--:|--:|",
]
vs_t = {s: paired(s, "time-based") for s in TRIGGERS}
vs_d = {s: paired(s, "dqn") for s in TRIGGERS}
for m in ["9", "16", "25"]:
    for s in TRIGGERS:
        t, d = vs_t[s].get(m), vs_d[s].get(m)
        if t and d:
            lines.append(f"| {m} | {s} | {t[0]} | {t[2]} | {t[3]} | {d[0]} | {d[2]} | {d[3]} |")
dqn = paired("dqn", "time-based")
dqn_lines = [
    "| Map | ΔSR [pp] | ΔCR [pp] | ΔSGT | ΔNR/ep |",
    "|:--|--:|--:|--:|--:|",
] + [f"| {m} | {' | '.join(dqn[m])} |" for m in ["9", "16", "25"] if m in dqn]
body = (
    table
    + "\n\nSR, CR: Wilson 95 % intervals; SGT, SPL: bootstrap; NR: replans summed over the 1000 episodes.\n\n"
    + "Paired differences (trigger minus reference over the same 1000 seeds; mean [95 % bootstrap interval]):\n\n"
    + "\n".join(lines)
    + "\n\nThe original's DQN minus time-based, paired over the same 1000 seeds:\n\n"
    + "\n".join(dqn_lines)
)
os.makedirs("docs/results", exist_ok=True)
open("docs/results/nav2-triggers.md", "w").write(body + "\n")
parts = {"nav2-triggers": body}
tune_md = os.path.join(tune, "tune.md")
if os.path.exists(tune_md):
    parts["nav2-tune"] = open(tune_md).read().strip()
    open("docs/results/nav2-tune.md", "w").write(parts["nav2-tune"] + "\n")

p = "docs/results.md"
s = open(p).read()
for name, text in parts.items():
    s, n = re.subn(
        rf"(<!-- BEGIN {name} -->\n).*?(\n<!-- END {name} -->)",
        lambda m: m.group(1) + text + m.group(2),
        s,
        flags=re.S,
    )
    if n != 1:
        sys.exit(f"nav2_tables: marker {name} not found once in {p}")
open(p, "w").write(s)
