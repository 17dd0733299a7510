"""Tables of docs/results.md's "Paper scenarios (--rng numpy)" section (see results-numpy.sh).

Counts the paper's Table I rule values our --rng numpy run prints exactly (SR, CR, SGT, SPL: 60
values; NR: 12 more), and builds the long-run table (CR over 1000 episodes, ChaCha vs NumPy seeds,
Wilson 95 % intervals) from the runs' episodes.csv files.
"""
import csv
import math
import os
import re
import sys

out = sys.argv[1]
METRICS = ["SR", "CR", "SGT", "SPL", "NR"]


def parse_compare(path):
    """{(map, strategy): {metric: (ours_text, paper_text)}} from `replan compare` Markdown."""
    rows = {}
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 8 or not cells[0].isdigit():
            continue
        vals = {}
        for name, cell in zip(METRICS, cells[3:8]):
            m = re.match(r"(\S+) \[[^]]*\] / (\S+)", cell)
            if m:
                vals[name] = (m.group(1), m.group(2))
        rows[(cells[0], cells[2])] = vals
    return rows


def exact(metric, ours, paper):
    if paper in ("--", "-"):
        return None
    o, p = float(ours), float(paper)
    if metric in ("SGT", "SPL"):
        return round(o, 3) == round(p, 3)
    return o == p


def within(metric, ours, paper, tol):
    return abs(float(ours) - float(paper)) <= tol


rules = parse_compare("docs/results/table1-numpy.md")
n60 = sum(1 for v in rules.values() for m in ["SR", "CR", "SGT", "SPL"] if exact(m, *v[m]))
nr = [exact("NR", *v["NR"]) for v in rules.values() if "NR" in v]
nr_ok = sum(1 for x in nr if x)
nr_n = sum(1 for x in nr if x is not None)
sr_cr_3 = sum(1 for v in rules.values() for m in ["SR", "CR"] if within(m, *v[m], 3.0))
key = rules.get(("16", "no-replan"), {})
summary = (
    f"Exact matches with the paper: {n60} of the 60 SR, CR, SGT and SPL values "
    f"(NR: {nr_ok} of {nr_n}); SR and CR within 3 points: {sr_cr_3} of 30. "
    f"16 pillars no-replan prints SR {key.get('SR', ('?',))[0]}, CR {key.get('CR', ('?',))[0]}, "
    f"SGT {key.get('SGT', ('?',))[0]} (paper 27 / 10 / 0.439)."
)
# The same counts with the 16- and 25-pillar stuck-based cells taken at stuck_time=5.
if os.path.exists("docs/results/table1-stuck5-numpy.md"):
    five = parse_compare("docs/results/table1-stuck5-numpy.md")
    paper_setting = dict(rules)
    for m in ("16", "25"):
        if (m, "stuck-based:stuck_time=5") in five:
            paper_setting[(m, "stuck-based")] = five[(m, "stuck-based:stuck_time=5")]
    p60 = sum(1 for v in paper_setting.values() for m in ["SR", "CR", "SGT", "SPL"] if exact(m, *v[m]))
    pnr = sum(1 for v in paper_setting.values() if "NR" in v and exact("NR", *v["NR"]))
    p3 = sum(1 for v in paper_setting.values() for m in ["SR", "CR"] if within(m, *v[m], 3.0))
    summary += (
        f" With the stuck-based cells of 16 and 25 pillars at stuck_time=5 (the setting the paper's"
        f" rows match): {p60} of 60 exact (NR: {pnr} of {nr_n}); SR and CR within 3 points: {p3} of 30."
    )
with open("docs/results/table1-numpy-summary.md", "w") as f:
    f.write(summary + "\n")


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * (c - h), 100 * (c + h))


def cells(path):
    """{(map, strategy): (episodes, collisions, successes)} for seeds 0-99 and all seeds."""
    res = {}
    for r in csv.DictReader(open(path)):
        k = (r["map"], r["strategy"])
        a = res.setdefault(k, [0, 0, 0, 0, 0])
        col = r["collided"] in ("true", "1", "True")
        suc = r["outcome"] == "success"
        a[0] += 1
        a[1] += col
        a[2] += suc
        if int(r["seed"]) < 100:
            a[3] += col
            a[4] += 1
    return res


long_c = os.path.join(out, "long-chacha", "episodes.csv")
long_n = os.path.join(out, "long-numpy", "episodes.csv")
if os.path.exists(long_c) and os.path.exists(long_n):
    c, n = cells(long_c), cells(long_n)
    lines = [
        "| Map | Method | CR 100 ChaCha | CR 100 NumPy | paper | CR 1000 ChaCha [95 %] | CR 1000 NumPy [95 %] | intervals | SR 1000 ChaCha / NumPy |",
        "|:--|:--|--:|--:|--:|--:|--:|:--|--:|",
    ]
    agree = 0
    for k in c:
        if k not in n:
            continue
        (ec, kc, sc, kc100, ec100), (en, kn, sn, kn100, en100) = c[k], n[k]
        lc, hc = wilson(kc, ec)
        ln, hn = wilson(kn, en)
        overlap = lc <= hn and ln <= hc
        agree += overlap
        paper = rules.get(k, {}).get("CR", ("", "?"))[1]
        lines.append(
            f"| {k[0]} | {k[1]} | {100 * kc100 / max(ec100, 1):.0f} | {100 * kn100 / max(en100, 1):.0f} | {paper} | "
            f"{100 * kc / ec:.1f} [{lc:.1f}, {hc:.1f}] | {100 * kn / en:.1f} [{ln:.1f}, {hn:.1f}] | "
            f"{'overlap' if overlap else '**disjoint**'} | {100 * sc / ec:.1f} / {100 * sn / en:.1f} |"
        )
    lines.append("")
    lines.append(f"CR intervals over 1000 episodes overlap in {agree} of {len(lines) - 3} cells.")
    with open("docs/results/long-run.md", "w") as f:
        f.write("\n".join(lines) + "\n")

p = "docs/results.md"
s = open(p).read()
for name in ["table1-numpy", "table1-numpy-summary", "table1-stuck5-numpy", "table1-dqn-numpy", "long-run"]:
    f = f"docs/results/{name}.md"
    if not os.path.exists(f):
        continue
    body = open(f).read().strip()
    s = re.sub(
        rf"(<!-- BEGIN {name} -->\n).*?(\n<!-- END {name} -->)",
        lambda m: m.group(1) + body + m.group(2),
        s,
        flags=re.S,
    )
open(p, "w").write(s)
