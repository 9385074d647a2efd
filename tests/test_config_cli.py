"""Flags derived from config dataclasses (seqreward.config_cli): a toy config and the real ones."""

import argparse
import dataclasses
import re
from dataclasses import dataclass, field
from typing import Any, Literal, get_type_hints

import pytest

from seqreward.config_cli import (
    add_config_arguments,
    config_from_args,
    field_docs,
    given_fields,
    parse_value,
)
from seqreward.envs.humanoid.run import HumanoidConfig
from seqreward.envs.nav.run import NavConfig
from seqreward.errors import UsageError


@dataclass
class Toy:
    """A toy config.

    Attributes:
        count: how many (``3`` by
            default).
        rate, scale: two
            floats.
        name (str): a name, see :class:`~seqreward.envs.nav.run.NavConfig`.
        flag: a switch with 100% coverage.
        limit: an optional cap.
        sizes: layer sizes.
        tags: labels.
        schedule: points.
        options: extra options.
        mode: speed.

    Examples:
        not an attribute: ignored.
    """

    count: int = 3
    rate: float = 0.5
    scale: float = 2.0
    name: str = "a"
    flag: bool = False
    limit: float | None = None
    sizes: list[int] = field(default_factory=lambda: [1, 2])
    tags: list[str] = field(default_factory=list)
    schedule: list[list[float]] | None = None
    options: dict[str, Any] = field(default_factory=dict)
    mode: Literal["fast", "slow"] = "fast"
    undocumented: int = 0

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ValueError(f"count must be >= 0, got {self.count}.")


def parser_for(config_class, **options) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="test")
    add_config_arguments(parser, config_class, **options)
    return parser


def build(config_class, argv, **options):
    parser = parser_for(config_class, **options.pop("parser_options", {}))
    return config_from_args(config_class, parser.parse_args(argv), **options)


# field: (flag argv, --set value, the value), written out by hand for every field
HUMANOID = {
    "task": (["--task", "right-arm-up"], "right-arm-up", "right-arm-up"),
    "reward": (["--reward", "dtw"], "dtw", "dtw"),
    "algo": (["--algo", "crossq"], "crossq", "crossq"),
    "crossq_critic_width": (["--crossq-critic-width", "512"], "512", 512),
    "steps": (["--steps", "100000"], "1e5", 100_000),
    "seed": (["--seed", "3"], "3", 3),
    "n_envs": (["--n-envs", "4"], "4", 4),
    "episode_length": (["--episode-length", "60"], "60", 60),
    "learning_rate": (["--learning-rate", "3e-4"], "0.0003", 3e-4),
    "batch_size": (["--batch-size", "128"], "128", 128),
    "tau": (["--tau", "0.01"], "0.01", 0.01),
    "gamma": (["--gamma", "0.98"], "0.98", 0.98),
    "net_arch": (["--net-arch", "64", "32"], "64,32", [64, 32]),
    "learning_starts": (["--learning-starts", "1000"], "1000", 1000),
    "updates_per_step": (["--updates-per-step", "0.5"], "0.5", 0.5),
    "buffer_size": (["--buffer-size", "50000"], "50_000", 50_000),
    "eval_every": (["--eval-every", "10000"], "10000", 10_000),
    "eval_episodes": (["--eval-episodes", "2"], "2", 2),
    "eval_varied_episodes": (["--eval-varied-episodes", "0"], "0", 0),
    "eval_varied_noise": (["--eval-varied-noise", "0.05"], "0.05", 0.05),
    "late_evals": (["--late-evals", "2"], "2", 2),
    "checkpoint_every": (["--checkpoint-every", "5000"], "5000", 5000),
    "transform": (["--transform", "linear"], "linear", "linear"),
    "bonus_normalize": (["--no-bonus-normalize"], "false", False),
    "geoms": (["--geoms", "all"], "all", "all"),
    "distance": (["--distance", "visual"], "visual", "visual"),
    "encoder": (["--encoder", "front"], "front", "front"),
    "uncertainty": (["--uncertainty", "reward"], "reward", "reward"),
    "reward_scale": (["--reward-scale", "0.5"], "0.5", 0.5),
    "first_episode_scale": (["--first-episode-scale", "10"], "10", 10.0),
    "reward_options": (
        ["--reward-options", "gamma=1", "--reward-options", "bonus=any-change"],
        "gamma=1,bonus=any-change",
        {"gamma": 1, "bonus": "any-change"},
    ),
    "threads": (["--threads", "2"], "2", 2),
    "env_reward_weight": (["--env-reward-weight", "0.5"], "0.5", 0.5),
    "device": (["--device", "cuda:1"], "cuda:1", "cuda:1"),
}

NAV = {
    "demo": (["--demo", "variable-pace"], "variable-pace", "variable-pace"),
    "reward": (["--reward", "dtw"], "dtw", "dtw"),
    "seed": (["--seed", "3"], "3", 3),
    "steps": (["--steps", "50000"], "50000", 50_000),
    "algo": (["--algo", "dqn"], "dqn", "dqn"),
    "episode_length": (["--episode-length", "10"], "10", 10),
    "n_envs": (["--n-envs", "4"], "4", 4),
    "learning_rate": (["--learning-rate", "0.001"], "1e-3", 1e-3),
    "n_epochs": (["--n-epochs", "5"], "5", 5),
    "batch_size": (["--batch-size", "32"], "32", 32),
    "gamma": (["--gamma", "0.9"], "0.9", 0.9),
    "ent_coef": (["--ent-coef", "0.1"], "0.1", 0.1),
    "vf_coef": (["--vf-coef", "0.5"], "0.5", 0.5),
    "gae_lambda": (["--gae-lambda", "0.9"], "0.9", 0.9),
    "normalize_advantage": (["--no-normalize-advantage"], "false", False),
    "ent_coef_schedule": (
        ["--ent-coef-schedule", "[[0, 0.1], [0.6, 0.02]]"],
        "[[0,0.1],[0.6,0.02]]",
        [[0.0, 0.1], [0.6, 0.02]],
    ),
    "rollout_episodes": (["--rollout-episodes", "2"], "2", 2),
    "dqn_exploration_fraction": (["--dqn-exploration-fraction", "0.3"], "0.3", 0.3),
    "dqn_final_eps": (["--dqn-final-eps", "0.05"], "0.05", 0.05),
    "dqn_learning_starts": (["--dqn-learning-starts", "500"], "500", 500),
    "dqn_target_update": (["--dqn-target-update", "1000"], "1000", 1000),
    "eval_every": (["--eval-every", "1000"], "1000", 1000),
    "late_evals": (["--late-evals", "2"], "2", 2),
    "checkpoint_every": (["--checkpoint-every", "5000"], "5000", 5000),
    "transform": (["--transform", "exp"], "exp", "exp"),
    "max_cost": (["--max-cost", "4"], "4.0", 4.0),
    "reward_options": (
        ["--reward-options", "gamma=1,bonus=any-change"],
        "{gamma=1, bonus=any-change}",
        {"gamma": 1, "bonus": "any-change"},
    ),
    "block_revisits": (["--block-revisits"], "true", True),
    "observation": (["--observation", "coords"], "coords", "coords"),
    "first_episode_scale": (["--first-episode-scale", "10.0"], "10", 10.0),
    "threads": (["--threads", "2"], "2", 2),
    "env_reward_weight": (["--env-reward-weight", "0.5"], "0.5", 0.5),
}


def present(config_class, table):
    """The table's entries for the fields the class has (a new field needs an entry)."""
    names = [f.name for f in dataclasses.fields(config_class)]
    return {name: table[name] for name in names if name in table}


CASES = [(HumanoidConfig, present(HumanoidConfig, HUMANOID)), (NavConfig, present(NavConfig, NAV))]
FIELD_CASES = [
    pytest.param(config_class, name, case, id=f"{config_class.__name__}.{name}")
    for config_class, table in CASES
    for name, case in table.items()
]


@pytest.mark.parametrize(("config_class", "table"), CASES, ids=["humanoid", "nav"])
def test_the_tables_cover_every_field(config_class, table):
    assert list(table) == [f.name for f in dataclasses.fields(config_class)]


@pytest.mark.parametrize("config_class", [Toy, HumanoidConfig, NavConfig])
def test_no_flags_give_the_dataclass_defaults(config_class):
    args = parser_for(config_class).parse_args([])
    assert not any(hasattr(args, f.name) for f in dataclasses.fields(config_class))
    assert config_from_args(config_class, args) == config_class()
    assert given_fields(config_class, args) == {}


@pytest.mark.parametrize(("config_class", "name", "case"), FIELD_CASES)
def test_every_field_by_its_flag(config_class, name, case):
    argv, _, value = case
    assert build(config_class, argv) == config_class(**{name: value})


@pytest.mark.parametrize(("config_class", "name", "case"), FIELD_CASES)
def test_every_field_by_set(config_class, name, case):
    _, text, value = case
    config = build(config_class, ["--set", f"{name}={text}"])
    assert config == config_class(**{name: value})
    assert getattr(config, name) == value
    assert type(getattr(config, name)) is type(value)


@pytest.mark.parametrize(("config_class", "table"), CASES, ids=["humanoid", "nav"])
def test_all_fields_at_once(config_class, table):
    argv = [token for flag_argv, _, _ in table.values() for token in flag_argv]
    expected = config_class(**{name: value for name, (_, _, value) in table.items()})
    assert build(config_class, argv) == expected
    sets = [token for name, (_, text, _) in table.items() for token in ("--set", f"{name}={text}")]
    assert build(config_class, sets) == expected


def test_toy_values():
    argv = ["--count", "5", "--rate", "1e-2", "--name", "b c", "--flag", "--limit", "none"]
    argv += ["--sizes", "4,5", "6", "--tags", "x", "y", "--set", "schedule=[[0, 1]]"]
    argv += ["--options", "k=v", "--mode", "slow", "--undocumented", "-2"]
    expected = Toy(5, 0.01, 2.0, "b c", True, None, [4, 5, 6], ["x", "y"], [[0.0, 1.0]])
    expected.options, expected.mode, expected.undocumented = {"k": "v"}, "slow", -2
    assert build(Toy, argv) == expected


@pytest.mark.parametrize(
    ("text", "hint", "value"),
    [
        ("7", int, 7),
        ("2e6", int, 2_000_000),
        ("2_000", int, 2000),
        (" 0.5", float, 0.5),
        ("  spaced ", str, "  spaced "),
        ("none", str, "none"),
        ("NONE", float | None, None),
        ("null", int | None, None),
        ("3", int | None, 3),
        ("Yes", bool, True),
        ("off", bool, False),
        ("1,2", list[int], [1, 2]),
        ("[1, 2]", list[int], [1, 2]),
        ("", list[int], []),
        ("[]", list[str], []),
        ("'a,b', c", list[str], ["a,b", "c"]),
        ("[[0, 0.1], [0.6, 0.02]]", list[list[float]], [[0.0, 0.1], [0.6, 0.02]]),
        ("[0, 0.1],[0.6, 0.02]", list[list[float]], [[0.0, 0.1], [0.6, 0.02]]),
        ("[0, 0.1]", list[list[float]], [[0.0, 0.1]]),
        ("none", list[list[float]] | None, None),
        ("a=1,b=x,c=true,d=[1, 2.5],e=0.5", dict[str, Any], {"a": 1, "b": "x", "c": True}),
        ("{}", dict[str, Any], {}),
        ("{a=1, b=2}", dict[str, int], {"a": 1, "b": 2}),
        ("slow", Literal["fast", "slow"], "slow"),
        ("2", Literal[1, 2], 2),
    ],
)
def test_parse_value(text, hint, value):
    parsed = parse_value(text, hint)
    if text.startswith("a=1"):
        value = {**value, "d": [1, 2.5], "e": 0.5}
    assert parsed == value
    assert type(parsed) is type(value)


@pytest.mark.parametrize(
    ("config_class", "argv", "message"),
    [
        (
            NavConfig,
            ["--set", "ent_coef=abc"],
            "--set ent_coef=abc: ent_coef expects a float, got 'abc'",
        ),
        (NavConfig, ["--n-envs", "eight"], "--n-envs eight: n_envs expects an int, got 'eight'"),
        (NavConfig, ["--steps", "2.5"], "--steps 2.5: steps expects an int, got '2.5'"),
        (
            NavConfig,
            ["--set", "normalize_advantage=maybe"],
            "--set normalize_advantage=maybe: normalize_advantage expects true or false, got "
            "'maybe'",
        ),
        (
            NavConfig,
            ["--max-cost", "far"],
            "--max-cost far: max_cost expects a float or none, got 'far'",
        ),
        (
            HumanoidConfig,
            ["--net-arch", "256", "x"],
            "--net-arch 256 x: net_arch expects a comma-separated list of ints, got '256,x'",
        ),
        (
            HumanoidConfig,
            ["--set", "buffer_size=lots"],
            "--set buffer_size=lots: buffer_size expects an int or none, got 'lots'",
        ),
        (
            NavConfig,
            ["--set", "ent_coef_schedule=[[0, a]]"],
            "--set ent_coef_schedule=[[0, a]]: ent_coef_schedule expects a comma-separated list "
            "of bracketed lists of floats or none, got '[[0, a]]'",
        ),
        (
            NavConfig,
            ["--set", "ent_coef_schedule=[[0, 1]"],
            "--set ent_coef_schedule=[[0, 1]: ent_coef_schedule expects a comma-separated list "
            "of bracketed lists of floats or none, got '[[0, 1]'",
        ),
        (
            HumanoidConfig,
            ["--reward-options", "gamma"],
            "--reward-options gamma: reward_options expects KEY=VALUE pairs (comma-separated) "
            "with values, got 'gamma'",
        ),
        (
            Toy,
            ["--set", "mode=medium"],
            "--set mode=medium: mode expects one of fast, slow, got 'medium'",
        ),
    ],
)
def test_a_bad_value_is_one_line_naming_field_and_type(config_class, argv, message):
    with pytest.raises(UsageError) as error:
        build(config_class, argv)
    assert str(error.value) == message
    assert "\n" not in str(error.value)


def test_a_bad_choice_of_a_literal_flag_is_argparses_error(capsys):
    with pytest.raises(SystemExit):
        build(Toy, ["--mode", "medium"])
    assert "invalid choice: 'medium'" in capsys.readouterr().err


def test_unknown_set_fields_name_close_matches():
    with pytest.raises(
        UsageError, match=r"^--set ent_coeff=0.1: NavConfig has no field ent_coeff; "
    ):
        build(NavConfig, ["--set", "ent_coeff=0.1"])
    with pytest.raises(UsageError, match="did you mean ent_coef, "):
        build(NavConfig, ["--set", "ent_coeff=0.1"])
    with pytest.raises(UsageError, match=r"has no field zzz; fields: demo, reward, seed, "):
        build(NavConfig, ["--set", "zzz=1"])
    with pytest.raises(UsageError, match=r"^--set expects FIELD=VALUE, got 'ent_coef'$"):
        build(NavConfig, ["--set", "ent_coef"])
    assert build(NavConfig, ["--set", "ent-coef=0.5"]).ent_coef == 0.5  # dashes are fine


def test_post_init_errors_pass_through_as_usage_errors():
    with pytest.raises(UsageError, match=r"^steps must be >= 1, got 0\.$"):
        build(NavConfig, ["--steps", "0"])
    with pytest.raises(UsageError, match=r"^count must be >= 0, got -1\.$"):  # a ValueError
        build(Toy, ["--set", "count=-1"])
    with pytest.raises(UsageError, match=r"^task: "):
        build(HumanoidConfig, ["--task", "no-such-task"])


def test_every_value_is_parsed_before_the_config_is_built():
    # the bad value comes last: its error, not the first value's __post_init__ error
    with pytest.raises(UsageError, match="n_envs expects an int"):
        build(NavConfig, ["--steps", "0", "--n-envs", "x"])


def test_the_last_value_wins_and_dicts_add_keys():
    assert build(NavConfig, ["--ent-coef", "0.1", "--set", "ent_coef=0.2"]).ent_coef == 0.2
    assert build(NavConfig, ["--set", "ent_coef=0.2", "--ent-coef", "0.1"]).ent_coef == 0.1
    assert not build(NavConfig, ["--block-revisits", "--no-block-revisits"]).block_revisits
    argv = ["--reward-options", "gamma=1", "--reward-options", "bonus=any-change"]
    config = build(NavConfig, [*argv, "--set", "reward_options=gamma=2"])
    assert config.reward_options == {"gamma": 2, "bonus": "any-change"}


def test_exclude_fixed_and_defaults():
    parser_options = {"exclude": ("demo",)}
    with pytest.raises(SystemExit):
        build(NavConfig, ["--demo", "variable-pace"], parser_options=parser_options)
    with pytest.raises(UsageError, match=r"^--set demo=x: this command sets demo itself$"):
        build(NavConfig, ["--set", "demo=x"], parser_options=parser_options)
    fixed = {"demo": "variable-pace"}
    config = build(NavConfig, ["--steps", "5000"], parser_options=parser_options, fixed=fixed)
    assert config == NavConfig(demo="variable-pace", steps=5000)
    with pytest.raises(UsageError, match="this command sets demo itself"):  # fixed: no --set
        build(NavConfig, ["--set", "demo=constant-pace"], fixed=fixed)
    preset = {"observation": "release", "steps": 50_000}  # a preset under the command line
    config = build(NavConfig, ["--steps", "60000"], defaults=preset)
    assert config == NavConfig(observation="release", steps=60_000)
    with pytest.raises(ValueError, match="no field of NavConfig"):
        build(NavConfig, [], defaults={"nope": 1})
    with pytest.raises(ValueError, match="exclude names no field"):
        parser_for(NavConfig, exclude=("nope",))


def test_given_fields_are_typed_and_only_the_given_ones():
    args = parser_for(HumanoidConfig).parse_args(["--steps", "5e5", "--set", "encoder=none"])
    assert given_fields(HumanoidConfig, args) == {"steps": 500_000, "encoder": None}


def test_subcommands_and_groups():
    parser = argparse.ArgumentParser(prog="test")
    sub = parser.add_subparsers(dest="env", required=True)
    add_config_arguments(sub.add_parser("nav"), NavConfig, group_title="NavConfig")
    add_config_arguments(sub.add_parser("humanoid"), HumanoidConfig)
    args = parser.parse_args(["nav", "--steps", "5000", "--set", "seed=1"])
    assert config_from_args(NavConfig, args) == NavConfig(steps=5000, seed=1)
    args = parser.parse_args(["humanoid", "--steps", "5000"])
    assert config_from_args(HumanoidConfig, args) == HumanoidConfig(steps=5000)
    with pytest.raises(TypeError, match="no parser given add_config_arguments"):
        config_from_args(NavConfig, args)


def test_unsupported_hints_fail_when_the_parser_is_built():
    @dataclass
    class Pair:
        pair: tuple[int, int] = (1, 2)

    @dataclass
    class Either:
        either: int | str = 1

    for config_class in (Pair, Either):
        with pytest.raises(TypeError, match="unsupported type hint"):
            parser_for(config_class)


def actions(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {action.dest: action for action in parser._actions}


def test_help_is_the_docstring_text_and_the_dataclass_default():
    docs = field_docs(Toy)
    assert docs["count"] == "how many (3 by default)."
    assert docs["rate"] == docs["scale"] == "two floats."
    assert docs["name"] == "a name, see NavConfig."
    assert "undocumented" not in docs and "not an attribute" not in str(docs)
    toy = actions(parser_for(Toy))
    assert toy["count"].help == "how many (3 by default). (default: 3)"
    assert toy["flag"].help == "a switch with 100%% coverage. (default: false)"
    assert toy["sizes"].help == "layer sizes. (default: 1,2)"
    assert toy["undocumented"].help == "(default: 0)"
    assert toy["mode"].choices == ["fast", "slow"]

    humanoid = actions(parser_for(HumanoidConfig))
    assert humanoid["tau"].help == humanoid["gamma"].help.replace("0.99", "0.005")
    assert humanoid["tau"].help == "SAC settings. (default: 0.005)"
    assert humanoid["buffer_size"].help == (
        "replay capacity; None = min(1e6, steps), which changes nothing (the buffer never holds "
        "more than steps transitions) and keeps checkpoints small; a run resumed with a larger "
        "steps grows its reloaded buffer to the same rule. (default: none)"
    )
    assert humanoid["net_arch"].help == "SAC settings. (default: 256,256)"
    nav = actions(parser_for(NavConfig))
    assert nav["normalize_advantage"].help == "PPO settings. (default: true)"
    assert nav["ent_coef_schedule"].help == (
        "optional piecewise-constant entropy weight over training, [[fraction, ent_coef], ...] "
        "with fractions of steps starting at 0 (e.g. [[0, 0.1], [0.6, 0.02]]); replaces "
        "ent_coef when given. (default: none)"
    )
    assert nav["reward_options"].help == (
        "further sequence_reward options (e.g. gamma). (default: {})"
    )


@pytest.mark.parametrize("config_class", [Toy, HumanoidConfig, NavConfig])
def test_every_default_in_the_help_reads_back_as_the_dataclass_default(config_class):
    parser = parser_for(config_class)
    parser.format_help()  # no stray % in the help
    hints = get_type_hints(config_class)
    by_dest = actions(parser)
    for f in dataclasses.fields(config_class):
        shown = re.search(r"\(default: ([^()]*)\)$", by_dest[f.name].help)[1]
        default = f.default_factory() if f.default is dataclasses.MISSING else f.default
        assert parse_value(shown, hints[f.name], name=f.name) == default, f.name


@pytest.mark.parametrize("config_class", [HumanoidConfig, NavConfig])
def test_every_real_field_is_documented(config_class):
    docs = field_docs(config_class)
    assert all(docs.get(f.name) for f in dataclasses.fields(config_class))
