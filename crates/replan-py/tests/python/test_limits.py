"""Arguments past the stated limits (docs/limits.md) raise ValueError naming the argument and
the limit before anything is allocated or spawned; maps and seeds follow the CLI's rules."""

import itertools

import pytest

import replan


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(num_envs=10**6, map=16), r"^num_envs: 1000000: expected at most 1024$"),
        (dict(num_envs=1025), r"^num_envs: 1025: expected at most 1024$"),
        (dict(num_envs=2, threads=10**6), r"^threads: 1000000: expected at most 1024$"),
        (dict(num_envs=2**70), r"^num_envs: "),
    ],
)
def test_vector_env_limits(kwargs, message):
    with pytest.raises(ValueError, match=message):
        replan.VectorEnv(**kwargs)


def test_vector_env_below_the_limits_builds():
    # more threads than envs or cores is allowed below the cap
    vec = replan.VectorEnv(2, threads=5)
    assert vec.threads == 5
    vec.close()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(map=[16, 16]), r"^map: 16 listed twice$"),
        (dict(map=[16, 9, "16"]), r"^map: 16 listed twice$"),
        (dict(map=(9, 9)), r"^map: 9 listed twice$"),
        (dict(seeds=[3, 3]), r"^seeds: seed 3 listed twice$"),
        (dict(seeds=[0, 1, 2, 1]), r"^seeds: seed 1 listed twice$"),
        (dict(seeds=itertools.count()), r"^seeds: more than 1000000 seeds: expected at most 1000000$"),
        (dict(seeds=[0], threads=10**6), r"^threads: 1000000: expected at most 1024$"),
        (dict(map=[16] * 10**6), r"^map: "),
    ],
)
def test_evaluate_applies_the_clis_rules(kwargs, message):
    with pytest.raises(ValueError, match=message) as e:
        replan.evaluate("no-replan", **kwargs)
    assert "\n" not in str(e.value)


def test_distinct_maps_and_seeds_each_count_once():
    out = replan.evaluate("no-replan", map=[16, 9], seeds=[3, 4])
    assert len(out.episodes) == 4
    assert sorted((r["map"], r["seed"]) for r in out.episodes) == [
        ("16", 3),
        ("16", 4),
        ("9", 3),
        ("9", 4),
    ]
