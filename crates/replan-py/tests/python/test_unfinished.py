"""A model whose training did not finish is refused as `replan eval` refuses it (issue 24)."""

import os
import subprocess

import pytest

import replan
from conftest import replan_binary

SMALL = (
    "seed = 3\nlearning_starts = 40\nbatch_size = 16\ngradient_steps = 2\n"
    "target_update_interval = 40\nlog_interval = 20\nnet_arch = [16, 16]\n"
)


def test_unfinished_model_is_refused_unless_allowed(tmp_path):
    config = tmp_path / "small.toml"
    config.write_text(SMALL)
    run = tmp_path / "run"
    subprocess.run(
        [str(replan_binary()), "--quiet", "--threads", "2", "train", "--map", "4",
         "--envs", "2", "--buffer", "400", "--config", str(config), "--timesteps", "200",
         "--out", str(run)],
        check=True, capture_output=True, env={**os.environ, "REPLAN_CACHE": "off"},
    )
    finished = replan.evaluate(model=str(run), map=4, seeds=[0])
    assert [s["strategy"] for s in finished.summary] == ["dqn"]
    meta = run / "checkpoint.json"
    text = meta.read_text()
    assert '"finished": true' in text
    meta.write_text(text.replace('"finished": true', '"finished": false'))
    with pytest.raises(ValueError, match=r"^model: ") as e:
        replan.evaluate(model=str(run), map=4, seeds=[0])
    msg = str(e.value)
    assert "\n" not in msg
    for part in ("did not finish", str(meta), "allow_unfinished=True", "--resume"):
        assert part in msg, msg
    allowed = replan.evaluate(model=str(run), map=4, seeds=[0], allow_unfinished=True)
    assert allowed.episodes == finished.episodes
