#!/usr/bin/env python3
"""Fail if a workspace crate depends on a crate that is not below it in docs/design.md §2's DAG."""
import json
import subprocess
import sys

LAYER = {
    "nav-world": 0,
    "nav-agents": 1, "nav-global": 1, "nav-local": 1,
    "replan-pomdp": 2,
    "replan-strategies": 3,
    "replan-dqn": 3, "replan-eval": 4,
    "replan-run": 5,
    "replan": 6,
    # the Python bindings sit beside the binary: they may use every library, nothing uses them
    "replan-py": 6,
}
meta = json.loads(subprocess.check_output(
    ["cargo", "metadata", "--format-version", "1", "--no-deps", "--locked"]))
bad = []
for pkg in meta["packages"]:
    name = pkg["name"]
    if name not in LAYER:
        bad.append(f"{name}: not in the layer table of scripts/check_deps.py")
        continue
    for dep in pkg["dependencies"]:
        d = dep["name"]
        if d in LAYER and dep.get("kind") != "dev" and LAYER[d] >= LAYER[name]:
            bad.append(f"{name} -> {d}: dependencies must point down (layers {LAYER[name]} -> {LAYER[d]})")
for b in bad:
    print("check_deps:", b, file=sys.stderr)
if bad:
    sys.exit(1)
print(f"check_deps: {len(meta['packages'])} crates, all dependencies point down")
