"""Reaper of a local Ray instance whose driver died without shutting it down.

``ray.shutdown()`` stops what ``ray.init()`` started, but a driver killed with SIGKILL
(or by the OOM killer) runs no code: Ray's raylet and GCS then exit on their own, while
its dashboard and runtime-env agents live on, re-parented to init. This watcher runs in
its own session beside the driver, notes every process descended from the driver while it
lives, and kills the ones still there once the driver is gone. Linux (/proc) only.

    python -m esc_evaluation.ray_reaper <driver pid>
"""
import os
from pathlib import Path
import signal
import sys
import time

POLL_S = 0.5


def _processes() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, start time in clock ticks: tells a reused pid apart); a zombie
    (exited, not yet reaped by its parent) is not there."""
    out = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(')') + 2:].split()
        if fields[0] != 'Z':
            out[int(entry.name)] = (int(fields[1]), fields[19])
    return out


def descendants(root: int, table: dict[int, tuple[int, str]]) -> dict[int, str]:
    """Every process below ``root`` in ``table``: pid -> start time."""
    children: dict[int, list[int]] = {}
    for pid, (parent, _) in table.items():
        children.setdefault(parent, []).append(pid)
    found, stack = {}, [root]
    while stack:
        for child in children.get(stack.pop(), []):
            if child not in found:
                found[child] = table[child][1]
                stack.append(child)
    return found


def watch(driver: int) -> int:
    """Until ``driver`` exits, remember its descendants; then kill those left. Returns
    how many were killed."""
    me = os.getpid()
    known: dict[int, str] = {}
    started = _processes().get(driver, (0, ''))[1]
    while True:
        table = _processes()
        if table.get(driver, (0, ''))[1] != started or not started:
            break
        known.update(descendants(driver, table))
        known.pop(me, None)
        time.sleep(POLL_S)
    killed = 0
    table = _processes()
    for pid, start in known.items():
        if table.get(pid, (0, ''))[1] == start:
            try:
                os.kill(pid, signal.SIGKILL)
                killed += 1
            except ProcessLookupError:
                pass
    return killed


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or not args[0].isdigit():
        print('usage: python -m esc_evaluation.ray_reaper <driver pid>', file=sys.stderr)
        return 2
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the driver's Ctrl-C is not ours
    watch(int(args[0]))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
