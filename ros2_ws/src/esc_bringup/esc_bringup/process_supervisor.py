"""A small process supervisor standing in for ros2 launch (not installable here).

Starts each node in its own process group, forwards SIGINT/SIGTERM to all of them,
reports a node that exits early on its own, and on exit stops everything (SIGINT, then
SIGTERM, then SIGKILL) so no process is left behind. A process that exits after a stop we
asked for (or forwarded) is not reported: that stop is not a death.
"""
from dataclasses import dataclass, field
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from types import FrameType


@dataclass
class Managed:
    name: str
    process: subprocess.Popen
    log: Path | None
    required: bool = True           # its early death is a failure of the run
    returncode: int | None = field(default=None)
    stopping: bool = False          # we sent it a signal: its exit is not a death


def exit_text(code: int) -> str:
    """'exited with code N' or 'was killed by SIGNAME' (Popen's negative return code)."""
    if code < 0:
        try:
            return f'was killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'was killed by signal {-code}'
    return f'exited with code {code}'


class ProcessSupervisor:
    def __init__(self, log_dir: Path | None = None) -> None:
        self.log_dir = log_dir
        self.processes: dict[str, Managed] = {}
        self.interrupted = ''
        self._previous: dict[int, object] = {}

    def __enter__(self) -> 'ProcessSupervisor':
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._forward)
        return self

    def __exit__(self, *exc) -> None:
        self.stop_all()
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _forward(self, signum: int, _frame: FrameType | None) -> None:
        self.interrupted = signal.Signals(signum).name
        for managed in self.processes.values():
            if managed.process.poll() is None:
                managed.stopping = True
                os.killpg(managed.process.pid, signum)

    def start(self, name: str, argv: list[str], env: dict[str, str] | None = None,
              required: bool = True, niceness: int = 0) -> Managed:
        """Start ``argv``; ``niceness`` > 0 lowers its CPU priority (for processes off the
        critical path, e.g. the recorder, so they cannot delay the control loop)."""
        log = None
        stdout = None
        if self.log_dir is not None:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            log = self.log_dir / f'{name}.log'
            stdout = log.open('w')
        process = subprocess.Popen(argv, env=env, stdout=stdout, stderr=subprocess.STDOUT,
                                   start_new_session=True,
                                   preexec_fn=(lambda: os.nice(niceness)) if niceness else None)
        managed = Managed(name, process, log, required)
        self.processes[name] = managed
        return managed

    def dead(self) -> list[Managed]:
        """Processes that exited (with their return code recorded)."""
        out = []
        for managed in self.processes.values():
            code = managed.process.poll()
            if code is not None:
                managed.returncode = code
                out.append(managed)
        return out

    def wait_for(self, name: str, timeout: float) -> int | None:
        """Wait for ``name`` to exit; stop early (None) if another required node exits on
        its own (one we stopped, or that got a forwarded signal, does not count)."""
        deadline = time.monotonic() + timeout
        target = self.processes[name]
        while time.monotonic() < deadline:
            code = target.process.poll()
            if code is not None:
                target.returncode = code
                return code
            for managed in self.dead():
                if managed is not target and managed.required and not managed.stopping:
                    print(f'[run_stack] {managed.name} {exit_text(managed.returncode)} before '
                          f'{name} finished' + (f'; log: {managed.log}' if managed.log else ''),
                          file=sys.stderr)
                    return None
            time.sleep(0.05)
        print(f'[run_stack] {name} did not finish within {timeout:.0f} s', file=sys.stderr)
        return None

    def stop(self, name: str, timeout: float = 10.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL the process group of ``name``."""
        managed = self.processes[name]
        managed.stopping = True
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            if managed.process.poll() is not None:
                break
            try:
                os.killpg(managed.process.pid, sig)
            except ProcessLookupError:
                break
            try:
                managed.process.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        managed.returncode = managed.process.poll()
        return managed.returncode

    def stop_all(self) -> None:
        for name in reversed(list(self.processes)):
            self.stop(name)
