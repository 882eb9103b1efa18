"""The task a Ray worker runs for campaign rows (one or a few runs per task).

Ray sends this module's function by value (``cloudpickle.register_pickle_by_value``), so
a worker needs no installed or sourced workspace to unpickle it: on a cluster the
workspace's ``src`` folder arrives as the job's ``working_dir`` (Ray's runtime
environment), and the task puts each package folder in it on ``sys.path`` before it
imports the campaign's code. Where the workspace is sourced (a local Ray), the imports
find it as they are. The numba cache is each worker's own (``esc_common.jit``: a cache
folder per version of the compiled code); a worker that has none compiles once.
"""
from typing import Any


def run_rows(items: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows of one task's runs, in order."""
    import os
    import sys
    try:
        from esc_evaluation.campaign_run import execute
    except ImportError:
        # the working_dir is on sys.path, where each package folder (holding setup.py
        # and the package) imports as an empty namespace package: forget those
        root = os.getcwd()
        for name in sorted(os.listdir(root)):
            if name.startswith('esc_') and os.path.isdir(os.path.join(root, name, name)):
                sys.path.insert(0, os.path.join(root, name))
        for module in [m for m in sys.modules if m.startswith('esc_')]:
            del sys.modules[module]
        from esc_evaluation.campaign_run import execute
    return [execute(inputs) for inputs in items]


def noop() -> None:
    """A task that does nothing: Ray's own per-task cost (bench_campaign)."""
