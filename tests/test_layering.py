"""The house: no import circles, no import from a lower layer to a higher one, small modules, SQL in one place.

The layers are those of ``../shared/docs/architecture.md`` (the README's "Layout" says where the
tree differs and why). Every import counts, also those inside functions: a lazy import is still
a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "lfo"

#: Each package's rank: a module may import its own package and packages of lower rank only.
RANKS = {
    "utils": 0, "core": 1, "capture": 2, "sim2d": 2, "features": 3, "sim3d": 3, "models": 4, "synth": 4,
    "envs": 5, "agents": 6, "evaluate": 7, "review": 8, "pipeline": 9,
}
MAX_LINES = 600


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def is_entry_point(name: str) -> bool:
    """``python -m lfo.<command>`` modules: lfo/<command>.py, any __main__, and the old name of lfo.synth."""
    parts = name.split(".")
    return (len(parts) == 2 and not (PACKAGE / parts[1]).is_dir()) or parts[-1] == "__main__" \
        or name == "lfo.capture.synth"


def package_of(name: str) -> str:
    return name.split(".")[1]


def imports_of(name: str) -> set[str]:
    """The lfo modules ``name`` imports (``from a.b import c`` counts a.b.c where that is a module)."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    base = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:
                mod = ".".join(base.split(".")[: len(base.split(".")) - node.level + 1] + ([mod] if mod else []))
            for alias in node.names:
                found.add(f"{mod}.{alias.name}" if f"{mod}.{alias.name}" in MODULES else mod)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: imports_of(name) for name in MODULES}


def test_every_package_has_a_rank():
    packages = {package_of(n) for n in MODULES if not is_entry_point(n) and n != "lfo"}
    assert packages <= set(RANKS), f"packages without a layer: {sorted(packages - set(RANKS))}"


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """``importer -> imported`` for every import of an equal or higher layer, or of an entry point."""
    bad = []
    for name, targets in graph.items():
        if is_entry_point(name) or name == "lfo":
            continue
        for t in targets:
            if t == "lfo" or package_of(t) == package_of(name):
                continue
            if is_entry_point(t) or RANKS[package_of(t)] >= RANKS[package_of(name)]:
                bad.append(f"{name} -> {t}")
    return sorted(bad)


def circles(graph: dict[str, set[str]]) -> list[str]:
    """Every import circle found by a depth-first search (one per back edge)."""
    state: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for t in sorted(graph[n]):
            if state.get(t) == 1:
                found.append(" -> ".join(stack[stack.index(t):] + [t]))
            elif t not in state:
                visit(t)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    return found


def test_no_import_from_a_lower_layer_to_a_higher_one():
    bad = upward_imports(GRAPH)
    assert not bad, "imports against the layering:\n" + "\n".join(bad)


def test_nothing_imports_an_entry_point():
    bad = [f"{n} -> {t}" for n, ts in GRAPH.items() for t in ts if is_entry_point(t)]
    assert not bad, "\n".join(bad)


def test_no_import_circle():
    found = circles(GRAPH)
    assert not found, "import circles:\n" + "\n".join(found)


def test_the_checks_find_a_planted_upward_import_and_circle():
    graph = {k: set(v) for k, v in GRAPH.items()}
    graph["lfo.core.actions"].add("lfo.models.progress")
    assert "lfo.core.actions -> lfo.models.progress" in upward_imports(graph)
    graph["lfo.agents.scoring"].add("lfo.agents.base")  # base imports scoring: a circle inside one package
    assert any("lfo.agents.base" in c and "lfo.agents.scoring" in c for c in circles(graph))


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_is_one_idea(name):
    lines = MODULES[name].read_text(encoding="utf-8").count("\n")
    assert lines <= MAX_LINES, f"{MODULES[name]}: {lines} lines (at most {MAX_LINES}: split it)"


def test_sql_is_written_in_one_module():
    """Only lfo/review/sql.py executes SQL (the schema's migrations are data in lfo/review/db.py)."""
    bad = []
    for name, path in MODULES.items():
        if name == "lfo.review.sql":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", None) in ("execute", "executemany",
                                                                                   "executescript"):
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}")
    assert not bad, "SQL executed outside lfo/review/sql.py: " + ", ".join(bad)
