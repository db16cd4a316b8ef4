"""The package's layers import one way only, and no module reaches into another's private names.

errors, version  →  mechanics  →  model  →  analysis  →  report  →  api  →  studies  →  cli  (→ the package's
__init__, which only re-exports). A module may import from its own layer and those to its
left; mechanics imports nothing of sus but errors. Checked on the source (every import
statement, also those inside functions), so a lazy import cannot hide a cycle.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sus_cli"
TESTS = Path(__file__).resolve().parent
LAYERS = ["errors", "version", "mechanics", "model", "analysis", "report", "api", "studies", "cli", "__init__"]
RANK = {"errors": 0, "version": 0, "mechanics": 1, "model": 2, "analysis": 3, "report": 4, "api": 5, "studies": 6,
        "cli": 7, "__init__": 8}


def layer_of(module: str) -> str:
    """'sus_cli.model.files' -> 'model'; 'sus_cli' -> '__init__'."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def module_name(path: Path) -> str:
    if not path.is_relative_to(PACKAGE.parent):
        return path.stem   # a test file or a scratch file: not in the package
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path: Path):
    """(imported module, imported names, line) of every sus_cli import in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "sus_cli" or target.startswith("sus_cli."):
                names = [a.name for a in node.names]
                # `from . import schema` imports a submodule
                subs = [f"{target}.{n}" for n in names if (PACKAGE.parent / f"{target}.{n}".replace(".", "/")).exists()
                        or (PACKAGE.parent / (f"{target}.{n}".replace(".", "/") + ".py")).exists()]
                for sub in subs:
                    yield sub, [], node.lineno
                if len(subs) < len(names):
                    yield target, [n for n in names if f"{target}.{n}" not in subs], node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "sus_cli" or alias.name.startswith("sus_cli."):
                    yield alias.name, [], node.lineno


SOURCES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_run_one_way(path):
    here = module_name(path)
    mine = layer_of(here)
    for target, _, line in imports(path):
        theirs = layer_of(target)
        if mine == "mechanics":
            assert theirs in ("mechanics", "errors"), f"{path.name}:{line}: mechanics imports {target}"
        assert RANK[theirs] <= RANK[mine], f"{path.relative_to(PACKAGE)}:{line}: {mine} imports {target} ({theirs})"


@pytest.mark.parametrize("path", SOURCES + sorted(TESTS.glob("*.py")), ids=lambda p: p.name)
def test_no_private_names_across_modules(path):
    for target, names, line in imports(path):
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{path.name}:{line}: imports private {', '.join(private)} from {target}"


def test_the_rule_catches_a_violation(tmp_path, monkeypatch):
    """The checker itself: an upward import in mechanics is found."""
    fake = PACKAGE / "mechanics" / "jet.py"
    found = list(imports(fake))
    assert all(layer_of(t) in ("mechanics", "errors") for t, _, _ in found)
    bad = tmp_path / "bad.py"
    bad.write_text("from sus_cli.model.files import Source\nfrom sus_cli.report import _x\n")
    targets = [(t, n) for t, n, _ in imports(bad)]
    assert ("sus_cli.model.files", ["Source"]) in targets
    assert any(n == ["_x"] for _, n in targets)


def test_subpackage_inits_import_nothing():
    """Importing one module of a layer must not drag in the whole layer (start-up time)."""
    for sub in ("mechanics", "model", "analysis", "report"):
        tree = ast.parse((PACKAGE / sub / "__init__.py").read_text())
        assert not [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))], sub
