"""The package's layer map, checked on every import: top-level ones, those inside functions and
``"module:function"`` strings alike. The layers stack one way, from the ground up; a module may
import its own layer and those below it, never one above. The env packages sit above the core
they use, and nothing outside them imports one."""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "seqreward"

# From the ground up. A module belongs to the longest prefix listed.
LAYERS = (
    ("seqreward.errors", "seqreward.io", "seqreward._validation"),
    ("seqreward.distance", "seqreward.matching", "seqreward.rewards"),
    ("seqreward.integration", "seqreward.evaluation", "seqreward.visual"),
    ("seqreward.training", "seqreward.diagnosis", "seqreward"),  # seqreward: the public API
    ("seqreward.registry",),
    (
        "seqreward.experiments",
        "seqreward.config_cli",
        "seqreward.cli_checks",
        "seqreward.showcase",
    ),
    ("seqreward.envs",),  # each env package, above the commands it may use
    ("seqreward.cli",),
)
# The registry's entry-point group is named after the env packages' folder; it is not an import.
NOT_IMPORTS = {"seqreward.envs"}
MODULE_STRING = re.compile(r"(seqreward(?:\.\w+)+)(?::\w+)?")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> int:
    best, layer = -1, None
    for k, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, layer = len(prefix), k
    assert layer is not None, f"{module} is in no layer; add it to LAYERS"
    return layer


def references(path: Path) -> set[str]:
    """Every seqreward module ``path`` imports (anywhere) or names in a module string."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "seqreward"}
        elif isinstance(node, ast.ImportFrom) and node.module:
            assert node.level == 0, f"{path}: relative import of {node.module}"
            if node.module.split(".")[0] == "seqreward":
                found.add(node.module)
                # `from seqreward.envs import nav` imports the module seqreward.envs.nav
                found |= {f"{node.module}.{a.name}" for a in node.names if a.name[0].islower()}
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = MODULE_STRING.fullmatch(node.value)
            if match and match.group(1) not in NOT_IMPORTS:
                found.add(match.group(1))
    return found


def existing(module: str) -> str:
    """The longest prefix of ``module`` that is a module of the package (``a.b.Name`` -> a.b)."""
    parts = module.split(".")
    while len(parts) > 1:
        path = PACKAGE.parent.joinpath(*parts)
        if path.with_suffix(".py").is_file() or (path / "__init__.py").is_file():
            return ".".join(parts)
        parts.pop()
    return "seqreward"


def env_package(module: str) -> str | None:
    parts = module.split(".")
    return ".".join(parts[:3]) if parts[:2] == ["seqreward", "envs"] and len(parts) > 2 else None


def import_map() -> dict[str, set[str]]:
    edges = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = module_name(path)
        edges[name] = {existing(m) for m in references(path)} - {name}
    return edges


def test_no_module_imports_a_layer_above_its_own():
    upward = [
        f"{source} (layer {layer_of(source)}) -> {target} (layer {layer_of(target)})"
        for source, targets in import_map().items()
        for target in sorted(targets)
        if layer_of(target) > layer_of(source)
    ]
    assert upward == []


def test_nothing_outside_an_env_package_imports_it():
    crossing = [
        f"{source} -> {target}"
        for source, targets in import_map().items()
        for target in sorted(targets)
        if env_package(target) and env_package(target) != env_package(source)
    ]
    assert crossing == []


def test_the_import_map_has_no_circle_between_packages_or_layers():
    """Modules of one folder may lean on each other; folders may not (registry <-> training was
    the one circle)."""

    def folder(module: str) -> str:
        return env_package(module) or ".".join(module.split(".")[:2])

    graph: dict[str, set[str]] = {}
    for source, targets in import_map().items():
        graph.setdefault(folder(source), set()).update(
            folder(t) for t in targets if folder(t) != folder(source)
        )
    graph.pop("seqreward", None)  # the public API re-exports the layers below it

    def cycle_from(start: str, node: str, seen: tuple[str, ...]) -> tuple[str, ...] | None:
        for nxt in sorted(graph.get(node, ())):
            if nxt == start:
                return (*seen, nxt)
            if nxt not in seen and nxt != "seqreward":
                found = cycle_from(start, nxt, (*seen, nxt))
                if found:
                    return found
        return None

    circles = [" -> ".join(c) for s in sorted(graph) if (c := cycle_from(s, s, (s,)))]
    assert circles == []


def test_no_file_under_training_or_experiments_is_named_after_an_env():
    envs = [p.name for p in (PACKAGE / "envs").iterdir() if (p / "__init__.py").is_file()]
    assert sorted(envs) == ["humanoid", "metaworld", "nav"]
    named = [
        str(p.relative_to(PACKAGE))
        for folder in ("training", "experiments", "evaluation", "diagnosis")
        for p in (PACKAGE / folder).rglob("*.py")
        if any(env in p.stem for env in (*envs, "gridnav", "figure6", "fidelity"))
    ]
    assert named == []


@pytest.mark.parametrize("bad", ["from seqreward.cli import main", "'seqreward.cli:main'"])
def test_the_scan_sees_lazy_imports_and_module_strings(tmp_path, bad):
    """The check itself: an import inside a function and a module string both count."""
    source = tmp_path / "probe.py"
    source.write_text(f"def hook():\n    {bad}\n")
    assert existing(next(iter(references(source)))) == "seqreward.cli"
    assert layer_of("seqreward.cli") > layer_of("seqreward.training.run")


def test_the_report_names_no_env():
    report = "".join(
        p.read_text().lower() for p in (PACKAGE / "experiments" / "report").glob("*.py")
    )
    for word in (
        "nav",
        "humanoid",
        "metaworld",
        "meta-world",
        "torso",
        "standing",
        "fig. ",
        "fig7",
    ):
        assert word not in report, word


def test_files_hold_one_concern_each():
    """No file in src/ or scripts/ over 500 lines (the command line's: 400); each shared check
    and reader is defined once; no docstring cites a file outside the repository."""
    root = PACKAGE.parents[1]
    files = [*PACKAGE.rglob("*.py"), *(root / "scripts").rglob("*.py")]
    long = {
        str(p.relative_to(root)): n for p in files if (n := len(p.read_text().splitlines())) > 500
    }
    assert long == {}
    assert len((PACKAGE / "cli.py").read_text().splitlines()) <= 400
    sources = {p: p.read_text() for p in PACKAGE.rglob("*.py")}
    assert sum(text.count("valid rewards are") for text in sources.values()) == 1
    assert sum(text.count("def read_csv_rows(") for text in sources.values()) == 1
    assert [p.name for p, text in sources.items() if "REFERENCE-FACTS" in text] == []
