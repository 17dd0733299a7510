"""The vectorised env: one NumPy batch, next-step autoreset, equal to N single envs."""

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import replan


def test_vector_env_equals_n_single_envs_stepped_alike():
    n = 3
    vec = replan.VectorEnv(n, map=16, threads=2)
    ref = SyncVectorEnv(
        [lambda: gym.make(replan.ENV_ID, map=16) for _ in range(n)],
        autoreset_mode=AutoresetMode.NEXT_STEP,
    )
    assert isinstance(vec, gym.vector.VectorEnv)
    assert vec.single_observation_space == ref.single_observation_space
    assert vec.action_space == ref.action_space
    o1, i1 = vec.reset(seed=40)
    o2, i2 = ref.reset(seed=40)
    assert o1.shape == (n, 62) and o1.dtype == np.float32
    assert np.array_equal(o1, o2) and data_equivalence(i1, i2)
    rng = np.random.default_rng(0)
    ends = 0
    for t in range(900):
        # mostly keep, sometimes replan: episodes end at different steps
        actions = (rng.random(n) < 0.15).astype(np.int64)
        a = vec.step(actions)
        b = ref.step(actions)
        assert np.array_equal(a[0], b[0]), t
        assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2]) and np.array_equal(a[3], b[3])
        assert data_equivalence(a[4], b[4]), (t, a[4], b[4])
        ends += int(np.sum(a[2] | a[3]))
        if ends >= n + 2:
            break
    assert ends >= n + 2, ends


def test_make_vec_through_the_vector_entry_point():
    env = gym.make_vec(replan.ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", map=9)
    obs, info = env.reset(seed=[5, 9])
    assert obs.shape == (2, 62)
    assert list(info["episode_seed"]) == [5, 9]
    obs, r, term, trunc, info = env.step(np.array([1, 0]))
    assert r.dtype == np.float64 and term.dtype == np.bool_ and obs.shape == (2, 62)
