#!/usr/bin/env python3
"""Fails when the wheel build (-p replan-py --features python, what maturin runs) and the CLI
build (-p replan) resolve a shared dependency with different features.

cargo unifies features within one build only; a shared crate with other features is compiled
again, and so is everything above it (for syn: every derive macro, so nearly the whole release
tree). The generated crates/workspace-hack (cargo hakari generate, checked by scripts/ci.sh)
keeps the two equal; this names the crates that differ when that breaks.
"""
import subprocess
import sys


def features(*pkg_args):
    out = subprocess.check_output(
        ["cargo", "tree", "--locked", "--prefix", "none", "-e", "normal,build",
         "-f", "{p} [{f}]", *pkg_args],
        text=True,
    )
    seen = {}
    for line in out.splitlines():
        line = line.replace(" (*)", "").replace(" (proc-macro)", "").strip()
        if not line:
            continue
        name, version = line.split()[:2]
        seen.setdefault(f"{name} {version}", set()).add(line)
    return seen


cli = features("-p", "replan")
wheel = features("-p", "replan-py", "--features", "python")
shared = sorted(set(cli) & set(wheel))
differ = [k for k in shared if cli[k] != wheel[k]]
for k in differ:
    print(f"  {k}: CLI {sorted(cli[k])} vs wheel {sorted(wheel[k])}", file=sys.stderr)
if differ:
    print(f"check_features: {len(differ)} shared dependencies differ in features between the CLI "
          "and the wheel build; run `cargo hakari generate` (crates/workspace-hack)", file=sys.stderr)
    sys.exit(1)
print(f"check_features: {len(shared)} shared dependencies, equal features")
