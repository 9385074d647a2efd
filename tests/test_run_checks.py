"""What a run leaves behind and what it refuses: one TensorBoard writer per run (``learn`` is
called once per evaluation and checkpoint), written where the run directory is now, its
progress bar and writer closed when it fails, and ``--resume`` refusing flags it would ignore.
Nav's PPO on one env with 8-step episodes: a rollout is 8 steps, so a 40-step run with an
evaluation and a checkpoint every 8 calls ``learn`` 5 times."""

import shutil
import threading

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from seqreward.cli import main
from seqreward.envs.nav.run import NavConfig, NavRun, load_metrics
from seqreward.errors import UsageError

SMALL = {"n_envs": 1, "episode_length": 8, "batch_size": 8, "n_epochs": 1}
SMALL_FLAGS = ["--n-envs", "1", "--episode-length", "8", "--batch-size", "8", "--n-epochs", "1"]
SMALL_FLAGS += ["--eval-every", "8", "--checkpoint-every", "8", "--no-progress"]


def writer_threads() -> int:
    """TensorBoard's event-file writer threads alive in this process (one per open writer)."""
    return sum(type(t).__name__ == "_AsyncWriterThread" for t in threading.enumerate())


def scalar_steps(run_dir, tag: str) -> dict[str, list[int]]:
    """The steps of ``tag`` in the event files of each folder of ``run_dir/tb``, sorted."""
    steps: dict[str, list[int]] = {}
    for path in sorted((run_dir / "tb").rglob("events.out.tfevents.*")):
        events = EventAccumulator(str(path))
        events.Reload()
        folder = steps.setdefault(str(path.parent.relative_to(run_dir)), [])
        folder.extend(e.step for e in events.Scalars(tag))
    return {name: sorted(found) for name, found in steps.items()}


def test_a_run_keeps_one_tensorboard_writer_and_a_resume_logs_where_the_run_is_now(
    tmp_path, capsys
):
    """24 steps (3 learn calls) then, moved to another directory, resumed to 40 (2 more): one
    event file per process in tb/ppo_1 of the directory the run is in, its writer closed, the
    evaluations at 8, 16, ..., 40 as eval/success. Mutations tried: no logger set (SB3's own per
    learn call: 3 event files and 3 writer threads left); the logger under the path the loaded
    model.zip recorded (the resumed events land in the old directory); a resumed run numbered
    as a new one (tb/ppo_2)."""
    first, moved = tmp_path / "first", tmp_path / "moved"
    before = writer_threads()
    assert main(["train", "nav", "--out", str(first), "--steps", "24", *SMALL_FLAGS]) == 0
    assert writer_threads() == before
    assert scalar_steps(first, "eval/success") == {"tb/ppo_1": [8, 16, 24]}
    assert len(scalar_steps(first, "train/loss")["tb/ppo_1"]) == 3  # one PPO update a rollout
    shutil.copytree(first, moved)
    shutil.rmtree(first / "checkpoint")  # the original is left as it was, but unresumable
    assert main(["train", "nav", "--resume", str(moved), "--steps", "40", "--no-progress"]) == 0
    assert writer_threads() == before
    assert scalar_steps(first, "eval/success") == {"tb/ppo_1": [8, 16, 24]}  # untouched
    assert scalar_steps(moved, "eval/success") == {"tb/ppo_1": [8, 16, 24, 32, 40]}
    assert (
        len(list((moved / "tb" / "ppo_1").iterdir())) == 2
    )  # the first run's and the resumed one's
    capsys.readouterr()

    # the flags a resume would ignore are refused, naming them (the lr and envs stay the saved)
    argv = ["train", "nav", "--resume", str(moved), "--learning-rate", "0.5", "--n-envs", "3"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "a resumed run keeps its config and directory" in err
    assert "these flags were given: --learning-rate, --n-envs." in err
    argv = ["train", "nav", "--resume", str(moved), "--out", str(first), "--steps", "48"]
    assert main(argv) == 2
    assert "these flags were given: --out." in capsys.readouterr().err
    # a finished record without its checkpoint (a committed one) is not trained over
    resume_first = ["train", "nav", "--resume", str(first), "--steps", "8", "--no-progress"]
    assert main(resume_first) == 2
    assert "is a finished run with no checkpoint to continue from" in capsys.readouterr().err
    # a run killed before its first checkpoint (no summary) trains from step 0, and says so
    (first / "summary.json").unlink()
    assert main(resume_first) == 0
    assert f"{first} has no checkpoint to resume from yet: training from step 0." in (
        capsys.readouterr().err
    )
    assert [row["step"] for row in load_metrics(first)] == [8]  # the old rows to 24 gone
    assert sorted(p.name for p in (first / "tb").iterdir()) == ["ppo_1", "ppo_2"]  # SB3's


def test_a_failing_run_closes_its_progress_bar_and_tensorboard_writer(tmp_path):
    """An evaluation that raises at step 16: the error comes through, and while the caller
    holds it (its traceback keeps the run's frames alive, as a sweep reporting it does) no tqdm
    bar or TensorBoard writer thread is left open. Mutations tried: ``bar.close()`` after the
    loop instead of in the ``finally`` (the bar stays open); the same for ``logger.close()``
    (its writer thread stays)."""
    from tqdm.auto import tqdm

    class FailingRun(NavRun):
        def evaluate(self, model, step):
            if step == 16:
                raise RuntimeError("evaluation failed")
            return super().evaluate(model, step)

    config = NavConfig(steps=40, eval_every=8, checkpoint_every=8, **SMALL)
    before = writer_threads()
    failure = None
    try:
        FailingRun(config, tmp_path / "run", progress=True, spec=NavRun.spec).run()
    except RuntimeError as error:
        failure = error
    assert str(failure) == "evaluation failed" and failure.__traceback__ is not None
    assert writer_threads() == before
    assert not [bar for bar in tqdm._instances if not bar.disable]


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("checkpoint_every", -5, "checkpoint_every must be >= 1, got -5."),
        ("checkpoint_every", 0, "checkpoint_every must be >= 1, got 0."),
        ("threads", 0, "threads must be >= 1, got 0."),
        ("env_reward_weight", -1.0, "env_reward_weight must be >= 0, got -1.0."),
    ],
)
def test_every_runs_shared_fields_are_checked_at_construction(field, value, message):
    """Nav, Meta-World and humanoid (off-policy) configs, through the one shared check: a
    checkpoint_every <= 0 no longer means a checkpoint every rollout, nor threads 0 torch's
    RuntimeError at the start of the run. Mutation tried: checkpoint_every and threads left out
    of RunConfig.POSITIVE (all three accept them)."""
    from seqreward.envs.humanoid.run import HumanoidConfig
    from seqreward.envs.metaworld.run import MetaWorldConfig

    for config_class in (NavConfig, MetaWorldConfig, HumanoidConfig):
        with pytest.raises(UsageError, match=f"^{message}$"):
            config_class(**{field: value})


@pytest.mark.parametrize("value", [float("inf"), float("nan")])
def test_updates_per_step_must_be_finite(value):
    """inf passed the > 0 check and failed later in math.floor with a bare OverflowError.
    Mutation tried: the isfinite check dropped (inf: OverflowError; nan was already refused)."""
    from seqreward.envs.metaworld.run import MetaWorldConfig

    with pytest.raises(UsageError, match=r"^updates_per_step must be a finite number > 0"):
        MetaWorldConfig(updates_per_step=value)


def test_train_refuses_a_directory_that_holds_a_run(tmp_path, capsys):
    """Rerunning a train command into its own directory would overwrite what it trained (the
    default --out is the same for the same task, reward and seed): refused, naming what the
    directory holds and the three ways on; an empty or missing directory trains."""
    from seqreward.cli import main

    done = tmp_path / "done"
    done.mkdir()
    (done / "summary.json").write_text("{}")
    (done / "checkpoint").mkdir()
    command = ["train", "nav", "--demo", "variable-pace", "--reward", "ot", "--steps", "64"]
    assert main([*command, "--out", str(done), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"{done} holds a run already (summary.json, checkpoint)" in err
    assert f"--resume {done}" in err
    killed = tmp_path / "killed"  # between the checkpoint swap's two renames: still resumable
    (killed / ".checkpoint.old").mkdir(parents=True)
    assert main([*command, "--out", str(killed), "--no-progress"]) == 2
    assert "holds a run already (.checkpoint.old)" in capsys.readouterr().err
    fresh = ["--eval-every", "64", "--out", str(tmp_path / "new"), "--no-progress"]
    assert main([*command, *fresh]) == 0
