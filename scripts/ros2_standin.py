"""Implementation of the `ros2` stand-in: `run`, `pkg prefix`, `pkg executables`,
`param list/get/set/describe` through the nodes' parameter services, and `service call`."""
import os
from pathlib import Path
import sys

from ament_index_python.packages import PackageNotFoundError, get_package_prefix, get_packages_with_prefixes

USAGE = """usage: ros2 run <package> <executable> [args ...] [--ros-args ...]
       ros2 pkg prefix <package>
       ros2 pkg executables [<package>]
       ros2 param list <node>
       ros2 param get <node> <name>
       ros2 param set <node> <name> <value>
       ros2 param describe <node> <name>
       ros2 service call <service> <pkg/srv/Type> [<request as YAML>]
       (param, service: --timeout S waits S seconds for the node, default 5)
(stand-in for ros2cli; install a real ROS 2 to get the full command line)"""


def executables(package: str) -> list[str]:
    lib = Path(get_package_prefix(package)) / 'lib' / package
    if not lib.is_dir():
        return []
    return sorted(p.name for p in lib.iterdir() if p.is_file() and os.access(p, os.X_OK))


def run(package: str, exe: str, args: list[str]) -> int:
    """Replace this process with <prefix>/lib/<package>/<exe> (returns only on error)."""
    try:
        path = Path(get_package_prefix(package)) / 'lib' / package / exe
    except PackageNotFoundError:
        print(f'Package not found: {package}', file=sys.stderr)
        return 1
    if not (path.is_file() and os.access(path, os.X_OK)):
        print(f"No executable found: '{exe}' in {package} "
              f'(has: {", ".join(executables(package)) or "none"})', file=sys.stderr)
        return 1
    os.execv(str(path), [str(path), *args])


def pkg(argv: list[str]) -> int | None:
    """`pkg prefix` / `pkg executables`; None if argv is neither."""
    if len(argv) == 2 and argv[0] == 'prefix':
        try:
            print(get_package_prefix(argv[1]))
            return 0
        except PackageNotFoundError:
            print(f'Package not found: {argv[1]}', file=sys.stderr)
            return 1
    if len(argv) in (1, 2) and argv[0] == 'executables':
        packages = [argv[1]] if len(argv) == 2 else sorted(get_packages_with_prefixes())
        for package in packages:
            for exe in executables(package):
                print(f'{package} {exe}')
        return 0
    return None


# ---- ros2 param ----------------------------------------------------------------------
#: (verb, number of positional arguments after the node)
PARAM_VERBS = {'list': 0, 'get': 1, 'set': 2, 'describe': 1}
TYPE_NAMES = {1: 'bool', 2: 'integer', 3: 'double', 4: 'string', 5: 'byte array', 6: 'bool array',
              7: 'integer array', 8: 'double array', 9: 'string array'}
VALUE_FIELDS = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
                5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
                8: 'double_array_value', 9: 'string_array_value'}


class ParamError(Exception):
    """A `ros2 param` failure; the message is the one line to print, ``code`` the exit
    code (1; 2 for a malformed command)."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


def timeout_arg(argv: list[str]) -> tuple[list[str], float]:
    """``argv`` without ``--timeout S``, and S (default 5 s)."""
    timeout = 5.0
    if '--timeout' in argv:
        at = argv.index('--timeout')
        try:
            timeout = float(argv[at + 1])
        except (IndexError, ValueError):
            raise ParamError('--timeout needs a number of seconds', 2) from None
        argv = argv[:at] + argv[at + 2:]
    return argv, timeout


def param_args(argv: list[str]) -> tuple[str, str, list[str], float]:
    """(verb, fully qualified node name, the rest, timeout) of `ros2 param ...`."""
    argv, timeout = timeout_arg(argv)
    if not argv or argv[0] not in PARAM_VERBS or len(argv) != PARAM_VERBS[argv[0]] + 2:
        raise ParamError(f'usage: ros2 param {{{"|".join(PARAM_VERBS)}}} <node> [name] [value]; '
                         'see ros2 --help', 2)
    node = argv[1] if argv[1].startswith('/') else f'/{argv[1]}'
    return argv[0], node, argv[2:], timeout


class ParameterClient:
    """Calls the rcl_interfaces parameter services of one node, each with a timeout."""

    def __init__(self, target: str, timeout: float) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('ros2_param_standin')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.target = target
        self.timeout = timeout

    def close(self) -> None:
        import rclpy
        self.node.destroy_node()
        rclpy.try_shutdown()

    def call(self, service: str, srv_type, request):
        """The response of ``<node>/<service>``; ParamError if the node or the answer is missing."""
        return self.call_service(f'{self.target}/{service}', srv_type, request,
                                 f'node {self.target} not found', 'node name')

    def call_service(self, name: str, srv_type, request, absent: str = 'service not found',
                     check: str = 'service name', timeout: float = 0.0):
        """The response of service ``name``; ParamError if it or the answer is missing
        (``absent`` says what that means, ``check`` what to check; the answer may take
        ``timeout``, default the client's timeout)."""
        client = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise ParamError(f'{absent} (no {name} service within {self.timeout:g} s); '
                             f'check the {check} and ROS_DOMAIN_ID')
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=timeout or self.timeout)
        if not future.done() or future.result() is None:
            raise ParamError(f'{name}: no answer within {timeout or self.timeout:g} s')
        return future.result()

    def names(self) -> list[str]:
        from rcl_interfaces.srv import ListParameters
        return sorted(self.call('list_parameters', ListParameters, ListParameters.Request()).result.names)

    def describe(self, name: str):
        from rcl_interfaces.srv import DescribeParameters
        response = self.call('describe_parameters', DescribeParameters,
                             DescribeParameters.Request(names=[name]))
        if not response.descriptors or response.descriptors[0].type == 0:
            raise ParamError(f'parameter {name} not found on {self.target}; '
                             f'`ros2 param list {self.target}` lists them')
        return response.descriptors[0]

    def get(self, name: str):
        from rcl_interfaces.srv import GetParameters
        response = self.call('get_parameters', GetParameters, GetParameters.Request(names=[name]))
        if not response.values or response.values[0].type == 0:
            raise ParamError(f'parameter {name} not set on {self.target}; '
                             f'`ros2 param list {self.target}` lists them')
        return response.values[0]

    def set(self, name: str, value) -> None:
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters
        request = SetParameters.Request(parameters=[Parameter(name=name, value=value)])
        result = self.call('set_parameters', SetParameters, request).results[0]
        if not result.successful:
            raise ParamError(f'setting {name} on {self.target} failed: {result.reason}')


def plain(value) -> object:
    """The Python value of an rcl_interfaces ParameterValue."""
    item = getattr(value, VALUE_FIELDS[value.type])
    return list(item) if value.type >= 5 else item


def parameter_value(text: str, kind: int):
    """``text`` as a ParameterValue of the declared type ``kind`` (a string parameter
    takes the text as typed, so `off` stays 'off'; YAML for everything else)."""
    from rcl_interfaces.msg import ParameterValue
    import yaml
    try:
        parsed = yaml.safe_load(text)
    except yaml.YAMLError:
        parsed = text
    if kind == 4:
        parsed = parsed if isinstance(parsed, str) else text
    elif kind == 3 and isinstance(parsed, int) and not isinstance(parsed, bool):
        parsed = float(parsed)
    elif kind == 8 and isinstance(parsed, list):
        parsed = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x for x in parsed]
    expected = {1: bool, 2: int, 3: float, 4: str}.get(kind, list)
    if not isinstance(parsed, expected) or (expected is int and isinstance(parsed, bool)):
        raise ParamError(f'{text!r} is not a {TYPE_NAMES.get(kind, "value")}; give one')
    value = ParameterValue(type=kind)
    setattr(value, VALUE_FIELDS[kind], parsed)
    return value


def description_lines(name: str, d) -> list[str]:
    """`ros2 param describe` output, as ros2cli prints it."""
    lines = [f'Parameter name: {name}', f'  Type: {TYPE_NAMES.get(d.type, "not set")}']
    if d.description:
        lines.append(f'  Description: {d.description}')
    lines += ['  Constraints:', f'    Read only: {str(d.read_only).lower()}']
    for kind in (*d.floating_point_range, *d.integer_range):
        lines += [f'    Min value: {kind.from_value}', f'    Max value: {kind.to_value}']
        if kind.step:
            lines.append(f'    Step: {kind.step}')
    if d.additional_constraints:
        lines.append(f'    {d.additional_constraints}')
    return lines


def param_verb(client: ParameterClient, verb: str, rest: list[str]) -> list[str]:
    """The output lines of one `ros2 param` verb."""
    if verb == 'list':
        return [f'  {name}' for name in client.names()]
    if verb == 'describe':
        return description_lines(rest[0], client.describe(rest[0]))
    if verb == 'get':
        value = client.get(rest[0])
        return [f'{TYPE_NAMES[value.type].capitalize()} value is: {plain(value)}']
    client.set(rest[0], parameter_value(rest[1], client.describe(rest[0]).type))
    return ['Set parameter successful']


def exit_code(verb: str, action) -> int:
    """Run ``action()`` for `ros2 <verb>`: 0, or the one line of its ParamError and its
    code (1; 2 for a malformed command), 130 on Ctrl-C."""
    try:
        action()
    except ParamError as err:
        print(f'ros2 {verb}: {err}', file=sys.stderr)
        return err.code
    except KeyboardInterrupt:
        return 130
    return 0


def param(argv: list[str]) -> int:
    """`ros2 param list/get/set/describe <node> [name] [value]`; exit 1 with one line on
    failure (node not found, no such parameter, refused value), 2 for a malformed command."""
    def action() -> None:
        verb, node, rest, timeout = param_args(argv)
        client = ParameterClient(node, timeout)
        try:
            print('\n'.join(param_verb(client, verb, rest)))
        finally:
            client.close()
    return exit_code('param', action)


# ---- ros2 service call ---------------------------------------------------------------
def service_type(name: str):
    """The class of ``pkg/srv/Type``; ParamError naming it if it is not installed."""
    import importlib
    parts = name.split('/')
    if len(parts) != 3 or parts[1] != 'srv':
        raise ParamError(f'{name!r} is not a service type; write <package>/srv/<Type>', 2)
    try:
        return getattr(importlib.import_module(f'{parts[0]}.srv'), parts[2])
    except (ImportError, AttributeError):
        raise ParamError(f'service type {name} is not installed; source the workspace', 2) from None


def filled(request, text: str):
    """``request`` with the fields of the YAML mapping ``text`` set (names checked)."""
    import yaml
    try:
        values = yaml.safe_load(text) if text.strip() else {}
    except yaml.YAMLError as err:
        raise ParamError(f'the request is not valid YAML ({getattr(err, "problem", err)}); '
                         "write it as a mapping, e.g. '{run_id: 2, scenario: moderate_lane_change}'", 2) \
            from None
    if not isinstance(values, dict):
        raise ParamError(f'the request {text!r} is not a YAML mapping of field names to values', 2)
    fields = request.get_fields_and_field_types()
    for key, value in values.items():
        if key not in fields:
            raise ParamError(f'{type(request).__name__} has no field {key!r}; fields: '
                             f'{", ".join(fields)}', 2)
        try:
            setattr(request, key, value)
        except (AssertionError, TypeError, ValueError):
            raise ParamError(f'field {key}: {value!r} is not a {fields[key]}', 2) from None
    return request


def service(argv: list[str]) -> int:
    """`ros2 service call <service> <type> [yaml]`, printed as ros2cli does; exit 1 with
    one line when the service or its answer is missing, 2 for a malformed command."""
    def action() -> None:
        args, timeout = timeout_arg(argv)
        if len(args) not in (3, 4) or args[0] != 'call':
            raise ParamError('usage: ros2 service call <service> <pkg/srv/Type> [<request YAML>]', 2)
        srv_type = service_type(args[2])
        request = filled(srv_type.Request(), args[3] if len(args) == 4 else '')
        name = args[1] if args[1].startswith('/') else f'/{args[1]}'
        client = ParameterClient(name, timeout)
        try:
            print(f'requester: making request: {request}\n')
            response = client.call_service(name, srv_type, request, timeout=max(timeout, 60.0))
            print(f'response:\n{response}')
        finally:
            client.close()
    return exit_code('service', action)


def main(argv: list[str]) -> int:
    if len(argv) >= 3 and argv[0] == 'run':
        return run(argv[1], argv[2], argv[3:])
    if argv[:1] == ['pkg']:
        code = pkg(argv[1:])
        if code is not None:
            return code
    if argv[:1] == ['param'] and not {'-h', '--help'} & set(argv):
        return param(argv[1:])
    if argv[:1] == ['service'] and not {'-h', '--help'} & set(argv):
        return service(argv[1:])
    print(USAGE, file=sys.stderr)
    return 0 if {'-h', '--help'} & set(argv) else 2


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))
