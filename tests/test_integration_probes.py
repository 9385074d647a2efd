"""Probes from issue 15 beyond the buffers: resumed buffers grow, runs name their env, the CLI
tells bad input (one line) from bugs (a traceback)."""

import json
import shutil

import numpy as np
import pytest
from gymnasium import spaces

from seqreward import cli
from seqreward.envs.humanoid.run import HumanoidConfig
from seqreward.envs.nav.run import NavConfig
from seqreward.errors import UsageError
from seqreward.experiments.report import discover_runs
from seqreward.integration import EpisodeRewardLedger, SequenceReplayBuffer
from seqreward.training.common import run_record
from test_report import fake_run


def test_grown_replay_buffer_keeps_every_transition_in_order():
    """A run resumed with a larger budget: the reloaded buffer grows to min(1e6, new steps)."""
    ledger = EpisodeRewardLedger(2)
    buffer = SequenceReplayBuffer(
        8, spaces.Box(-1, 1, (1,)), spaces.Box(-1, 1, (1,)), n_envs=2, episode_rewards=ledger
    )  # 4 slots per env
    for t in range(6):  # wraps: the slots hold steps 2..5, oldest at pos 2
        obs = np.full((2, 1), t, dtype=np.float32)
        infos = [{"episode_id": t // 3 * 2 + e, "episode_step": t % 3} for e in range(2)]
        if t % 3 == 2:
            for e in range(2):
                ledger.record(e, t // 3 * 2 + e, np.array([10.0, 20.0, 30.0]) * (t // 3 + 1))
        buffer.add(obs, obs, np.zeros((2, 1)), np.zeros(2), np.full(2, t % 3 == 2), infos)
    before = (buffer.observations.copy(), buffer.rewards.copy(), buffer.labelled.copy())
    buffer.grow(20)
    assert buffer.buffer_size == 10 and buffer.pos == 4 and not buffer.full
    order = [2, 3, 0, 1]
    np.testing.assert_array_equal(buffer.observations[:4], before[0][order])
    np.testing.assert_array_equal(buffer.rewards[:4], before[1][order])
    np.testing.assert_array_equal(buffer.labelled[:4], before[2][order])
    np.testing.assert_array_equal(buffer.observations[:4, 0, 0], [2, 3, 4, 5])
    np.testing.assert_array_equal(buffer.rewards[:4, 0], [30, 20, 40, 60])
    buffer.grow(4)  # never shrinks
    assert buffer.buffer_size == 10
    assert HumanoidConfig(steps=300_000).replay_capacity == 300_000
    assert HumanoidConfig(steps=3_000_000).replay_capacity == 1_000_000


def test_report_reads_the_env_from_config_json(tmp_path):
    nav = tmp_path / "nav-run"
    fake_run(nav, NavConfig(), 0.5)
    (nav / "config.json").write_text(json.dumps(run_record("nav", NavConfig())))
    other = tmp_path / "third-env-run"  # a third env with a `task` field is not humanoid
    fake_run(other, HumanoidConfig(), 0.5)
    record = run_record("humanoid", HumanoidConfig())
    (other / "config.json").write_text(json.dumps({**record, "env": "robot-arm"}))
    old = tmp_path / "old-humanoid-run"  # records from before the field: guessed as before
    fake_run(old, HumanoidConfig(), 0.7)
    # a run of an env no module here registers is named, not skipped in silence
    with pytest.raises(UsageError, match="registers no env 'robot-arm'"):
        discover_runs(tmp_path)
    shutil.rmtree(other)
    records, _ = discover_runs(tmp_path)
    assert sorted((r.path.name, r.env) for r in records) == [
        ("nav-run", "nav"),
        ("old-humanoid-run", "humanoid"),
    ]


def test_cli_bad_input_is_one_line_and_bugs_show_a_traceback(monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)  # nothing may land in the working tree
    assert cli.main(["train", "nav", "--reward", "no-such-method", "--out", "unused"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("seqreward: error: ") and "valid rewards" in err
    assert len(err.strip().splitlines()) == 1

    def broken(*args, **kwargs):
        raise ValueError("an internal bug")

    monkeypatch.setattr("seqreward.envs.nav.run.NavRun.run", broken)
    with pytest.raises(ValueError, match="an internal bug"):
        cli.main(["train", "nav", "--out", "unused"])
