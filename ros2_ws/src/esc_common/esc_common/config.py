"""Typed configuration of the cores, read from the packages' ``config/*.yaml``.

A core's config is a frozen dataclass whose fields carry their description and range
(``spec``). The same metadata validates YAML (``from_mapping``) and lets a node declare
every field as a ROS parameter with a descriptor, so ranges live in one place.
"""
from collections.abc import Mapping
import dataclasses
import math
from pathlib import Path
import typing
from typing import Any, TypeVar

from esc_common.validation import ConfigError, Fields, field_name, load_yaml

T = TypeVar('T')


def spec(description: str, low: float = -math.inf, high: float = math.inf,
         choices: tuple[str, ...] | None = None, ordered: bool = False,
         below: str | None = None, strictly: bool = False) -> Any:
    """A config field with its description and allowed range / choices.

    ``ordered``: a list field that is a ``[low, high]`` pair (two values, low <= high).
    ``below``: the name of the field this one must not exceed (the low end of a pair of
    scalars, e.g. a hysteresis' off threshold); ``strictly``: must stay below it.
    """
    return dataclasses.field(metadata={'description': description, 'low': low, 'high': high,
                                       'choices': choices, 'ordered': ordered, 'below': below,
                                       'strictly': strictly})


def constraint_text(meta: Mapping[str, Any]) -> str:
    """The pair rule of a field's ``spec`` in words ('' if it has none)."""
    if meta.get('ordered'):
        return '[low, high] with low <= high'
    if meta.get('below'):
        return f'{"<" if meta.get("strictly") else "<="} {meta["below"]}'
    return ''


def check_pairs(cls: type, values: Mapping[str, Any], where: str) -> None:
    """Refuse an inverted ``ordered`` pair or a field above its ``below`` partner."""
    for f in dataclasses.fields(cls):
        meta = f.metadata
        value = values[f.name]
        if meta.get('ordered') and (len(value) != 2 or value[0] > value[1]):
            raise ConfigError(f'{field_name(where, f.name)}: {list(value)} is not a [low, high] pair '
                              f'with low <= high; give two values, the lower first')
        other = meta.get('below')
        if other and (value >= values[other] if meta.get('strictly') else value > values[other]):
            relation = 'below' if meta.get('strictly') else 'at most'
            raise ConfigError(f'{field_name(where, f.name)}: {value} is not {relation} {other} '
                              f'({values[other]}); lower {f.name} or raise {other}')


def from_mapping(cls: type[T], data: Mapping[str, Any], where: str) -> T:
    """Build ``cls`` from a mapping, checking every field; unknown keys are refused."""
    fields = Fields(data, where)
    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata
        kind = hints[f.name]
        if kind is bool:
            values[f.name] = fields.flag(f.name)
        elif kind is str:
            values[f.name] = fields.text(f.name, meta.get('choices'))
        elif kind is int:
            number = fields.number(f.name, meta['low'], meta['high'])
            if number != int(number):
                raise ConfigError(f'{field_name(where, f.name)}: {number} must be a whole number')
            values[f.name] = int(number)
        elif kind in (list[float], tuple[float, ...]):
            values[f.name] = tuple(fields.numbers(f.name, low=meta['low'], high=meta['high']))
        else:
            values[f.name] = fields.number(f.name, meta['low'], meta['high'])
    fields.finish()
    check_pairs(cls, values, where)
    return cls(**values)


def package_share_dir(package: str, folder: str) -> Path:
    """Installed ``share/<package>/<folder>``, else ``src/<package>/<folder>`` in this
    source tree (no sourced workspace: no ament index, or no AMENT_PREFIX_PATH at all)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory(package)) / folder
        if path.is_dir():
            return path
    except (ImportError, LookupError, ValueError, OSError):   # OSError: no AMENT_PREFIX_PATH
        pass
    return Path(__file__).resolve().parents[2] / package / folder


def shipped_file(package: str, folder: str, name_or_path: str | Path, what: str) -> Path:
    """A YAML file given by path (``.yaml`` / ``.yml``: as it is) or by the name of one
    the package ships in ``share/<package>/<folder>``; an unknown name is refused with
    the ``what`` and the names there."""
    candidate = Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml'):
        return candidate
    folder_path = package_share_dir(package, folder)
    path = folder_path / f'{name_or_path}.yaml'
    if not path.is_file():
        known = sorted(p.stem for p in folder_path.glob('*.yaml'))
        raise ConfigError(f'{what} {name_or_path!r} not found in {folder_path}; known: {known}')
    return path


def package_config_dir(package: str) -> Path:
    """Installed ``share/<package>/config``, else ``src/<package>/config`` in this tree."""
    return package_share_dir(package, 'config')


def node_parameters(package: str, filename: str, node: str) -> dict[str, Any]:
    """The ``<node>: ros__parameters:`` mapping of a package's config file."""
    path = package_config_dir(package) / filename
    data = load_yaml(path)
    try:
        params = data[node]['ros__parameters']
    except (KeyError, TypeError) as err:
        raise ConfigError(f'{path}: no {node}.ros__parameters section') from err
    return dict(params)


def load_config(cls: type[T], package: str, filename: str, node: str,
                overrides: Mapping[str, Any] | None = None) -> T:
    """Config of ``node`` from its package's YAML, with optional overrides."""
    params = node_parameters(package, filename, node)
    names = {f.name for f in dataclasses.fields(cls)}
    picked = {k: v for k, v in params.items() if k in names}
    picked.update(overrides or {})
    return from_mapping(cls, picked, f'{package}/config/{filename}: {node}')
