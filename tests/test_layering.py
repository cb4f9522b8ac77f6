"""The house's plan holds: imports run one way, floor by floor, with no circle.

Floors, lowest first (auvsim/*/__init__.py says the same in words):
  base         auvsim (its __init__), errors, jsonio, outputs, progress, workers; controllers
  physics      auvsim.physics
  vehicles     auvsim.vehicles
  sim          auvsim.sim
  navigation   auvsim.navigation (the navigation sensors and dead reckoning)
  video        auvsim.video
  experiments  auvsim.experiments
  envs         auvsim.envs
  viewer       auvsim.viewer
  cli          auvsim.cli
A module may import its own floor and those below. `controllers` imports nothing of auvsim and
no simulator (they must run on a vehicle's computer), and only experiments, envs and the CLI
may import controllers. Every import counts, also one inside a function: a lazy import hides no
arrow from this test.
"""

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
FLOORS = (
    "base", "physics", "vehicles", "sim", "navigation", "video", "experiments", "envs",
    "viewer", "cli",
)
BASE_MODULES = {
    "auvsim",
    "auvsim.errors",
    "auvsim.jsonio",
    "auvsim.outputs",
    "auvsim.progress",
    "auvsim.workers",
}
SIMULATOR_PACKAGES = {"mujoco", "dm_control", "auvsim"}
MAY_IMPORT_CONTROLLERS = {"experiments", "envs", "cli"}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_modules() -> dict[str, Path]:
    files = [*(ROOT / "auvsim").rglob("*.py"), *(ROOT / "controllers").rglob("*.py")]
    return {module_name(p): p for p in files}


def imported_names(path: Path, module: str) -> set[str]:
    """Every module named by an import anywhere in the file, relative imports resolved."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names.add(base)
            names.update(f"{base}.{a.name}" for a in node.names)
    return names


def import_graph(modules: dict[str, Path]) -> nx.DiGraph:
    """Module -> project module it imports (names that are attributes, not modules, drop)."""
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        for target in imported_names(path, name):
            if target in modules and target != name:
                graph.add_edge(name, target)
    return graph


def floor(module: str) -> str:
    if module in BASE_MODULES or module.split(".")[0] == "controllers":
        return "base"
    return module.split(".")[1]


def violations(graph: nx.DiGraph, external: dict[str, set[str]]) -> list[str]:
    """Each import against the plan, as a sentence."""
    found = []
    for a, b in graph.edges:
        fa, fb = floor(a), floor(b)
        if fa not in FLOORS or fb not in FLOORS:
            found.append(f"{a} -> {b}: {fa if fa not in FLOORS else fb} is not a floor of the plan")
        elif FLOORS.index(fb) > FLOORS.index(fa):
            found.append(f"{a} ({fa}) imports {b} ({fb}), a floor above it")
        if b.startswith("controllers") and not a.startswith("controllers"):
            if fa not in MAY_IMPORT_CONTROLLERS:
                found.append(f"{a} ({fa}) imports {b}; only experiments, envs and the CLI may")
    for a, names in external.items():
        if a.startswith("controllers"):
            bad = {n for n in names if n.split(".")[0] in SIMULATOR_PACKAGES}
            if bad:
                found.append(f"{a} imports {sorted(bad)}: controllers stay free of the simulator")
    found += [f"import circle: {' -> '.join([*c, c[0]])}" for c in nx.simple_cycles(graph)]
    return found


def test_the_project_follows_its_plan():
    modules = project_modules()
    external = {n: imported_names(p, n) for n, p in modules.items()}
    assert violations(import_graph(modules), external) == []


def test_every_module_lives_in_a_room():
    """No flat modules creep back beside the subpackages."""
    loose = {n for n in project_modules() if floor(n) not in FLOORS}
    assert loose == set()


@pytest.mark.parametrize(
    ("edges", "external", "expected"),
    [
        ([("auvsim.physics.plugin", "auvsim.experiments.metrics")], {}, "a floor above it"),
        ([("auvsim.sim.a", "auvsim.sim.b"), ("auvsim.sim.b", "auvsim.sim.a")], {}, "circle"),
        ([("auvsim.sim.simulation", "controllers.pid")], {}, "only experiments, envs and the CLI"),
        ([], {"controllers.pid": {"mujoco"}}, "free of the simulator"),
        ([("auvsim.stray", "auvsim.errors")], {}, "not a floor"),
    ],
)
def test_the_check_catches_each_kind_of_breach(edges, external, expected):
    graph = nx.DiGraph(edges)
    found = violations(graph, external)
    assert any(expected in v for v in found), found


def test_relative_imports_are_resolved(tmp_path):
    path = tmp_path / "x.py"
    path.write_text("from ..physics import plugin\nfrom . import sibling\n")
    names = imported_names(path, "auvsim.sim.x")
    assert {"auvsim.physics.plugin", "auvsim.sim.sibling"} <= names
