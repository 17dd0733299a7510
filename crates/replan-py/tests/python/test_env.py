"""The Gymnasium environment: the checker, make, spaces, determinism, episode info, render."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import replan

KW = dict(map=16, global_planner="dijkstra", local_planner="dwa", preset="original", rng="chacha")


def test_check_env_passes_on_the_registered_env_with_render():
    env = gym.make(replan.ENV_ID, render_mode="rgb_array", **KW)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # Gymnasium warns about anything it finds doubtful; none is expected.
    assert [str(w.message) for w in caught] == []


def test_make_builds_the_papers_spaces():
    env = gym.make(replan.ENV_ID, **KW)
    assert env.observation_space.shape == (62,) and env.observation_space.dtype == np.float32
    assert env.action_space == gym.spaces.Discrete(2)
    obs, info = env.reset(seed=0)
    assert obs.shape == (62,) and obs.dtype == np.float32
    assert info == {"episode_seed": 0}
    assert isinstance(env.unwrapped, replan.ReplanEnv)
    assert replan.OBS_LAYOUT.startswith("goal[0..2] scan[2..42]")


def run(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            break
    return out


def same(a, b):
    assert len(a) == len(b)
    assert np.array_equal(a[0], b[0])
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]


def test_same_seed_and_actions_give_identical_observations_and_rewards():
    actions = np.random.default_rng(1).integers(0, 2, size=800)
    a = run(gym.make(replan.ENV_ID, **KW), 11, actions)
    b = run(gym.make(replan.ENV_ID, **KW), 11, actions)
    same(a, b)
    c = run(gym.make(replan.ENV_ID, **KW), 12, actions)
    assert not np.array_equal(a[0], c[0])
    # reset() after a seed continues that seed's sequence reproducibly
    e, f = gym.make(replan.ENV_ID, **KW), gym.make(replan.ENV_ID, **KW)
    e.reset(seed=3)
    f.reset(seed=3)
    assert np.array_equal(e.reset()[0], f.reset()[0])


def test_episode_end_info_and_gymnasium_truncation():
    env = gym.make(replan.ENV_ID, **KW)
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        steps = 0
        while True:
            obs, r, term, trunc, info = env.step(0)
            steps += 1
            if term or trunc:
                break
            assert info == {}
        assert not (term and trunc)
        assert info["episode_seed"] == seed
        assert info["outcome"] in ("success", "collision", "timeout")
        assert trunc == (info["outcome"] == "timeout")
        assert info["nr"] == 0 and info["failed_plans"] == 0
        assert 0.0 <= info["spl"] <= 1.0 and 0.0 <= info["sgt"] <= 1.0
        assert info["control_steps"] == steps + 1  # the reset's control step counts
        assert r == (info["sgt"] if info["outcome"] == "success" else 0.0)
        if trunc:
            assert info["original_truncated"] and info["control_steps"] >= 500
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(0)


def test_render_returns_the_episode_figure():
    env = gym.make(replan.ENV_ID, render_mode="rgb_array", **KW)
    env.reset(seed=2)
    first = env.render()
    for _ in range(30):  # a replan lasts 10 control steps: the episode may end before 30
        _, _, term, trunc, _ = env.step(1)
        if term or trunc:
            break
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape == first.shape and img.shape[0] >= 500
    assert not np.array_equal(img, first)  # the trajectory and the replans are drawn
    plain = gym.make(replan.ENV_ID, **KW)
    plain.reset(seed=2)
    assert plain.render() is None


def test_maps_by_pillar_count_and_by_ros_yaml(empty_ros_map):
    nine = replan.ReplanEnv(map=9)
    assert nine.map_label == "9"
    yaml = replan.ReplanEnv(map=str(empty_ros_map))
    assert yaml.map_label == "open_floor"
    obs, _ = yaml.reset(seed=0)
    assert obs.shape == (62,)
    path_like = replan.ReplanEnv(map=empty_ros_map)
    assert np.array_equal(path_like.reset(seed=0)[0], obs)


def test_unseeded_first_reset_draws_a_seed():
    env = replan.ReplanEnv()
    obs, info = env.reset()
    assert obs.shape == (62,) and isinstance(info["episode_seed"], int)
