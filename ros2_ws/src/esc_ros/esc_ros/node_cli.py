"""The command line of a node, read without rclpy: ``--help``, the ``--ros-args`` it was
given (``-p`` overrides, params files, ``__node``/``__ns`` remaps), checks that rcl would
otherwise answer with a log line and a traceback, and names that match no declared
parameter.

Params-file sections: a section for this node (``plant_sim``, ``/plant_sim``,
``/car1/plant_sim``) is the node's own, so an undeclared key in it is a misspelling; a
section with a wildcard (``/**``, ``/**/plant_sim``) is shared between nodes, and a key
in it that this node does not declare is not an error.
"""
import ast
from collections.abc import Callable, Iterable, Mapping, Sequence
import dataclasses
import difflib
import inspect
from pathlib import Path
import sys
import textwrap
from typing import Any

import yaml

from esc_common.config import constraint_text

#: --ros-args flags followed by a value (rcl's list); -p, -r, --params-file are read here
VALUE_FLAGS = {'-p', '--param', '-r', '--remap', '--params-file', '--log-level', '--log-config-file',
               '--log-file-name', '-e', '--enclave'}
HELP_FLAGS = ('-h', '--help')
#: parameters every node accepts without declaring them itself
STANDARD_PREFIXES = ('qos_overrides.',)
#: how to pass a YAML text (a mapping) as one string parameter
QUOTING = '''-p "{name}:='{text}'"'''


@dataclasses.dataclass
class RosArgs:
    """What a node's command line says: its own arguments and the ROS ones."""

    own: list[str] = dataclasses.field(default_factory=list)
    params: list[tuple[str, str, str]] = dataclasses.field(default_factory=list)  # (node, name, text)
    files: list[str] = dataclasses.field(default_factory=list)
    remaps: dict[str, str] = dataclasses.field(default_factory=dict)
    split: set[str] = dataclasses.field(default_factory=set)   # -p values the shell split
    wants_help: bool = False


def parse_ros_args(args: Sequence[str]) -> RosArgs:
    """Split ``args`` (without the program name) into the node's own arguments and the
    rules of every ``--ros-args`` section (up to ``--``); unknown flags are left to rcl."""
    out = RosArgs()
    inside = after_param = False
    items = iter(args)
    for arg in items:
        out.wants_help = out.wants_help or arg in HELP_FLAGS
        if arg == '--ros-args':
            inside = True
        elif arg == '--' and inside:
            inside = False
        elif not inside:
            out.own.append(arg)
        elif arg in VALUE_FLAGS:
            _add_rule(out, arg, next(items, ''))
        elif after_param and not arg.startswith('-'):
            _continue_param(out, arg)
            continue
        after_param = inside and arg in ('-p', '--param')
    return out


def _continue_param(out: RosArgs, arg: str) -> None:
    """A bare word after a -p rule: the rest of a value the shell split at a space."""
    target, name, text = out.params[-1]
    out.params[-1] = (target, name, f'{text} {arg}')
    out.split.add(name)


def _add_rule(out: RosArgs, flag: str, rule: str) -> None:
    if flag in ('-p', '--param'):
        target, name, text = _split_param(rule)
        out.params.append((target, name, text))
    elif flag == '--params-file':
        out.files.append(rule)
    elif flag in ('-r', '--remap') and ':=' in rule:
        key, _, value = rule.partition(':=')
        out.remaps[key] = value


def _split_param(rule: str) -> tuple[str, str, str]:
    """('node' or '', name, value text) of ``[node:]name:=value`` ('' name: malformed)."""
    head, sep, text = rule.partition(':=')
    if not sep:
        return '', '', rule
    target, _, name = head.rpartition(':')
    return target, name, text


def value_problem(name: str, text: str, split: bool = False) -> str:
    """Why rcl would refuse ``-p name:=text`` ('' if it would not), with what to do;
    ``split``: the shell cut the value at a space (``text`` is the whole of it)."""
    if not name:
        return f'-p {text}: not NAME:=VALUE; write -p name:=value'
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as err:
        reason = getattr(err, 'problem', None) or 'unparsable'
        return (f'{name}: {text!r} is not valid YAML ({reason}); '
                f'quote it: {QUOTING.format(name=name, text=text)}')
    if split and not isinstance(value, dict):
        return f'{name}: {text!r} was split at a space by the shell; quote it: -p "{name}:={text}"'
    if isinstance(value, dict):
        return (f'{name}: {text} is a YAML mapping, which a parameter cannot hold; pass it as '
                f'a string: {QUOTING.format(name=name, text=text)}')
    if isinstance(value, list) and len({type(v) for v in value}) > 1:
        return f'{name}: {text} mixes item types; write every item alike, e.g. [1.0, 2.0]'
    return ''


def file_problem(path: str) -> str:
    """Why a ``--params-file`` cannot be used ('' if it can)."""
    if not Path(path).is_file():
        return f'--params-file {path}: file not found; give the path of a parameters YAML file'
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        return f'--params-file {path}: not valid YAML ({str(err).splitlines()[0]}); fix the file'
    if not isinstance(data, dict):
        return f'--params-file {path}: not a mapping of node sections; see config/*.yaml for the layout'
    return ''


def command_line_problem(ros: RosArgs, node: str) -> str:
    """The first thing on the command line that rcl would refuse or the node would ignore."""
    for _, name, text in ros.params:
        problem = value_problem(name, text, name in ros.split)
        if problem:
            return problem
    for path in ros.files:
        problem = file_problem(path)
        if problem:
            return problem
    stray = [a for a in ros.own if a not in HELP_FLAGS]
    if stray:
        return (f'{stray[0]}: unexpected argument; {node} takes only --ros-args '
                '(-p NAME:=VALUE, --params-file FILE, -r __ns:=/NS); see --help')
    return ''


def _flatten(params: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in params.items():
        if isinstance(value, Mapping):
            out.update(_flatten(value, f'{prefix}{key}.'))
        else:
            out[f'{prefix}{key}'] = value
    return out


def file_sections(data: Mapping[str, Any], path: str = '') -> Iterable[tuple[str, dict[str, Any]]]:
    """(node pattern, flattened parameters) of every ``ros__parameters`` section."""
    for key, value in data.items():
        if key == 'ros__parameters' and isinstance(value, Mapping):
            yield path, _flatten(value)
        elif isinstance(value, Mapping):
            yield from file_sections(value, f'{path}/{key}'.replace('//', '/'))


def _is_own_section(pattern: str, node: str, namespace: str) -> bool:
    """Whether a params-file section names this node exactly (no wildcard)."""
    if '*' in pattern:
        return False
    full = f'{namespace.rstrip("/")}/{node}'
    return pattern.strip('/') in (node, full.strip('/'))


def given_parameters(ros: RosArgs, node: str, namespace: str) -> dict[str, Any]:
    """Parameter names (with their value) given to this node by name: ``-p`` rules for it
    and the keys of params-file sections that name it (shared wildcard sections left out)."""
    given: dict[str, Any] = {}
    for path in ros.files:
        data = yaml.safe_load(Path(path).read_text()) or {}
        for pattern, params in file_sections(data):
            if _is_own_section(pattern, node, namespace):
                given.update(params)
    for target, name, text in ros.params:
        if target in ('', node, f'{namespace.rstrip("/")}/{node}'):
            given[name] = yaml.safe_load(text)
    return given


def undeclared(given: Iterable[str], declared: Sequence[str]) -> list[tuple[str, str | None]]:
    """(name, closest declared name or None) of every given name the node did not declare."""
    out = []
    for name in given:
        if name in declared or name.startswith(STANDARD_PREFIXES):
            continue
        close = difflib.get_close_matches(name, declared, n=1, cutoff=0.6)
        out.append((name, close[0] if close else None))
    return out


def yaml_culprit(given: Mapping[str, Any]) -> str:
    """The given string parameter whose text is not valid YAML ('' if none is)."""
    for name, value in given.items():
        if isinstance(value, str):
            try:
                yaml.safe_load(value)
            except yaml.YAMLError:
                return name
    return ''


# ---- help ----------------------------------------------------------------------------
@dataclasses.dataclass
class ParameterDoc:
    name: str
    description: str
    limits: str = ''


def _source_tree(cls: type) -> ast.AST | None:
    try:
        return ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError, SyntaxError):
        return None


def _own_classes(factory: Callable) -> list[type]:
    """The factory's class and its bases from this workspace (not rclpy's Node)."""
    if not isinstance(factory, type):
        return []
    return [c for c in factory.__mro__ if c.__module__.startswith('esc_')]


def _calls(cls: type, name: str) -> Iterable[ast.Call]:
    tree = _source_tree(cls)
    for node in ast.walk(tree) if tree else ():
        if isinstance(node, ast.Call):
            func = node.func
            if getattr(func, 'id', None) == name or getattr(func, 'attr', None) == name:
                yield node


def _text(node: ast.AST, namespace: dict[str, Any]) -> str:
    """A string argument as written: a literal, or an f-string with its fields evaluated
    in the module (a name known only at run time stays as ``{name}``)."""
    if isinstance(node, ast.Constant):
        return str(node.value)
    if isinstance(node, ast.JoinedStr):
        return ''.join(_text(part, namespace) for part in node.values)
    return _evaluated(node.value if isinstance(node, ast.FormattedValue) else node, namespace)


def _evaluated(expr: ast.expr, namespace: dict[str, Any]) -> str:
    try:   # our own source, evaluated in its own module's namespace (help text only)
        return str(eval(compile(ast.Expression(expr), '<help>', 'eval'), namespace))
    except Exception:   # a name only known at run time: show the source
        return '{' + ast.unparse(expr) + '}'


def _limits(low: Any, high: Any) -> str:
    finite = all(isinstance(x, (int, float)) and abs(x) != float('inf') for x in (low, high))
    return f'[{low}, {high}]' if finite else ''


def _declared(cls: type) -> list[ParameterDoc]:
    namespace = vars(sys.modules[cls.__module__])
    docs = []
    for call in _calls(cls, 'declare'):
        args = call.args
        if len(args) >= 4 and isinstance(args[1], ast.Constant):
            bounds = [ast.literal_eval(a) if isinstance(a, ast.Constant) else None for a in args[4:6]]
            docs.append(ParameterDoc(args[1].value, _text(args[3], namespace),
                                     _limits(*bounds) if len(bounds) == 2 else ''))
    for call in _calls(cls, 'declare_config'):
        config = namespace.get(getattr(call.args[1], 'id', ''), None) if len(call.args) > 1 else None
        if dataclasses.is_dataclass(config):
            docs.extend(_config_docs(config))
    return docs


def _config_docs(config: type) -> list[ParameterDoc]:
    docs = []
    for f in dataclasses.fields(config):
        meta = f.metadata
        choices = f' (one of {list(meta["choices"])})' if meta.get('choices') else ''
        rule = constraint_text(meta)
        limits = ' '.join(x for x in (_limits(meta.get('low'), meta.get('high')), rule) if x)
        docs.append(ParameterDoc(f.name, meta.get('description', '') + choices, limits))
    return docs


def parameter_docs(factory: Callable) -> list[ParameterDoc]:
    """Every parameter the node's class (and its bases) declares, read from the source."""
    docs: dict[str, ParameterDoc] = {}
    for cls in reversed(_own_classes(factory)):
        for doc in _declared(cls):
            docs.setdefault(doc.name, doc)
    return list(docs.values())


def static_node_name(factory: Callable, fallback: str) -> str:
    """The name the node class gives ``super().__init__`` (``fallback`` if not literal)."""
    for cls in _own_classes(factory):
        for call in _calls(cls, '__init__'):
            if call.args and isinstance(call.args[0], ast.Constant) and isinstance(call.args[0].value, str):
                return call.args[0].value
    return fallback


def _config_file(factory: Callable) -> str:
    for cls in _own_classes(factory):
        for call in _calls(cls, '__init__'):
            for arg in call.args:
                if isinstance(arg, ast.Constant) and str(arg.value).endswith('.yaml'):
                    return str(arg.value)
    return ''


def help_text(factory: Callable, package: str, executable: str,
              extra: Sequence[ParameterDoc] = ()) -> str:
    """Usage, the node module's docstring and its parameters (no ROS needed)."""
    module = sys.modules[getattr(factory, '__module__', '__main__')]
    lines = [f'usage: ros2 run {package} {executable} [-h] [--ros-args [-p NAME:=VALUE ...] '
             '[--params-file FILE] [-r __ns:=/NS]]', '', (module.__doc__ or '').strip(), '']
    config = _config_file(factory)
    lines.append('parameters' + (f' (defaults: share/{package}/config/{config})' if config else '')
                 + ':')
    for doc in [*parameter_docs(factory), *extra]:
        text = doc.description + (f' {doc.limits}' if doc.limits else '')
        lines.append(textwrap.fill(text, 100, initial_indent=f'  {doc.name:26s} ',
                                   subsequent_indent=' ' * 29))
    return '\n'.join(lines)


def closest_hint(close: str | None) -> str:
    return f' (did you mean {close}?)' if close else ''
