"""The package's folders are its layers: every import runs down this order, never back up, and only
``_compat`` imports dolfinx's version-dependent API (checked on the source, without importing it)."""

import ast

from conftest import ROOT

PACKAGE = ROOT / "lcfilm"
# Top to bottom; a module may import those below it. Leaves (no lcfilm imports): parallel, log, _compat, _version.
ORDER = ("cli", "validation", "run", "solvers", "post", "fem", "plan", "scene", "parallel", "log", "_compat",
         "_version")
EQUAL = {frozenset(("solvers", "post"))}  # side by side: neither imports the other


def imports() -> set[tuple[str, str, str]]:
    """(importing layer, imported layer, file) for every import of one lcfilm layer by another."""
    found = set()
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        package = parts[:-1]  # the package a relative import starts from
        layer = parts[0] if len(parts) > 1 or parts[0] != "__init__" else "__init__"
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                target = package[: len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
                names = target[:1] or [alias.name for alias in node.names]
            elif node.module and node.module.startswith("lcfilm."):
                names = [node.module.split(".")[1]]
            else:
                continue
            found |= {(layer, name, str(path.relative_to(ROOT))) for name in names if name != layer}
    return found


def test_imports_run_down_the_layers():
    upward = [(a, b, where) for a, b, where in imports() if a != "__init__"
              and (a not in ORDER or b not in ORDER or ORDER.index(b) < ORDER.index(a))
              and frozenset((a, b)) not in EQUAL]
    assert not upward, f"imports that run back up (or from an unlisted layer): {sorted(upward)}"
    assert not any(frozenset((a, b)) in EQUAL for a, b, _ in imports()), "solvers and post stay independent"


def test_only_compat_knows_the_dolfinx_version():
    for path in PACKAGE.rglob("*.py"):
        if path.name == "_compat.py":
            continue
        text = path.read_text()
        assert "dolfinx.__version__" not in text and "dolfinx.cpp.common" not in text, path


def test_every_module_logs_under_its_own_name():
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "getLogger" and node.args:
                argument = node.args[0]
                assert isinstance(argument, ast.Name) and argument.id == "__name__" or path.name in (
                    "log.py", "cli.py"), f"{path}: getLogger({ast.unparse(argument)})"
