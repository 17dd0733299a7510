"""replan: the "When to Replan?" (ICRA 2024) navigation POMDP as Gymnasium environments.

The simulator, the planners, the strategies and the evaluation are Rust (the ``replan._core``
extension); this package only subclasses Gymnasium's base classes and forwards to it.

- ``gymnasium.make("replan/Replan-v0", map=16, global_planner="dijkstra", local_planner="dwa",
  preset="original", rng="chacha")``: one environment (registered on import).
- ``replan.VectorEnv(num_envs, **same keywords)``: N environments stepped on Rust threads.
- ``replan.evaluate(...)``: ``replan eval`` from Python, for rule strategies, model files and
  Python policies.

See docs/python.md in the repository for the guide.
"""

from __future__ import annotations

import json
import numbers
import os
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _core

__all__ = [
    "OBS_DIM",
    "OBS_LAYOUT",
    "STRATEGIES",
    "RULE_STRATEGIES",
    "PILLAR_COUNTS",
    "ENV_ID",
    "ReplanEnv",
    "VectorEnv",
    "EvalResult",
    "evaluate",
]

__version__ = _core.__version__
OBS_DIM: int = _core.OBS_DIM
OBS_LAYOUT: str = _core.OBS_LAYOUT
STRATEGIES: list = list(_core.STRATEGIES)
RULE_STRATEGIES: list = list(_core.RULE_STRATEGIES)
PILLAR_COUNTS: list = list(_core.PILLAR_COUNTS)
ENV_ID = "replan/Replan-v0"

MapArg = Union[int, str, "os.PathLike[str]"]


def _obs_space(bound: float) -> spaces.Box:
    return spaces.Box(-bound, bound, shape=(OBS_DIM,), dtype=np.float32)


def _entropy_seed(rng: np.random.Generator) -> int:
    # below 2**32, so that an unseeded first reset works with rng="numpy" too
    return int(rng.integers(2**32))


class ReplanEnv(gym.Env):
    """The replanning POMDP: observation Box(62,) float32 in the original's layout
    (``OBS_LAYOUT``), action Discrete(2) (0 keep the path, 1 replan).

    Keywords left at ``None`` take the library's defaults, as the CLI's flags do: the scenario
    file's map, else 16 pillars; ``dijkstra``, ``dwa``, ``original``, ``chacha``.

    ``reset(seed=s)`` plays episode ``s`` (the episode ``replan eval --seed s`` plays); a later
    ``reset()`` plays the next episode of that seed's sequence. The episode info of the last
    step holds ``outcome``, ``control_steps``, ``nr``, ``sgt``, ``spl`` and more.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        map: Optional[MapArg] = None,
        global_planner: Optional[str] = None,
        local_planner: Optional[str] = None,
        preset: Optional[str] = None,
        rng: Optional[str] = None,
        scenario: Optional[str] = None,
        render_mode: Optional[str] = None,
    ):
        self._core = _core.Env(
            map, global_planner, local_planner, preset, rng, scenario, render_mode
        )
        self.render_mode = render_mode
        self.observation_space = _obs_space(self._core.obs_bound)
        self.action_space = spaces.Discrete(2)
        self.map_label: str = self._core.map_label

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is None and not self._core.seeded:
            super().reset()
            seed = _entropy_seed(self.np_random)
        obs, info = self._core.reset(seed)
        super().reset(seed=seed)
        return obs, info

    def step(self, action):
        return self._core.step(action)

    def render(self):
        return self._core.render()

    def policy_context(self) -> dict:
        """The rule strategies' inputs for the next decision (control steps, stuck time,
        travelled length, distance to the goal)."""
        return self._core.policy_context()


class VectorEnv(gym.vector.VectorEnv):
    """``num_envs`` environments of one map and planner pair, stepped in Rust threads with the
    GIL released; observations come in one (num_envs, 62) array. Autoreset is Gymnasium's
    next-step mode. ``reset(seed=s)`` plays episodes s, s+1, ..., s+num_envs-1."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        map: Optional[MapArg] = None,
        global_planner: Optional[str] = None,
        local_planner: Optional[str] = None,
        preset: Optional[str] = None,
        rng: Optional[str] = None,
        scenario: Optional[str] = None,
        threads: Optional[int] = None,
    ):
        self._core = _core.VecEnv(
            num_envs, map, global_planner, local_planner, preset, rng, scenario, threads
        )
        self.num_envs = self._core.num_envs
        self.render_mode = None
        self.single_observation_space = _obs_space(self._core.obs_bound)
        self.single_action_space = spaces.Discrete(2)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[dict] = None,
    ):
        n = self.num_envs
        if seed is None:
            if self._core.seeded:
                seeds = [None] * n
            else:
                super().reset()
                seeds = [_entropy_seed(self.np_random) for _ in range(n)]
        elif isinstance(seed, (list, tuple)):
            seeds = list(seed)
        elif isinstance(seed, numbers.Integral) and seed >= 0:
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = [seed] * n  # refused by the core with a ValueError naming `seed`
        obs, episode_seeds = self._core.reset(seeds)
        if isinstance(seed, numbers.Integral):
            super().reset(seed=int(seed))
        infos: dict = {}
        for i, s in enumerate(episode_seeds):
            infos = self._add_info(infos, {"episode_seed": s}, i)
        return obs, infos

    def step(self, actions):
        obs, rewards, terminated, truncated, events = self._core.step(actions)
        infos: dict = {}
        for i, info in events:
            infos = self._add_info(infos, info, i)
        return obs, rewards, terminated, truncated, infos

    @property
    def threads(self) -> int:
        """Worker threads stepping the environments."""
        return self._core.threads


@dataclass(frozen=True)
class EvalResult:
    """What ``evaluate`` returns. ``pandas.DataFrame(result.summary)`` and
    ``pandas.DataFrame(result.episodes)`` give the two tables."""

    summary: list
    """One dict per (map, planners, strategy): the keys of ``replan eval --json``'s results
    (sr, sr_lo, sr_hi, cr, ..., sgt, spl, nr_per_episode, each with _lo and _hi)."""
    episodes: list
    """One dict per episode: the columns of episodes.csv."""
    table: str
    """The paper-layout table in Markdown."""

    def __str__(self) -> str:
        return self.table


Policy = Callable[[np.ndarray], int]


def evaluate(
    strategy: Union[str, Sequence[str], None] = None,
    *,
    policy: Union[Policy, Mapping[str, Policy], None] = None,
    model: Optional[str] = None,
    map: Union[MapArg, Sequence[MapArg], None] = None,
    global_planner: Optional[str] = None,
    local_planner: Optional[str] = None,
    preset: Optional[str] = None,
    rng: Optional[str] = None,
    scenario: Optional[str] = None,
    seeds: Optional[Iterable[int]] = None,
    threads: Optional[int] = None,
    policy_name: str = "python",
    progress: Optional[bool] = None,
    allow_unfinished: bool = False,
) -> EvalResult:
    """``replan eval`` from Python: each strategy (names as ``replan eval --strategy`` takes
    them: ``"all"``, rule names, ``"nav2-rate:hz=2"``, ``"bt:tree.xml"``; a DQN ``model`` file
    labelled ``dqn``; and ``policy``, a callable obs -> 0/1 or a dict of them by label) runs
    the episodes of ``seeds`` on every map; the same seeds give the same numbers as the CLI.
    With neither a policy nor a model, ``strategy`` defaults to ``"all"``; ``seeds`` to
    ``range(100)``; the environment keywords left at ``None`` to the CLI's defaults.
    ``progress`` draws an episode counter on stderr (default: when stderr is a terminal).
    A ``model`` whose training did not finish (its checkpoint.json says ``"finished": false``)
    raises ValueError unless ``allow_unfinished=True``, as ``replan eval --allow-unfinished``."""
    summary, episodes, table = _core.evaluate(
        strategy,
        policy=policy,
        model=model,
        map=map,
        global_planner=global_planner,
        local_planner=local_planner,
        preset=preset,
        rng=rng,
        scenario=scenario,
        seeds=seeds,
        threads=threads,
        policy_name=policy_name,
        progress=progress,
        allow_unfinished=allow_unfinished,
    )
    return EvalResult(json.loads(summary), json.loads(episodes), table)


if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="replan:ReplanEnv",
        vector_entry_point="replan:VectorEnv",
    )
