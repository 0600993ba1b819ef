"""The package's shape, checked on the source: no import cycle anywhere inside ``designspace``
(function-level imports included), the rooms of ``identify`` importing only downwards, and no
module or function too long to read."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "designspace"

# identify's rooms, lowest first: a room imports only from rooms before it
IDENTIFY_ROOMS = ("data", "model", "results", "methods", "simulation")
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 120


def _module_name(path: Path, root: Path) -> str:
    return ".".join(path.relative_to(root).with_suffix("").parts).removesuffix(".__init__")


def _type_checking_lines(tree) -> set[int]:
    """Lines inside ``if TYPE_CHECKING:`` blocks (annotations only, never run)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            out.update(range(node.lineno, node.end_lineno + 1))
    return out


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module -> the ``designspace`` modules it imports, at any level of the code."""
    mods = {_module_name(p, root): p for p in (root / "designspace").rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for mod, path in mods.items():
        package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
        tree = ast.parse(path.read_text())
        skip = _type_checking_lines(tree)
        for node in ast.walk(tree):
            if getattr(node, "lineno", 0) in skip:
                continue
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = package.split(".")
                    base = parts[: len(parts) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [target, *subs]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            for t in targets:
                # a module's own packages are initialised before it: no edge to them
                if t in mods and t != mod and not mod.startswith(t + "."):
                    graph[mod].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = 0
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_no_import_cycle_inside_designspace():
    assert cycles(import_graph()) == []


def test_the_cycle_check_finds_a_cycle_through_a_function_level_import(tmp_path):
    pkg = tmp_path / "designspace" / "sub"
    pkg.mkdir(parents=True)
    (tmp_path / "designspace" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("def f():\n    from .a import g\n")
    (pkg / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import f\n"
    )
    assert cycles(import_graph(tmp_path)) == [["designspace.sub.a", "designspace.sub.b"]]


def test_identify_rooms_import_only_downwards():
    bad = []
    for mod, targets in import_graph().items():
        parts = mod.split(".")
        if len(parts) < 4 or parts[1] != "identify":
            continue
        room = IDENTIFY_ROOMS.index(parts[2])
        for t in targets:
            tp = t.split(".")
            if len(tp) >= 3 and tp[1] == "identify" and tp[2] in IDENTIFY_ROOMS:
                if IDENTIFY_ROOMS.index(tp[2]) > room:
                    bad.append(f"{mod} imports {t}")
    assert bad == []


def test_identify_has_only_its_rooms_and_its_face():
    top = {p.name for p in (PKG / "identify").iterdir() if not p.name.startswith("__pycache__")}
    assert top == {"__init__.py", *IDENTIFY_ROOMS}


def _sources():
    for d in ("designspace", "app", "benchmarks"):
        yield from sorted((ROOT / d).rglob("*.py"))


def test_no_module_over_the_line_limit():
    long = {
        str(p.relative_to(ROOT)): n
        for p in _sources()
        if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES
    }
    assert long == {}


def test_no_function_over_the_line_limit():
    long = []
    for p in _sources():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{p.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert long == []
