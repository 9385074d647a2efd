"""No dead functions: every function and class the package defines is named somewhere else in
the repository (called, imported, subclassed, or named in a ``"module:function"`` string),
found by an AST scan of src, tests, scripts, examples and benchmarks. Docstrings do not count:
a function only documented is dead."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("src", "tests", "scripts", "examples", "benchmarks")
# Called by the libraries we subclass (SB3, gymnasium, torch, importlib), never by our name.
FRAMEWORK_HOOKS = {
    "forward",
    "reset",
    "step",
    "render",
    "close",
    "train",
    "seed",
    "find_spec",
    "exec_module",
    "create_module",
    "step_wait",
    "step_async",
    "_on_step",
    "_on_rollout_start",
    "_on_rollout_end",
    "_on_training_start",
    "_setup_model",
    "_sample_action",
    "_get_samples",
    "_excluded_save_params",
}


def definitions(package: Path) -> dict[str, list[str]]:
    """``{name: [file:line, ...]}`` of every function, method and class under ``package``."""
    found: dict[str, list[str]] = {}
    for path in sorted(package.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                if not node.name.startswith("__"):
                    found.setdefault(node.name, []).append(f"{path.name}:{node.lineno}")
    return found


def references(roots: list[Path]) -> set[str]:
    """Every name the code under ``roots`` uses: names, attributes, imported names and strings
    that are an identifier or a ``"module:function"`` reference."""
    used: set[str] = set()
    for root in roots:
        for path in root.rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.Name):
                    used.add(node.id)
                elif isinstance(node, ast.Attribute):
                    used.add(node.attr)
                elif isinstance(node, ast.alias):
                    used.add(node.name.rsplit(".", 1)[-1])
                elif isinstance(node, ast.Constant) and isinstance(node.value, str):
                    if re.fullmatch(r"[\w.]+:\w+", node.value):
                        used.add(node.value.rsplit(":", 1)[1])
                    elif node.value.isidentifier():
                        used.add(node.value)
    return used


def dead(package: Path, roots: list[Path]) -> dict[str, list[str]]:
    used = references(roots)
    return {
        name: where
        for name, where in definitions(package).items()
        if name not in used and name not in FRAMEWORK_HOOKS
    }


def test_every_function_of_the_package_is_referenced():
    package = ROOT / "src" / "seqreward"
    assert dead(package, [ROOT / folder for folder in SCANNED if (ROOT / folder).is_dir()]) == {}


def test_the_scan_finds_a_function_only_its_docstring_names(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "a.py").write_text(
        'def used():\n    """used() and unused() are documented."""\n\n\n'
        "def unused():\n    return used()\n\n\nHOOK = 'pkg.a:hooked'\n\n\ndef hooked():\n"
        "    pass\n"
    )
    assert dead(package, [tmp_path]) == {"unused": ["a.py:5"]}
