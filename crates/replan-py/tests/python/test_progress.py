"""evaluate's episode counter: on stderr when asked, silent otherwise (pytest's stderr is not a
terminal, so the default is off here)."""

import replan


def test_progress_counts_every_episode_on_stderr(capfd):
    replan.evaluate("time-based,no-replan", seeds=range(3), threads=1, progress=True)
    err = capfd.readouterr().err
    assert "evaluate: 6/6 episodes" in err, repr(err)


def test_no_progress_by_default_off_a_terminal(capfd):
    replan.evaluate("time-based", seeds=range(2), threads=1)
    assert "evaluate:" not in capfd.readouterr().err
