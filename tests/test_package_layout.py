"""The package layout, read from the source with ``ast``: every ``package.xml`` declares
what its package imports and nothing it does not, the declared dependencies have no
cycle, and only the ROS glue (``esc_ros``) and the files listed in ``ROS_FILES`` import
rclpy, rosbags, mcap, mcap_ros2 or esc_interfaces."""
import ast
from collections.abc import Iterator
from functools import cache
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

import pytest

SRC = Path(__file__).resolve().parents[1] / 'ros2_ws' / 'src'

# Python libraries and their rosdep keys, named as rosdistro's rosdep/python.yaml names
# them: python3-<name> for a Debian/Ubuntu package, python3-<PyPI name>-pip for a library
# only on PyPI. In the copy of python.yaml this was checked against: python3-matplotlib,
# -numba (its Ubuntu rule names only bionic and focal), -numpy, -pytest, -scipy and -yaml.
# Added to rosdistro after that copy: python3-rosbags-pip (PR 37795), python3-mcap-pip and
# the mcap-ros2-support pip key (PR 36081). Not in it: zstandard (Debian has
# python3-zstandard) and osqp (Debian has no python3-osqp): python3-zstandard,
# python3-mcap-ros2-support-pip and python3-osqp-pip follow the naming rule and are still
# to be confirmed in (or added to) rosdistro.
PYTHON_KEYS = {
    'foxglove': 'python3-foxglove-sdk-pip',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'numba': 'python3-numba',
    'numpy': 'python3-numpy',
    'osqp': 'python3-osqp-pip',
    'pyarrow': 'python3-pyarrow-pip',
    'pytest': 'python3-pytest',
    'ray': 'python3-ray-pip',
    'rosbags': 'python3-rosbags-pip',
    'scipy': 'python3-scipy',
    'tqdm': 'python3-tqdm',
    'websockets': 'python3-websockets',
    'yaml': 'python3-yaml',
    'zstandard': 'python3-zstandard',
}
# ROS 2 Jazzy packages imported by their own name (rosdep resolves them from the distro).
ROS_PACKAGES = {'ament_index_python', 'builtin_interfaces', 'diagnostic_msgs', 'domain_coordinator',
                'geometry_msgs', 'rcl_interfaces', 'rclpy', 'rosgraph_msgs', 'std_msgs', 'std_srvs'}

ROS_ONLY = {'rclpy', 'rosbags', 'mcap', 'mcap_ros2', 'esc_interfaces'}
GLUE_PACKAGE = 'esc_ros'
# Outside esc_ros, the only files that may import ROS_ONLY (paths under ros2_ws/src).
ROS_FILES = {
    # nodes: thin wrappers that hold a core and speak messages
    'esc_estimators/esc_estimators/estimator_node.py',
    'esc_estimators/esc_estimators/tire_identifier_node.py',
    'esc_supervisor/esc_supervisor/supervisor_node.py',
    'esc_coordinator/esc_coordinator/coordinator_node.py',
    'esc_plant_sim/esc_plant_sim/plant_sim_node.py',
    # launcher: waits for the node graph before a run; calls esc/reset for a series
    'esc_bringup/esc_bringup/graph.py',
    'esc_bringup/esc_bringup/bus_session.py',
    # the bus benchmark's floor: relay nodes in the stack's topology
    'esc_bringup/esc_bringup/relay_floor.py',
    # bus tests: start real nodes (as processes or in-process) and read their topics and bags
    'esc_bringup/test/test_bus_plant.py',
    'esc_bringup/test/test_cli_errors.py',
    'esc_bringup/test/test_message_version.py',
    'esc_bringup/test/test_bus_series.py',
    'esc_bringup/test/test_bus_foxglove.py',
    'esc_plant_sim/test/test_plant_node.py',
}


def _package_dirs() -> dict[str, Path]:
    return {p.parent.name: p.parent for p in sorted(SRC.glob('*/package.xml'))}


PACKAGES = _package_dirs()
PYTHON_PACKAGES = sorted(name for name, d in PACKAGES.items() if (d / 'setup.py').is_file())


@cache
def manifest(package: str) -> dict[str, set[str]]:
    """The package.xml's dependencies by kind: 'exec' (depend + exec_depend), 'test',
    'build' (depend, build_depend, buildtool_depend)."""
    root = ET.parse(PACKAGES[package] / 'package.xml').getroot()
    assert root.get('format') == '3', f'{package}/package.xml: format {root.get("format")}; keep format 3'

    def keys(*tags: str) -> set[str]:
        return {e.text.strip() for tag in tags for e in root.iter(tag)}

    return {'exec': keys('depend', 'exec_depend'), 'test': keys('test_depend'),
            'build': keys('depend', 'build_depend', 'buildtool_depend')}


def modules(package: str, *, tests: bool) -> list[Path]:
    """The package's Python files: its modules, or its test files (setup.py is neither)."""
    root = PACKAGES[package]
    return [f for f in sorted(root.rglob('*.py'))
            if f.name != 'setup.py' and (f.relative_to(root).parts[0] == 'test') == tests]


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == 'TYPE_CHECKING'
            or isinstance(test, ast.Attribute) and test.attr == 'TYPE_CHECKING')


@cache
def imports(path: Path, *, runtime: bool) -> frozenset[str]:
    """Top-level names of the modules ``path`` imports (absolute imports only); with
    ``runtime`` the imports under ``if TYPE_CHECKING:`` are left out."""
    names: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Import):
            names.update(alias.name.partition('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.partition('.')[0])
        elif runtime and isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text(), filename=str(path)))
    return frozenset(names)


def named_packages(path: Path) -> set[str]:
    """Workspace packages named by a string constant: executables started and share
    directories looked up by package name (run-time dependencies with no import)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    return {n.value for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and n.value in PACKAGES}


def rosdep_key(module: str) -> str | None:
    """The rosdep key of an imported top-level module (None for the standard library)."""
    if module in sys.stdlib_module_names:
        return None
    if module in PACKAGES or module in ROS_PACKAGES:
        return module
    if module not in PYTHON_KEYS:
        raise AssertionError(f'import {module}: no rosdep key known; add it to PYTHON_KEYS '
                             f'(rosdistro rosdep/python.yaml) or ROS_PACKAGES in {Path(__file__).name}')
    return PYTHON_KEYS[module]


def used_keys(package: str, *, tests: bool) -> dict[str, set[str]]:
    """rosdep key -> the files (relative to the package) that need it, from runtime imports
    and, for the package's modules, workspace packages named as strings."""
    root = PACKAGES[package]
    files = modules(package, tests=tests)
    local = {package} | ({f.stem for f in files} if tests else set())  # conftest, helpers
    used: dict[str, set[str]] = {}
    for f in files:
        named = named_packages(f) if not tests else set()
        for module in (imports(f, runtime=True) - local) | (named - {package}):
            key = rosdep_key(module)
            if key is not None:
                used.setdefault(key, set()).add(str(f.relative_to(root)))
    return used


def test_named_packages_only_counts_workspace_names(tmp_path: Path) -> None:
    sample = tmp_path / 'sample.py'
    sample.write_text("ESC = ('esc_estimators', 'estimator')\nTYPE = 'esc_interfaces/msg/SensorData'\n")
    assert named_packages(sample) == {'esc_estimators'}


def test_type_checking_imports_are_not_runtime_imports(tmp_path: Path) -> None:
    sample = tmp_path / 'sample.py'
    sample.write_text('from typing import TYPE_CHECKING\nimport numpy\nif TYPE_CHECKING:\n'
                      '    import scipy\nelse:\n    import yaml\n'
                      'def f():\n    from esc_common import topics\n')
    assert imports(sample, runtime=True) == {'typing', 'numpy', 'yaml', 'esc_common'}
    assert imports(sample, runtime=False) == {'typing', 'numpy', 'scipy', 'yaml', 'esc_common'}


def _listing(needed: dict[str, set[str]], keys: set[str]) -> str:
    return '; '.join(f'{key} (imported by {", ".join(sorted(needed[key]))})' for key in sorted(keys))


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_exec_depends_cover_imports(package: str) -> None:
    needed = used_keys(package, tests=False)
    missing = set(needed) - manifest(package)['exec']
    assert not missing, f'{package}/package.xml lacks <exec_depend> for {_listing(needed, missing)}'


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_no_stale_exec_depends(package: str) -> None:
    stale = manifest(package)['exec'] - set(used_keys(package, tests=False))
    assert not stale, (f'{package}/package.xml declares <exec_depend> {", ".join(sorted(stale))} '
                       f'that no module of {package} imports (or starts by name): remove it')


def dependants(package: str) -> set[str]:
    """Workspace packages whose build or run dependencies reach ``package``: a test
    dependency on one of them would close a cycle, which colcon refuses."""
    reach: set[str] = set()
    changed = True
    while changed:
        changed = False
        for other in PACKAGES:
            deps = manifest(other)['exec'] | manifest(other)['build']
            if other not in reach and deps & ({package} | reach):
                reach.add(other)
                changed = True
    return reach


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_test_depends_cover_test_imports(package: str) -> None:
    needed = used_keys(package, tests=True)
    declared = manifest(package)['exec'] | manifest(package)['test']
    missing = set(needed) - declared - dependants(package)
    assert not missing, f'{package}/package.xml lacks <test_depend> for {_listing(needed, missing)}'


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_no_stale_test_depends(package: str) -> None:
    stale = manifest(package)['test'] - set(used_keys(package, tests=True))
    assert not stale, (f'{package}/package.xml declares <test_depend> {", ".join(sorted(stale))} '
                       f'that no test of {package} imports: remove it')


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, str] = {}
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 'open'
        path.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 'open':
                return path[path.index(dep):] + [dep]
            if dep not in state and (found := visit(dep)):
                return found
        state[node] = 'done'
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': set()}) == ['a', 'b', 'c', 'a']
    assert _cycle({'a': {'b'}, 'b': set()}) is None


def test_workspace_dependencies_have_no_cycle() -> None:
    graph = {p: set.union(*manifest(p).values()) & set(PACKAGES) for p in PACKAGES}
    cycle = _cycle(graph)
    assert cycle is None, f'package.xml dependencies form a cycle (colcon refuses it): {" -> ".join(cycle)}'


def _python_files() -> Iterator[tuple[str, Path]]:
    for package in PYTHON_PACKAGES:
        for tests in (False, True):
            for f in modules(package, tests=tests):
                yield package, f


def test_only_the_glue_and_listed_files_import_ros() -> None:
    offenders, listed_clean = [], []
    for package, f in _python_files():
        name = str(f.relative_to(SRC))
        ros = sorted(imports(f, runtime=False) & ROS_ONLY)
        if package == GLUE_PACKAGE:
            continue
        if ros and name not in ROS_FILES:
            offenders.append(f'{name} imports {", ".join(ros)}')
        if not ros and name in ROS_FILES:
            listed_clean.append(name)
    assert not offenders, ('outside esc_ros only the nodes, launcher and bus tests in ROS_FILES '
                           'import ROS: ' + '; '.join(offenders))
    assert not listed_clean, f'ROS_FILES lists files that import no ROS module: {", ".join(listed_clean)}'
    missing = sorted(name for name in ROS_FILES if not (SRC / name).is_file())
    assert not missing, f'ROS_FILES lists files that do not exist: {", ".join(missing)}'
