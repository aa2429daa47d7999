"""The package layering of docs/architecture.md, read from the code's own imports.

Layers, from the bottom: ``aibo_common`` (no MuJoCo, no Gymnasium) < ``assets`` < ``envs`` <
``fuzzy_agent`` < ``baselines.harness`` < ``baselines.sb3`` < ``baselines`` (agents and
commands) < ``course``. A module may import its own layer or lower ones only, so there is
no import circle between layers; inside a layer, no circle between modules either.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import warnings
from importlib import import_module
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LAYERS = (
    "aibo_common", "assets", "envs", "fuzzy_agent", "baselines.harness", "baselines.sb3",
    "baselines", "course",
)  # fmt: skip
DEPRECATED_ALIASES = {
    "envs.spec": "aibo_common.spec", "envs.task": "aibo_common.task",
    "envs.files": "aibo_common.files", "envs.locks": "aibo_common.locks",
    "envs.processes": "aibo_common.processes", "envs.ray_cluster": "aibo_common.ray_cluster",
    "baselines.experiment": "baselines.harness.jobs", "baselines.ray_backend": "baselines.harness.ray_backend",
    "baselines.stats": "baselines.harness.stats", "baselines.report": "baselines.harness.report",
    "baselines.cli": "baselines.harness.cli", "baselines.algos": "baselines.sb3.algos",
    "baselines.hyperparams": "baselines.sb3.hyperparams", "baselines.wrappers": "baselines.sb3.wrappers",
    "baselines.extractors": "baselines.sb3.extractors", "baselines.model_files": "baselines.sb3.model_files",
    "baselines.periodic": "baselines.sb3.periodic", "baselines.selection": "baselines.sb3.selection",
}  # fmt: skip
"""The module paths of 0.1 that 0.2 keeps as warning aliases (removed in 0.3.0)."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _layer(module: str) -> int | None:
    best = None
    for index, layer in enumerate(LAYERS):
        inside = module == layer or module.startswith(layer + ".")
        if inside and (best is None or len(layer) > len(LAYERS[best])):
            best = index
    return best


def _project_modules() -> dict[str, Path]:
    modules = {}
    for top in ("aibo_common", "assets", "envs", "fuzzy_agent", "baselines", "course"):
        for path in sorted((REPO / top).rglob("*.py")):
            name = _module_name(path)
            if name not in DEPRECATED_ALIASES:
                modules[name] = path
    return modules


def _imports(path: Path, module: str, in_functions: bool = True) -> set[str]:
    """Project modules ``path`` imports at run time (``TYPE_CHECKING`` blocks excluded).

    ``in_functions=False``: only what importing the module runs (an import inside a
    function body is deferred until the call).
    """
    tree = ast.parse(path.read_text())
    found: set[str] = set()
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]

    def visit(nodes: list[ast.stmt]) -> None:
        for node in nodes:
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                visit(node.orelse)
                continue
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(
                        package.split(".")[: len(package.split(".")) - node.level + 1]
                        + ([base] if base else [])
                    )
                found.add(base)
                found.update(f"{base}.{alias.name}" for alias in node.names)
            if not in_functions and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for field in ("body", "orelse", "finalbody", "handlers"):
                visit([n for n in getattr(node, field, []) if isinstance(n, ast.stmt)])
            for handler in getattr(node, "handlers", []):
                visit(handler.body)

    visit(tree.body)
    return {name for name in found if _layer(name) is not None}


def test_every_import_goes_down_the_layers() -> None:
    upward = []
    for module, path in _project_modules().items():
        own = _layer(module)
        assert own is not None, module
        for imported in _imports(path, module):
            if imported in DEPRECATED_ALIASES:
                upward.append(f"{module} imports the deprecated alias {imported}")
            elif _layer(imported) > own:  # type: ignore[operator]
                upward.append(
                    f"{module} ({LAYERS[own]}) imports {imported} ({LAYERS[_layer(imported)]})"
                )  # type: ignore[index]
    assert upward == []


def test_no_import_circle_between_modules() -> None:
    modules = _project_modules()
    # Importing a module imports its packages first: an edge to one's own package is none.
    graph = {
        m: {
            i
            for i in _imports(p, m, in_functions=False)
            if i in modules and i != m and not m.startswith(i + ".")
        }
        for m, p in modules.items()
    }
    # A depth-first search: an edge back to a module on the current path closes a circle.
    state: dict[str, int] = {}
    circles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                circles.append(" -> ".join([*stack[stack.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert circles == []


def test_the_contract_imports_neither_mujoco_nor_gymnasium() -> None:
    code = (
        "import sys, aibo_common.spec, aibo_common.task, aibo_common.validation, "
        "aibo_common.files, aibo_common.locks, aibo_common.processes; "
        "print(sorted(m for m in ('mujoco', 'gymnasium', 'torch') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("old", sorted(DEPRECATED_ALIASES))
def test_old_module_paths_still_import_and_warn(old: str) -> None:
    new = DEPRECATED_ALIASES[old]
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=rf"{old} moved to {new}"):
        alias = import_module(old)
    target = import_module(new)
    exported = getattr(target, "__all__", [n for n in vars(target) if not n.startswith("_")])
    assert exported and all(getattr(alias, n) is getattr(target, n) for n in exported)


@pytest.mark.parametrize(
    ("module", "name", "new"),
    [
        ("baselines.train", "load_policy", "baselines.sb3.policy"),
        ("baselines.train", "make_policy", "baselines.sb3.policy"),
        ("baselines.train", "class_entries", "baselines.sb3.training"),
        ("baselines.train", "HeldOutEvalCallback", "baselines.sb3.evaluation"),
        ("baselines.agents", "check_training_seed", "baselines.harness.contract"),
        ("baselines.sweep", "tune_trial", "baselines.harness.tune"),
    ],
)
def test_names_that_left_a_module_still_resolve_and_warn(module: str, name: str, new: str) -> None:
    with pytest.warns(DeprecationWarning, match=rf"{module}.{name} moved to {new}.{name}"):
        value = getattr(import_module(module), name)
    assert value is getattr(import_module(new), name)
    with warnings.catch_warnings(), pytest.raises(AttributeError, match="no attribute 'nothing'"):
        warnings.simplefilter("error")
        _ = import_module(module).nothing
