"""Fill the numba cache of plant and ESC (``esc_common.jit``): every compiled entry point
of the supervisor, and closed loops on every shipped car in which the ESC intervenes, so
that no node, test or benchmark compiles. Every compiled function must have been compiled
by then (a function only a node calls would otherwise compile inside that node's first
steps: a lockstep run's inputs time out meanwhile); the fill fails naming any that was
not. ``scripts/setup`` runs it unless the cache directory of the current code holds its
``COMPLETE`` marker.

    python -m esc_pipeline.compile_cache
"""
import sys
import time

from esc_common import jit
from esc_common.vehicle import vehicle_dir
from esc_pipeline.closed_loop import run_closed_loop
from esc_supervisor.step_maths import compile_all

#: normal driving, and a turn with braking in which the ESC allocates and builds pressure
SCENARIOS = ('moderate_lane_change', 'paper_high_mu_turn_brake')
COMPLETE = 'COMPLETE'      # written last: every version a run needs is in the cache


def uncompiled() -> list[str]:
    """Compiled functions imported so far that have no machine code yet."""
    return sorted(f'{d.py_func.__module__}.{d.py_func.__name__}'
                  for d in jit._COMPILED if not d.signatures)


def main() -> int:
    start = time.perf_counter()
    print(f'compile_cache: compiling plant and ESC into {jit.cache_dir()} '
          '(about a minute, once per change of compiled code)', flush=True)
    compile_all()
    for car in sorted(p.name for p in vehicle_dir().iterdir() if p.is_dir()):
        for scenario in SCENARIOS:
            run_closed_loop(scenario, 'proposed', car)
    missing = uncompiled()
    if missing:
        print('compile_cache: error: not compiled by the fill (add a run that calls them): '
              + ', '.join(missing), file=sys.stderr)
        return 1
    (jit.cache_dir() / COMPLETE).write_text(f'{time.perf_counter() - start:.0f} s\n')
    print(f'compile_cache: done in {time.perf_counter() - start:.0f} s', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
