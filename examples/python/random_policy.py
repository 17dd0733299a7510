"""A random replanning policy on the 16-pillar map, driven by Gymnasium's API."""
import gymnasium as gym
import replan  # noqa: F401  (registers replan/Replan-v0)

env = gym.make("replan/Replan-v0", map=16, global_planner="dijkstra", local_planner="dwa")
obs, info = env.reset(seed=0)
for _ in range(5):  # five episodes
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    print(info["outcome"], info["control_steps"], "NR", info["nr"], "SGT", round(info["sgt"], 3))
    obs, info = env.reset()
