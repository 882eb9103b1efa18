"""The message paths of a Foxglove layout (``/topic.field.sub[index]``): read them out of
the layout, check each against the installed message definitions, and take their values
from decoded messages (for a rendering of the layout from a bag).

Pure Python: no ROS, no browser. What a layout's panels hold:

- ``Plot``: ``paths[].value`` and, with ``xAxisVal: custom``, ``xAxisPath.value``;
- ``StateTransitions``: ``paths[].value``;
- ``RawMessages``: ``topicPath`` (a topic or a path);
- ``DiagnosticSummary`` / ``DiagnosticStatusPanel``: ``topicToRender``;
- ``3D``: the keys of ``topics``.
"""
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
import json
from pathlib import Path
import re
from typing import Any

from esc_ros.msg_definitions import PRIMITIVES, Field, fields

NUMERIC = PRIMITIVES - {'string', 'wstring'}
_STEP = re.compile(r'\.(?P<name>\w+)|\[(?P<index>\d+)\]')


@dataclass(frozen=True)
class PanelPath:
    """One path of one panel; ``numeric`` when the panel plots its value."""
    panel: str
    path: str
    numeric: bool


def load_layout(path: Path | str) -> dict[str, Any]:
    return json.loads(Path(path).read_text())


def panel_kind(panel_id: str) -> str:
    return panel_id.split('!', 1)[0]


def layout_paths(layout: Mapping[str, Any]) -> Iterator[PanelPath]:
    """Every message path and topic the layout's panels name."""
    for panel_id, config in layout['configById'].items():
        kind = panel_kind(panel_id)
        if kind in ('Plot', 'StateTransitions'):
            for entry in config.get('paths', []):
                yield PanelPath(panel_id, entry['value'], True)
            if kind == 'Plot' and config.get('xAxisVal') == 'custom':
                yield PanelPath(panel_id, config['xAxisPath']['value'], True)
        elif kind == 'RawMessages':
            yield PanelPath(panel_id, config['topicPath'], False)
        elif kind in ('DiagnosticSummary', 'DiagnosticStatusPanel'):
            yield PanelPath(panel_id, config['topicToRender'], False)
        elif kind == '3D':
            for topic in config.get('topics', {}):
                yield PanelPath(panel_id, topic, False)


def split_path(path: str) -> tuple[str, list[str | int]]:
    """``/topic.a.b[2]`` -> ('/topic', ['a', 'b', 2]); refuses what it cannot read."""
    topic, dot, rest = path.partition('.')
    steps: list[str | int] = []
    position = 0
    rest = dot + rest
    for match in _STEP.finditer(rest):
        if match.start() != position:
            break
        steps.append(match['name'] if match['name'] is not None else int(match['index']))
        position = match.end()
    if position != len(rest) or not topic.startswith('/'):
        raise ValueError(f'message path {path!r}: cannot read {rest[position:]!r}; write '
                         '/topic.field.sub[index]')
    return topic, steps


def resolve(path: str, topic_types: Mapping[str, str]) -> Field | str:
    """What ``path`` ends at: a Field, or the topic's type name for a bare topic. Refuses
    an unknown topic, field or index with the path and what the type has instead."""
    topic, steps = split_path(path)
    if topic not in topic_types:
        raise ValueError(f'message path {path!r}: topic {topic} is not one of {sorted(topic_types)}')
    current: Field | str = topic_types[topic]
    indexed = True                                   # a message, not an array of them
    for step in steps:
        if isinstance(step, int):
            if not isinstance(current, Field) or current.array is None or indexed:
                raise ValueError(f'message path {path!r}: [{step}] indexes something that is '
                                 'not an array')
            if current.array >= 0 and step >= current.array:
                raise ValueError(f'message path {path!r}: [{step}] is past the end of '
                                 f'{current.name}[{current.array}]')
            indexed = True
            continue
        if isinstance(current, Field) and (current.is_primitive or not indexed):
            raise ValueError(f'message path {path!r}: .{step} follows {current.name}, which '
                             + ('has no fields' if current.is_primitive else 'is an array: index it first'))
        type_name = current.type if isinstance(current, Field) else current
        known = {f.name: f for f in fields(type_name)}
        if step not in known:
            raise ValueError(f'message path {path!r}: {type_name} has no field {step!r}; it has '
                             f'{list(known)}')
        current = known[step]
        indexed = current.array is None
    return current


def check_layout(layout: Mapping[str, Any], topic_types: Mapping[str, str]) -> list[str]:
    """One line per path the installed definitions do not have (or that a plot cannot
    draw: not a number); empty when every path resolves."""
    problems = []
    for item in layout_paths(layout):
        try:
            end = resolve(item.path, topic_types)
        except (ValueError, LookupError) as err:
            problems.append(f'{item.panel}: {err}')
            continue
        if item.numeric and not _is_number(end, item.path):
            problems.append(f'{item.panel}: message path {item.path!r} is not a number')
    return problems


def _is_number(end: Field | str, path: str) -> bool:
    """A numeric field, and one element of it if it is an array (the path ends in [i])."""
    return (isinstance(end, Field) and end.type in NUMERIC
            and (end.array is None or path.endswith(']')))


def value(message: Any, steps: list[str | int]) -> Any:
    """The value at ``steps`` in a decoded message (attributes and sequences)."""
    for step in steps:
        message = message[step] if isinstance(step, int) else getattr(message, step)
    return message
