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


def test_the_four_blocks_the_design_names_are_leaf_systems():
    from pydrake.systems.framework import LeafSystem

    from drake_a1.systems.convex_mpc import ConvexMpc
    from drake_a1.systems.disturbance_regressor import DisturbanceRegressor
    from drake_a1.systems.gait_scheduler import GaitScheduler
    from drake_a1.systems.periodic_force_source import PeriodicForceSource

    for block in (GaitScheduler, ConvexMpc, DisturbanceRegressor, PeriodicForceSource):
        assert issubclass(block, LeafSystem), block.__name__


def test_no_estimator_branches_on_a_controller_name():
    """Each estimator is its own block: none compares anything with a controller's name."""
    from drake_a1.config import CONTROLLERS

    modules = ["disturbance_regressor.py", "disturbance_estimators.py", "adaptive_fit.py", "sample_window.py"]
    found = []
    for name in modules:
        path = ROOT / "drake_a1" / "systems" / name
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                for operand in [node.left, *node.comparators]:
                    if isinstance(operand, ast.Constant) and operand.value in CONTROLLERS + ("none",):
                        found.append(f"{name}:{node.lineno}: {operand.value!r}")
    assert not found, found
