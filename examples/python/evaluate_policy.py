"""Evaluate a Python replanning rule beside the paper's rule strategies, as `replan eval` would.

    pip install pandas   # optional, for the DataFrame view
    python examples/python/evaluate_policy.py
"""
import numpy as np

import replan


def close_obstacle(obs: np.ndarray) -> int:
    """Replan when a scan point is within 2 m (obs[2:42] are 20 (x, y) scan points)."""
    scan = obs[2:42].reshape(20, 2)
    seen = np.any(scan != 0.0, axis=1)  # all-zero points mean "nothing seen"
    near = np.hypot(scan[:, 0], scan[:, 1]) < 2.0
    return int(np.any(seen & near))


result = replan.evaluate("all", policy={"close-obstacle": close_obstacle}, map=16, seeds=range(50))
print(result.table)
try:
    import pandas as pd

    episodes = pd.DataFrame(result.episodes)
    print(episodes.groupby("strategy")[["sgt", "spl", "nr"]].mean())
    print(pd.DataFrame(result.summary)[["strategy", "sr", "sr_lo", "sr_hi", "sgt", "sgt_lo", "sgt_hi"]])
except ImportError:
    print("(pip install pandas for the DataFrame view)")
