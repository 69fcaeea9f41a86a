"""The package's shape: no import cycle, no private name imported across modules, small
planning modules and functions."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "pianohand"
PLAN = SRC / "plan"
LONGEST_FUNCTION = 60  # lines, in plan/
LONGEST_MODULE = 300  # lines, in plan/


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imported(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Every module of the package that ``module`` imports, anywhere in it (inside
    functions too), or names as a string (modules loaded by name on first use)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
                base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
            out |= {f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names}
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("pianohand."):
            out.add(node.value)
    return {m for m in out if m in modules and m != module}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (as the modules along it), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return path[path.index(n) :] + [n]
            if n not in state and (found := visit(n)):
                return found
        state[m] = 2
        path.pop()
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_the_cycle_finder_finds_cycles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_module_imports_itself_back():
    modules = _modules()
    graph = {m: _imported(m, p, modules) for m, p in modules.items()}
    assert graph["pianohand.plan.planner"] >= {"pianohand.plan.build", "pianohand.plan.reference"}
    assert "pianohand.scene" in graph["pianohand"]  # loaded by name on first use, and still seen
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_no_private_name_is_imported_from_another_module():
    offenders = []
    for path in [*SRC.rglob("*.py"), *(ROOT / "tests").glob("*.py"), *(ROOT / "scripts").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pianohand"):
                names = [a.name for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
                offenders += [f"{path.relative_to(ROOT)}: {node.module}.{n}" for n in names]
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                private = [
                    m for m in mods if m.startswith("pianohand") and any(p.startswith("_") for p in m.split("."))
                ]
                offenders += [f"{path.relative_to(ROOT)}: {m}" for m in private]
    assert offenders == []


def test_planning_modules_and_their_functions_stay_small():
    long = []
    for path in PLAN.glob("*.py"):
        text = path.read_text()
        if len(text.splitlines()) > LONGEST_MODULE:
            long.append(f"{path.name}: {len(text.splitlines())} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > LONGEST_FUNCTION:
                    long.append(f"{path.name}: {node.name} {lines} lines")
    assert long == []


def _third_party(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level:
            out.add((node.module or "").split(".")[0])
    return out - {"pianohand"}


def test_timing_and_scheduling_are_pure_numpy():
    """What plan.tempo and plan.schedule import, and what that imports in turn, needs
    neither MuJoCo, mink nor torch (the packages Python runs on the way, pianohand.plan's
    own among them, aside: they are what the import names, not what it needs)."""
    modules = _modules()
    for start in ("pianohand.plan.tempo", "pianohand.plan.schedule"):
        seen, todo = set(), [start]
        while todo:
            m = todo.pop()
            if m not in seen:
                seen.add(m)
                todo += _imported(m, modules[m], modules)
        heavy = {m: _third_party(modules[m]) & {"mujoco", "mink", "torch"} for m in seen}
        assert {m: h for m, h in heavy.items() if h} == {}, start
        assert "pianohand.plan.types" in seen
