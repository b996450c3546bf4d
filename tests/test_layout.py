"""The layout rules (README and docs/development.md), read from the source: what may import what, no import circle, no
function-level import that hides one, modules and functions of a readable length, and every layer holding its own
kind of code (chapter tasks in the chapters, data sets outside the environments)."""

import ast
from pathlib import Path

from tests.conftest import ROOT

PACKAGES = ("harness", "agents", "envs", "imagedata", "reproductions")
MAX_LINES = 650  # "about 600": the longest module today is envs/panda/pick_place.py
# who may not import whom, anywhere in a module (top level or inside a function)
# (the image data sets are read by the chapter tasks and the tests; they import nothing of the project)
FORBIDDEN = {"envs": ("harness", "reproductions"), "agents": ("harness", "reproductions"), "harness": ("reproductions",),
             "imagedata": ("harness", "reproductions", "agents", "envs")}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _resolve(name: str, node: ast.ImportFrom | ast.Import, is_package: bool) -> list[str]:
    """The project modules an import statement of module ``name`` names."""
    if isinstance(node, ast.Import):
        targets = [a.name for a in node.names]
    else:
        base = node.module or ""
        if node.level:
            here = name.split(".") if is_package else name.split(".")[:-1]
            here = here[: len(here) - (node.level - 1)]
            base = ".".join(here + ([base] if base else []))
        # "from pkg import mod" names a module when pkg.mod is one
        targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
    found = []
    for t in targets:
        while t and t not in MODULES and "." in t:
            t = t.rsplit(".", 1)[0]
        if t in MODULES and t != name:
            found.append(t)
    return found


def _imports() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    top, inner = {m: set() for m in MODULES}, {m: set() for m in MODULES}
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        top_level = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                (top if id(node) in top_level else inner)[name].update(_resolve(name, node, path.name == "__init__.py"))
    return top, inner


TOP, INNER = _imports()


def _reaches(graph: dict[str, set[str]], start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m == goal:
            return True
        if m not in seen:
            seen.add(m)
            todo.extend(graph[m])
    return False


def test_the_import_graph_is_read():
    # a check that reads nothing passes anything: these edges exist
    assert "harness.algorithms" in TOP["harness.config"]
    assert "envs.panda.fk" in TOP["envs.panda.ik"]


def test_no_import_circle_among_module_level_imports():
    circles = sorted(f"{a} -> {b}" for a in TOP for b in TOP[a] if _reaches(TOP, b, a))
    assert not circles, f"modules that import each other, directly or round about: {circles}"


def test_no_function_level_import_hides_a_circle():
    hidden = sorted(f"{a} -> {b}" for a in INNER for b in INNER[a] if _reaches(TOP, b, a))
    assert not hidden, f"imports inside functions that a module-level import would turn into a circle: {hidden}"


def test_envs_and_agents_never_import_the_harness_and_the_harness_never_a_chapter():
    bad = sorted(f"{a} -> {b}" for graph in (TOP, INNER) for a in graph for b in graph[a]
                 if b.split(".")[0] in FORBIDDEN.get(a.split(".")[0], ()))
    assert not bad, f"imports that docs/development.md's layout rules forbid: {bad}"


def test_no_module_is_longer_than_about_600_lines():
    long = {str(p.relative_to(ROOT)): n for p in MODULES.values() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines, to split by what they hold: {long}"


def test_the_peers_never_import_c_dsac():
    """DSAC-T and SQL share C-DSAC's Gaussian critic through agents.gaussian_critic, never through
    agents.cdsac: changing the thesis's method must not silently change its peers."""
    bad = sorted(f"{a} -> {b}" for graph in (TOP, INNER) for a in graph for b in graph[a]
                 if a.startswith(("agents.dsact", "agents.sql")) and b.startswith("agents.cdsac"))
    assert not bad, bad
    assert "agents.gaussian_critic" in TOP["agents.dsact.policies"]


# ------------------------------------------------------------------------------------ the layers

MAX_FUNCTION_LINES = 100  # in the library layers: a longer function is split into its steps
LIBRARY_LAYERS = ("agents", "envs", "imagedata", "harness")


def _functions(prefixes: tuple[str, ...]) -> dict[str, int]:
    """``module:qualified.name`` -> lines (def to last line, docstring included) of every function."""
    out = {}

    def visit(module: str, node: ast.AST, scope: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                out[f"{module}:{scope}{child.name}"] = child.end_lineno - child.lineno + 1
                visit(module, child, f"{scope}{child.name}.")
            elif isinstance(child, ast.ClassDef):
                visit(module, child, f"{scope}{child.name}.")

    for name, path in MODULES.items():
        if name.startswith(prefixes):
            visit(name, ast.parse(path.read_text(), filename=str(path)), "")
    return out


def _task_entries(module: str) -> list[str]:
    """The harness tasks a module defines: a top-level function of the one argument ``ctx`` (the harness's
    TaskContext, see harness/task.py), or a ``<function>.params_class = ...`` assignment."""
    tree = ast.parse(MODULES[module].read_text())
    found = [n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
             and [a.arg for a in n.args.posonlyargs + n.args.args] == ["ctx"]]
    found += [t.value.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets
              if isinstance(t, ast.Attribute) and t.attr == "params_class" and isinstance(t.value, ast.Name)]
    return sorted(set(found))


def test_no_function_in_the_library_layers_is_longer_than_100_lines():
    lengths = _functions(tuple(f"{p}." for p in LIBRARY_LAYERS) + LIBRARY_LAYERS)
    assert max(lengths.values()) > 50  # the check reads the functions
    long = {f: n for f, n in lengths.items() if n > MAX_FUNCTION_LINES}
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines, to split into their steps: {long}"


def test_chapter_tasks_live_in_their_chapters_not_in_agents_or_envs():
    assert _task_entries("reproductions.ch6.task") == ["run"]  # the check finds a task where there is one
    tasks = {m: found for m in MODULES if m.split(".")[0] in ("agents", "envs", "imagedata") and (found := _task_entries(m))}
    assert not tasks, f"harness tasks (run(ctx)) in the algorithm or environment layers: {tasks}"


def test_data_sets_are_not_environments():
    in_envs = sorted(m for m in MODULES if m.startswith("envs.") and "datasets" in m.split("."))
    assert not in_envs and not (ROOT / "envs" / "datasets").exists(), in_envs
    assert "imagedata.binary" in MODULES
