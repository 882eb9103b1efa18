"""Fill the numba cache of plant and ESC (``esc_common.jit``): a short offline closed loop
on every shipped car and every compiled entry point of the supervisor, so that no node,
test or benchmark compiles. ``scripts/setup`` runs it unless the cache directory of the
current code holds its ``COMPLETE`` marker.

    python -m esc_pipeline.compile_cache
"""
import time

from esc_common.jit import cache_dir
from esc_common.vehicle import vehicle_dir
from esc_pipeline.closed_loop import run_closed_loop
from esc_supervisor.step_maths import compile_all

SCENARIO = 'moderate_lane_change'
COMPLETE = 'COMPLETE'      # written last: every version a run needs is in the cache


def main() -> int:
    start = time.perf_counter()
    print(f'compile_cache: compiling plant and ESC into {cache_dir()} '
          '(about a minute, once per change of compiled code)', flush=True)
    compile_all()
    for car in sorted(p.name for p in vehicle_dir().iterdir() if p.is_dir()):
        run_closed_loop(SCENARIO, 'proposed', car)
    (cache_dir() / COMPLETE).write_text(f'{time.perf_counter() - start:.0f} s\n')
    print(f'compile_cache: done in {time.perf_counter() - start:.0f} s', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
