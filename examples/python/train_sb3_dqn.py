"""Train Stable-Baselines3's DQN on the replanning POMDP, then evaluate it beside the rules.

Not run in CI (it needs PyTorch). Setup:

    pip install ./crates/replan-py stable-baselines3
    python examples/python/train_sb3_dqn.py --timesteps 100000

The hyper-parameters are the original's (docs/original-behaviour.md §10.1) where SB3 has the
same knob: 2 x 128 ReLU MLP, Adam at 1e-4, replay of 100 000, learning from 4 000 steps, batch
128, a gradient step every 2 env steps, hard target copy every 3 000, gamma 0.99, epsilon 1.0 to
0.05 over the first 10 %, 20 envs. SB3's DQN has no prioritised replay, so this is the paper's
uniform-replay ablation, not its PER-Q agent (train that one with `replan train`).
"""
import argparse

import replan
from stable_baselines3 import DQN
from stable_baselines3.common.env_util import make_vec_env

ap = argparse.ArgumentParser()
ap.add_argument("--timesteps", type=int, default=100_000)
ap.add_argument("--map", default="16")
ap.add_argument("--out", default="sb3_dqn_replan.zip")
a = ap.parse_args()

env = make_vec_env(replan.ENV_ID, n_envs=20, seed=0, env_kwargs=dict(map=a.map))
model = DQN(
    "MlpPolicy",
    env,
    policy_kwargs=dict(net_arch=[128, 128]),
    learning_rate=1e-4,
    buffer_size=100_000,
    learning_starts=4_000,
    batch_size=128,
    train_freq=2,
    gradient_steps=1,
    target_update_interval=3_000,
    gamma=0.99,
    exploration_fraction=0.1,
    exploration_final_eps=0.05,
    max_grad_norm=10,
    seed=0,
    verbose=1,
)
model.learn(total_timesteps=a.timesteps)
model.save(a.out)


def greedy(obs):
    action, _ = model.predict(obs, deterministic=True)
    return int(action)


# Seeds 1000.. are not among the training episodes' seeds.
result = replan.evaluate("all", policy={"sb3-dqn": greedy}, map=a.map, seeds=range(1000, 1100))
print(result.table)
# The saved zip holds q_net.q_net.{0,2,4}, the layout `replan eval --model` reads; the same
# evaluation without Python in the loop (untested here, needs an SB3 install to produce one):
#   replan.evaluate(model=a.out, map=a.map, seeds=range(1000, 1100))
