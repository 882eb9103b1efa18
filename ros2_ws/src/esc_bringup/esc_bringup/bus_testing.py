"""Helpers for bus-level tests: real node processes in an isolated ROS_DOMAIN_ID, an
in-process rclpy node on its own Context, and bag readers returning arrays.

Used by pytest; every process is started in its own group and killed on exit even when
the test fails.
"""
from collections.abc import Iterator
import contextlib
from pathlib import Path
import socket

import domain_coordinator

from esc_bringup.graph import InProcessNode, wait_for_graph, wait_until
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.stack_processes import executable, node_env, params_file, ros_args, start_stack

__all__ = ['InProcessNode', 'free_port', 'free_ports', 'isolated_domain', 'realtime_stack', 'start_node',
           'wait_for_graph', 'wait_until']


@contextlib.contextmanager
def isolated_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID no other test run on this machine holds."""
    with domain_coordinator.domain_id() as domain:
        yield domain


def free_ports(count: int = 1) -> list[int]:
    """``count`` different TCP ports on 127.0.0.1 that nothing listens on now (the OS
    picks them, all probes open at once so they differ)."""
    with contextlib.ExitStack() as stack:
        probes = [stack.enter_context(socket.socket()) for _ in range(count)]
        for probe in probes:
            probe.bind(('127.0.0.1', 0))
        return [probe.getsockname()[1] for probe in probes]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    return free_ports(1)[0]


def start_node(sup: ProcessSupervisor, package: str, exe: str, domain: int,
               params: dict, config: str | None = None, name: str | None = None) -> None:
    file = params_file(package, config) if config else None
    sup.start(name or exe, [executable(package, exe), *ros_args(params, file)], node_env(domain))


def realtime_stack(work: Path, sup: ProcessSupervisor, domain: int, scenario: str,
                   time_scale: float) -> Path:
    """The whole stack (proposed ESC) and a real-time plant at ``time_scale``, started
    and stepping (logs under ``work/logs``); returns the bag the recorder writes."""
    bag = work / 'bag'
    start_stack(sup, domain, 'proposed', bag, {})
    start_node(sup, 'esc_plant_sim', 'plant_sim', domain,
               {'scenario': scenario, 'mode': 'realtime', 'time_scale': time_scale,
                'wait_for_controller': True, 'wait_for_subscribers': 3}, 'plant_sim.yaml')
    log = work / 'logs' / 'plant_sim.log'
    if not wait_until(lambda: log.exists() and 'stepping' in log.read_text(), 60):
        raise RuntimeError(f'the plant did not start stepping within 60 s; logs in {log.parent}')
    return bag
