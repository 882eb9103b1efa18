"""ROS 2 message definitions as installed (``share/<package>/msg/<Name>.msg``): their
fields, and the ``ros2msg`` schema text a viewer or an MCAP file carries (the definition
followed by every type it uses, each after a line of 80 '=' and ``MSG: pkg/Name``).

Pure Python (no rclpy): the Foxglove bridge advertises these schemas, the layout check
walks message paths through these fields.
"""
from dataclasses import dataclass
from functools import cache
import re

from esc_common.config import package_share_dir

#: the .msg primitive types (strings may carry a bound: string<=N)
PRIMITIVES = frozenset({'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8',
                        'int16', 'uint16', 'int32', 'uint32', 'int64', 'uint64',
                        'string', 'wstring'})
SEPARATOR = '=' * 80
_ARRAY = re.compile(r'^(?P<base>[^\[]+)(?P<brackets>\[(?P<bound><=)?(?P<size>\d*)\])?$')
_NAME = re.compile(r'^(?P<name>\w+)\s*(?P<constant>=)?')


@dataclass(frozen=True)
class Field:
    """One field: ``type`` is a primitive or a full ``pkg/msg/Name``; ``array`` is None
    (a single value), -1 (unbounded or bounded sequence) or the fixed length."""
    name: str
    type: str
    array: int | None

    @property
    def is_primitive(self) -> bool:
        return self.type in PRIMITIVES


def full_name(type_name: str, package: str = '') -> str:
    """``pkg/msg/Name`` from ``pkg/msg/Name``, ``pkg/Name`` or, inside ``package``'s
    definitions, ``Name`` (``Header`` is std_msgs')."""
    parts = type_name.split('/')
    if len(parts) == 3:
        return type_name
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    if type_name == 'Header':
        return 'std_msgs/msg/Header'
    if not package:
        raise ValueError(f'message type {type_name!r}: give it as pkg/msg/Name')
    return f'{package}/msg/{type_name}'


@cache
def msg_text(type_name: str) -> str:
    """The installed .msg file of ``pkg/msg/Name``, as written."""
    package, _, name = full_name(type_name).split('/')
    path = package_share_dir(package, 'msg') / f'{name}.msg'
    try:
        return path.read_text()
    except OSError as err:
        raise LookupError(f'message type {type_name}: no definition at {path} ({err.strerror}); '
                          f'install the package {package} or source its workspace') from None


@cache
def fields(type_name: str) -> tuple[Field, ...]:
    """The fields of ``pkg/msg/Name`` in order (constants left out)."""
    package = full_name(type_name).split('/')[0]
    out = []
    for raw in msg_text(type_name).splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        kind, rest = line.split(None, 1)
        named = _NAME.match(rest)
        if named is None:
            raise ValueError(f'{type_name}: cannot read field line {raw!r}')
        if named['constant']:
            continue                            # NAME=value: a constant, not a field
        array = _ARRAY.match(kind)
        if array is None:
            raise ValueError(f'{type_name}: cannot read field line {raw!r}')
        base = array['base'].split('<=')[0]            # string<=N: a bounded string
        size = None if array['brackets'] is None else (
            -1 if array['bound'] or not array['size'] else int(array['size']))
        out.append(Field(named['name'], base if base in PRIMITIVES else full_name(base, package),
                         size))
    return tuple(out)


def dependencies(type_name: str) -> list[str]:
    """Every message type ``type_name`` uses, directly or not, each once, in the order
    a depth-first walk of the fields first meets them."""
    seen: list[str] = []

    def walk(name: str) -> None:
        for field in fields(name):
            if not field.is_primitive and field.type not in seen:
                seen.append(field.type)
                walk(field.type)
    walk(full_name(type_name))
    return seen


def ros2msg_schema(type_name: str) -> str:
    """The ``ros2msg`` schema text of ``type_name``: its .msg, then each dependency's."""
    parts = [msg_text(type_name).rstrip('\n')]
    for dep in dependencies(type_name):
        package, _, name = dep.split('/')
        parts += [SEPARATOR, f'MSG: {package}/{name}', msg_text(dep).rstrip('\n')]
    return '\n'.join(parts) + '\n'
