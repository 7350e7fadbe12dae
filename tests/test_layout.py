"""The package's layers import one way: no module imports, at any depth
(function-level imports included), a module that imports it back."""

import ast
import re
from pathlib import Path

import sarpath

ROOT = Path(sarpath.__file__).parent


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in ROOT.rglob("*.py")}


def _imports(path: Path, name: str, known: set[str]) -> set[str]:
    """The sarpath modules `path` imports. `from a import b` is an import of
    module `a.b` when that is a module, else of `a`; a package's own
    `__init__` importing its submodules is how it re-exports them, not a
    dependency of theirs, so edges into a package from inside it are left
    out."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        for t in targets:
            if t in known and t != name and not name.startswith(t + "."):
                out.add(t)
    return out


def test_no_import_circles():
    mods = _modules()
    known = set(mods)
    graph = {m: _imports(p, m, known) for m, p in mods.items()}
    # A package's __init__ re-exports its submodules: importing the package
    # stands for importing them, so follow it through its __init__.
    cycles = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_graph_sees_lazy_imports():
    """The checker itself: a function-level import counts."""
    mods = _modules()
    assert "sarpath.mapping" in _imports(mods["sarpath.loop"], "sarpath.loop", set(mods))


REPO = ROOT.parent.parent
#: the sources the size limits hold for: the package, the crates, the tests
#: and the benchmarks (docs/architecture.md names the limits)
SOURCES = [*REPO.glob("python/sarpath/**/*.py"), *REPO.glob("crates/*/src/**/*.rs"), *REPO.glob("tests/*.py"),
           *REPO.glob("benchmarks/*.py")]
MAX_FILE_LINES, MAX_FUNCTION_LINES = 600, 80


def _rust_functions(text: str):
    """(name, lines) of each `fn` with a body: from its line to the brace
    closing it at the same indentation, as rustfmt writes them."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"^(\s*)(pub(\([a-z]+\))? )?(const )?(unsafe )?fn (\w+)", lines[i])
        if m and not lines[i].rstrip().endswith(";"):
            indent, end = m.group(1), i
            while end < len(lines) and not re.match(rf"^{indent}}}", lines[end]):
                end += 1
            yield m.group(6), end - i + 1
            i = end
        i += 1


def test_no_source_file_or_function_is_too_long():
    """No file over 600 lines, no function over 80: a newcomer reads one
    job at a time."""
    assert len(SOURCES) > 100  # the globs found the sources
    long_files, long_functions = [], []
    for path in SOURCES:
        text = path.read_text()
        if text.count("\n") > MAX_FILE_LINES:
            long_files.append(f"{path.relative_to(REPO)}: {text.count(chr(10))} lines")
        if path.suffix == ".py":
            functions = [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(ast.parse(text))
                         if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
        else:
            functions = list(_rust_functions(text))
        long_functions += [f"{path.relative_to(REPO)}: {name} ({n} lines)" for name, n in functions
                           if n > MAX_FUNCTION_LINES]
    assert not long_files and not long_functions, long_files + long_functions


def test_the_length_checker_sees_a_long_rust_function():
    body = "\n".join(["    let x = 1;"] * 90)
    found = dict(_rust_functions(f"impl A {{\n    pub(crate) fn long(&self) {{\n{body}\n    }}\n}}\nfn short() {{}}\n"))
    assert found["long"] == 92 and "short" in found
