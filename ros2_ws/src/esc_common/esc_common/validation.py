"""Checked access to YAML mappings: every refusal names the file, the field and the value."""
from collections.abc import Mapping
import math
from pathlib import Path
from typing import Any

import yaml

#: PyYAML's safe loader, in C when libyaml is there (a scenario, a car and four block
#: configurations are read for every offline run: 15 % of an 8 s run in pure Python)
SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


class ConfigError(ValueError):
    """A configuration file or field is invalid; the message says which and what to do."""


def field_name(where: str, key: str) -> str:
    """``key`` as located in messages: ``where.key``, ``where key`` after a colon, or just
    ``key`` when ``where`` is empty (a node's parameters: the node names itself)."""
    if not where:
        return key
    return f'{where} {key}' if where.endswith(':') else f'{where}.{key}'


def load_yaml(path: Path | str) -> dict[str, Any]:
    """Read a YAML mapping, refusing anything else with the file named."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f'{path}: file not found')
    try:
        data = yaml.load(path.read_text(), Loader=SAFE_LOADER)
    except yaml.YAMLError as err:
        raise ConfigError(f'{path}: not valid YAML: {err}') from err
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: top level must be a mapping, got {type(data).__name__}')
    return data


class Fields:
    """A view of one YAML mapping that checks types and ranges as fields are read.

    ``where`` is the dotted location used in messages (``file.yaml: brakes.gain_front``).
    Unknown keys are reported by :meth:`finish`, so a misspelt field cannot pass silently.
    """

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(f'{where}: must be a mapping, got {data!r}')
        self._data = data
        self._where = where
        self._used: set[str] = set()

    def _name(self, key: str) -> str:
        return field_name(self._where, key)

    @property
    def where(self) -> str:
        """The mapping's location in messages (``file.yaml: families[0]``)."""
        return self._where

    def keys(self) -> list[str]:
        return list(self._data)

    def has(self, key: str) -> bool:
        return key in self._data

    def raw(self, key: str, default: Any = ...) -> Any:
        self._used.add(key)
        if key not in self._data:
            if default is ...:
                raise ConfigError(f'{self._name(key)}: required field is missing')
            return default
        return self._data[key]

    def number(self, key: str, low: float = -math.inf, high: float = math.inf,
               default: Any = ..., strict_low: bool = False) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{self._name(key)}: must be a number, got {value!r}')
        value = float(value)
        too_low = value <= low if strict_low else value < low
        if not math.isfinite(value) or too_low or value > high:
            bound = f'({low}, {high}]' if strict_low else f'[{low}, {high}]'
            raise ConfigError(f'{self._name(key)}: {value!r} is outside {bound}; choose a value in it')
        return value

    def text(self, key: str, choices: tuple[str, ...] | None = None, default: Any = ...) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise ConfigError(f'{self._name(key)}: must be a string, got {value!r}')
        if choices is not None and value not in choices:
            raise ConfigError(f'{self._name(key)}: {value!r} is not one of {list(choices)}; pick one')
        return value

    def flag(self, key: str, default: Any = ...) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ConfigError(f'{self._name(key)}: must be true or false, got {value!r}')
        return value

    def numbers(self, key: str, length: int | None = None, low: float = -math.inf,
                high: float = math.inf, default: Any = ...) -> list[float]:
        value = self.raw(key, default)
        if not isinstance(value, (list, tuple)) or not value:
            raise ConfigError(f'{self._name(key)}: must be a non-empty list of numbers, got {value!r}')
        if length is not None and len(value) != length:
            raise ConfigError(f'{self._name(key)}: needs {length} values, got {len(value)}')
        out = []
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, (int, float)) \
                    or not math.isfinite(item) or not low <= item <= high:
                raise ConfigError(f'{self._name(key)}[{i}]: {item!r} is not a number in [{low}, {high}]; '
                                  'choose one in it')
            out.append(float(item))
        return out

    def sub(self, key: str, default: Any = ...) -> 'Fields':
        return Fields(self.raw(key, default), self._name(key))

    def finish(self) -> None:
        """Refuse keys that were never read (typos, fields of another schema)."""
        unknown = sorted(set(self._data) - self._used)
        if unknown:
            where = f'{self._where}: ' if self._where else ''
            raise ConfigError(f'{where}unknown field(s) {unknown}; check the spelling')
