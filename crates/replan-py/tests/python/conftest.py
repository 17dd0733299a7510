"""Shared helpers of the replan package tests (run by .ci/run after building the wheel)."""

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[4]


def replan_binary() -> Path:
    """The `replan` CLI: $REPLAN_BIN, else the repository's release or debug build."""
    env = os.environ.get("REPLAN_BIN")
    candidates = [Path(env)] if env else []
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    candidates += [target / "release" / "replan", target / "debug" / "replan"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    found = shutil.which("replan")
    if found:
        return Path(found)
    pytest.fail(
        "the replan CLI was not found: build it (cargo build --release -p replan) or set REPLAN_BIN",
        pytrace=False,
    )


@pytest.fixture
def empty_ros_map(tmp_path: Path) -> Path:
    """A 25 m x 25 m free ROS map (YAML + PGM at 0.1 m per cell)."""
    w = h = 250
    pgm = tmp_path / "open_floor.pgm"
    pgm.write_bytes(b"P5\n%d %d\n255\n" % (w, h) + bytes([254]) * (w * h))
    yaml = tmp_path / "open_floor.yaml"
    yaml.write_text(
        "image: open_floor.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return yaml
