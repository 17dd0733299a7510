"""Bad arguments raise ValueError naming the argument (the CLI's one-line messages)."""

import gymnasium as gym
import pytest

import replan


@pytest.mark.parametrize(
    "kwargs, arg",
    [
        (dict(map=17), "map"),
        (dict(map="no/such/map.yaml"), "map"),
        (dict(map=16.5), "map"),
        (dict(global_planner="astar"), "global_planner"),
        (dict(local_planner="teb"), "local_planner"),
        (dict(preset="paperish"), "preset"),
        (dict(rng="mt19937"), "rng"),
        # (not "human": gymnasium.make turns that into rgb_array plus its HumanRendering wrapper)
        (dict(render_mode="ansi"), "render_mode"),
    ],
)
def test_bad_env_arguments(kwargs, arg):
    for make in (lambda: gym.make(replan.ENV_ID, **kwargs), lambda: replan.ReplanEnv(**kwargs)):
        with pytest.raises(ValueError, match=rf"^{arg}: ") as e:
            make()
        assert "\n" not in str(e.value)
    if arg != "render_mode":
        with pytest.raises(ValueError, match=rf"^{arg}: "):
            replan.VectorEnv(2, **kwargs)
        with pytest.raises(ValueError, match=rf"^{arg}: "):
            replan.evaluate("no-replan", seeds=[0], **kwargs)


def test_bad_seeds_and_actions():
    env = replan.ReplanEnv()
    for seed in (-1, 2**64, "7", 1.5):
        with pytest.raises(ValueError, match=r"^seed: "):
            env.reset(seed=seed)
    env.reset(seed=0)
    for action in (2, -1, "keep", 0.5):
        with pytest.raises(ValueError, match=r"^action: "):
            env.step(action)
    numpy_env = replan.ReplanEnv(rng="numpy")
    with pytest.raises(ValueError, match=r"^seed: .*2\*\*32"):
        numpy_env.reset(seed=2**32)
    numpy_env.reset(seed=2**32 - 1)
    assert numpy_env.reset()[1]["episode_seed"] < 2**32
    vec = replan.VectorEnv(2)
    with pytest.raises(ValueError, match=r"^seed: "):
        vec.reset(seed=-3)
    with pytest.raises(ValueError, match=r"^seed: "):
        vec.reset(seed=[1])
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"^actions: "):
        vec.step([0, 2])
    with pytest.raises(ValueError, match=r"^actions: "):
        vec.step([0])
    for kwargs, arg in [
        (dict(num_envs=0), "num_envs"),
        (dict(num_envs=-2), "num_envs"),
        (dict(num_envs=2, threads=0), "threads"),
    ]:
        with pytest.raises(ValueError, match=rf"^{arg}: "):
            replan.VectorEnv(**kwargs)


def test_bad_evaluate_arguments():
    cases = [
        (dict(strategy="sometimes"), "strategy"),
        (dict(strategy="dqn"), "strategy"),
        (dict(strategy="nav2-rate:hz=0"), "strategy"),
        (dict(strategy="bt:no/such/tree.xml"), "strategy"),
        (dict(strategy="no-replan", rng="numpy", seeds=[2**32]), "seeds"),
        (dict(strategy="no-replan", seeds=[0, -1]), "seeds"),
        (dict(strategy="no-replan", seeds=[]), "seeds"),
        (dict(model="no/such/model.safetensors"), "model"),
        (dict(policy=3), "policy"),
        (dict(policy=lambda obs: 2, seeds=[0]), "policy"),
        (dict(strategy="no-replan", map=[16, 99]), "map"),
    ]
    for kwargs, arg in cases:
        with pytest.raises(ValueError, match=rf"^{arg}: "):
            replan.evaluate(**kwargs)


def test_an_exception_in_a_python_policy_reaches_the_caller():
    def broken(obs):
        raise ZeroDivisionError("policy bug")

    with pytest.raises(ZeroDivisionError, match="policy bug"):
        replan.evaluate(policy=broken, seeds=range(3))
