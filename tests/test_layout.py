"""The package's layering: the model and its systems (`drake_a1`) never import the wiring
(`drake_a1.diagrams`, the top-level folder `diagrams/`)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_drake_a1_never_imports_the_diagrams():
    offenders = {}
    for path in sorted((ROOT / "drake_a1").rglob("*.py")):
        wiring = sorted(name for name in _imported_modules(path)
                        if name == "drake_a1.diagrams" or name.startswith("drake_a1.diagrams."))
        if wiring:
            offenders[str(path.relative_to(ROOT))] = wiring
    assert not offenders, f"drake_a1 imports the wiring: {offenders}"


def test_the_wiring_installs_under_the_projects_own_name():
    import drake_a1.diagrams

    assert Path(drake_a1.diagrams.__file__).resolve().parent == ROOT / "diagrams"
