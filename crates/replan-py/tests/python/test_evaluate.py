"""replan.evaluate: Python policies beside the rule strategies, equal to `replan eval`."""

import json
import subprocess

import numpy as np

import replan
from conftest import replan_binary

SEEDS = range(20)


def without_label(rows):
    return [{k: v for k, v in r.items() if k != "strategy"} for r in rows]


def cli_eval(strategy, tmp_path, *extra):
    out = subprocess.run(
        [
            str(replan_binary()), "--quiet", "eval", "--map", "16", "--strategy", strategy,
            "--seed", "0", "--episodes", str(len(SEEDS)), "--out", str(tmp_path / "out"),
            "--json", *extra,
        ],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["results"]


def test_keep_only_python_policy_equals_cli_no_replan(tmp_path):
    py = replan.evaluate(policy=lambda obs: 0, seeds=SEEDS)
    rust = replan.evaluate("no-replan", seeds=SEEDS)
    cli = cli_eval("no-replan", tmp_path)
    assert [s["strategy"] for s in py.summary] == ["python"]
    assert without_label(py.summary) == without_label(rust.summary) == without_label(cli)
    assert without_label(py.episodes) == without_label(rust.episodes)
    assert py.summary[0]["episodes"] == 20 and py.summary[0]["nr_total"] == 0


def test_python_time_based_equals_time_based(tmp_path):
    # the original's time-based rule with its threshold of 10 control steps replans at every
    # decision, since a replan step lasts 10 control steps
    py = replan.evaluate(policy={"always-replan": lambda obs: 1}, seeds=SEEDS)
    rust = replan.evaluate("time-based", seeds=SEEDS)
    cli = cli_eval("time-based", tmp_path)
    assert py.summary[0]["strategy"] == "always-replan"
    assert without_label(py.summary) == without_label(rust.summary) == without_label(cli)
    assert py.summary[0]["nr_total"] > 0


def test_policies_beside_rule_strategies_and_records_pandas_can_take():
    seen = []

    def nearest_obstacle_policy(obs):
        seen.append(obs.copy())
        scan = obs[2:42].reshape(20, 2)
        return int(np.min(np.hypot(scan[:, 0], scan[:, 1])) < 2.0)

    res = replan.evaluate(
        ["no-replan", "time-based"], policy=nearest_obstacle_policy, seeds=range(4), threads=2
    )
    assert [s["strategy"] for s in res.summary] == ["no-replan", "time-based", "python"]
    for key in ("sr", "sr_lo", "sr_hi", "cr", "sgt", "sgt_lo", "spl", "spl_hi", "nr_per_episode"):
        assert all(isinstance(s[key], float) for s in res.summary), key
    assert len(res.episodes) == 12
    cols = set(res.episodes[0])
    assert {"seed", "strategy", "outcome", "sgt", "spl", "nr", "control_steps"} <= cols
    assert all(set(r) == cols for r in res.episodes)
    assert all(isinstance(v, (int, float, str, bool)) for r in res.episodes for v in r.values())
    assert "| python |" in res.table
    assert seen and all(o.shape == (62,) and o.dtype == np.float32 for o in seen[:5])
    again = replan.evaluate(["no-replan", "time-based"], policy=nearest_obstacle_policy, seeds=range(4), threads=1)
    assert again.summary == res.summary and again.episodes == res.episodes


def test_gym_episode_info_matches_the_evaluation_record():
    rec = replan.evaluate("no-replan", seeds=[7]).episodes[0]
    env = replan.ReplanEnv()
    env.reset(seed=7)
    while True:
        _, _, term, trunc, info = env.step(0)
        if term or trunc:
            break
    for k in ("outcome", "control_steps", "nr", "failed_plans"):
        assert info[k] == rec[k], k
    for k in ("sgt", "spl", "ol_m", "al_m"):
        assert round(info[k], 6) == rec[k], k


def test_nav2_strategies_and_numpy_streams_equal_the_cli(tmp_path):
    # strategy strings go through the library's one parser, as on the CLI (comma lists keep
    # key=value with their strategy; labels are canonical)
    names = "nav2-rate:hz=2.0,nav2-distance"
    py = replan.evaluate(names, seeds=SEEDS)
    assert [s["strategy"] for s in py.summary] == ["nav2-rate:hz=2", "nav2-distance"]
    assert py.summary == cli_eval(names, tmp_path)
    numpy = replan.evaluate("no-replan", rng="numpy", seeds=SEEDS)
    assert numpy.summary == cli_eval("no-replan", tmp_path / "numpy", "--rng", "numpy")
    assert numpy.episodes != replan.evaluate("no-replan", seeds=SEEDS).episodes


def test_lookahead_strategies_equal_the_cli(tmp_path):
    # a lookahead rung is a strategy string like any other: same episodes as `replan eval`
    name = "lookahead:belief=tracked:horizon=1.0:every=4"
    seeds = range(3)
    py = replan.evaluate(name, seeds=seeds, map=9)
    assert [s["strategy"] for s in py.summary] == ["lookahead:belief=tracked:horizon=1:every=4"]
    out = subprocess.run(
        [
            str(replan_binary()), "--quiet", "eval", "--map", "9", "--strategy", name,
            "--seed", "0", "--episodes", "3", "--out", str(tmp_path / "out"), "--json",
        ],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    assert py.summary == json.loads(out.stdout)["results"]


def test_a_distilled_trigger_loads_as_a_dqn_model_and_equals_the_cli(tmp_path):
    # `replan imitate` writes a DQN-shaped student with a history of 2 observations; Python's
    # evaluate reads it as a dqn model and plays the same episodes as `replan eval`.
    run = tmp_path / "dagger"
    made = subprocess.run(
        [
            str(replan_binary()), "--quiet", "imitate", "--map", "9", "--teacher", "distance-based",
            "--iterations", "2", "--episodes-per-iteration", "3", "--epochs", "2",
            "--history", "2", "--out", str(run),
        ],
        capture_output=True, text=True,
    )
    assert made.returncode == 0, made.stderr
    py = replan.evaluate(model=str(run), seeds=range(3), map=9)
    out = subprocess.run(
        [
            str(replan_binary()), "--quiet", "eval", "--map", "9", "--strategy", "dqn",
            "--model", str(run), "--seed", "0", "--episodes", "3",
            "--out", str(tmp_path / "eval"), "--json",
        ],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    assert py.summary == json.loads(out.stdout)["results"]
