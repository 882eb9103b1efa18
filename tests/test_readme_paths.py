"""README.md stays true to the tree: its architecture table names every package under
ros2_ws/src and no other, and every file, folder and module it names in backticks exists."""
import ast
import os
from pathlib import Path
import re

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros2_ws' / 'src'
README = ROOT / 'README.md'
PACKAGES = {p.parent.name for p in SRC.glob('*/package.xml')}
# Folders written by the commands (gitignored), named in README as where output goes.
OUTPUT_DIRS = ('results/',)
NOT_SOURCE = {'.git', '.venv', '__pycache__', '.pytest_cache', '.ruff_cache', 'build', 'install', 'log',
              'results'}


def readme() -> str:
    return README.read_text()


def architecture_packages(text: str) -> set[str]:
    """Package folders listed in the first code block of the Architecture section."""
    section = re.search(r'^## Architecture\n(.*?)^## ', text, re.S | re.M)
    assert section, 'README.md has no "## Architecture" section'
    block = re.search(r'^```[^\n]*\n(.*?)^```', section.group(1), re.S | re.M)
    assert block, 'README.md: the Architecture section has no code block (the package table)'
    return set(re.findall(r'^ {1,4}(esc_\w+)/\s', block.group(1), re.M))  # rows, not continuations


def test_architecture_table_names_every_package() -> None:
    listed = architecture_packages(readme())
    assert not listed - PACKAGES, f'README architecture lists packages that do not exist: {listed - PACKAGES}'
    assert not PACKAGES - listed, f'README architecture does not list: {PACKAGES - listed}'


def test_architecture_table_parser_reads_package_rows() -> None:
    text = ('## Architecture\n```\n ros2_ws/src/\n   esc_a/   one\n                     esc_b/ not a row\n'
            '   esc_c/\n```\n## Next\n')
    assert architecture_packages(text) == {'esc_a', 'esc_c'}


def mentioned(text: str) -> tuple[set[str], set[str]]:
    """Backticked (paths, dotted esc_* names) in ``text``: a path ends in .py, .yaml, .yml or
    '/' or starts with scripts/; placeholders (<pkg>, *) are not paths."""
    paths, dotted = set(), set()
    for token in re.findall(r'`([^`\s]+)`', text):
        if re.search(r'[<>*{}$]', token) or token.startswith(OUTPUT_DIRS):
            continue
        if token.endswith(('.py', '.yaml', '.yml', '/')) or token.startswith('scripts/'):
            paths.add(token)
        elif re.fullmatch(r'esc_\w+(\.\w+)+', token) and token.partition('.')[0] in PACKAGES:
            dotted.add(token)
    return paths, dotted


def test_mentions_skip_placeholders_and_outputs() -> None:
    paths, dotted = mentioned('`config/<node>.yaml` `results/paper/` `a/b.py` `esc_common.metrics` '
                              '`scripts/test` `ros2 run x` `esc_nope.x` `plain`')
    assert paths == {'a/b.py', 'scripts/test'}
    assert dotted == {'esc_common.metrics'}


def file_names() -> set[str]:
    """Names of every file and folder of the source tree (build output left out)."""
    names = set()
    for _, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in NOT_SOURCE]
        names.update(dirs, files)
    return names


def resolves(path: str, names: set[str]) -> bool:
    """A path from the repository root or ros2_ws/src; a package's module may leave out
    the inner package folder (esc_estimators/state_estimator.py); a bare file name
    (no folder) exists somewhere in the tree."""
    path = path.rstrip('/')
    if '/' not in path:
        return path in names
    head, _, rest = path.partition('/')
    candidates = [ROOT / path, SRC / path] + ([SRC / head / head / rest] if head in PACKAGES else [])
    return any(c.exists() for c in candidates)


def test_every_path_readme_names_exists() -> None:
    paths, _ = mentioned(readme())
    names = file_names()
    missing = sorted(p for p in paths if not resolves(p, names))
    assert not missing, f'README.md names paths that do not exist: {", ".join(missing)}'


def _module_file(parts: list[str]) -> Path | None:
    base = SRC / parts[0] / Path(*parts)
    for candidate in (base.with_suffix('.py'), base / '__init__.py'):
        if candidate.is_file():
            return candidate
    return None


def _top_level_names(module: Path) -> set[str]:
    names = set()
    for node in ast.parse(module.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.ImportFrom):
            names.update(a.asname or a.name for a in node.names)
    return names


def dotted_exists(name: str) -> bool:
    """``pkg.module`` or ``pkg.module.attr[.more]``: the longest prefix that is a module,
    then its first remaining part defined at the module's top level."""
    parts = name.split('.')
    for cut in range(len(parts), 0, -1):
        module = _module_file(parts[:cut])
        if module is not None:
            return cut == len(parts) or parts[cut] in _top_level_names(module)
    return False


@pytest.mark.parametrize('name', sorted(mentioned(readme())[1]))
def test_every_module_readme_names_exists(name: str) -> None:
    assert dotted_exists(name), f'README.md names {name}, which is not in the tree'
