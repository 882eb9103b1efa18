"""bench_foxglove.blink_ratios: the pace while a viewer reads over the pace around it."""
import math

import numpy as np

from esc_bringup.bench_foxglove import blink_ratios


def steps_at(rates: list[tuple[float, float]]) -> np.ndarray:
    """Wall times of steps published at ``rate`` per s over consecutive spans (s, rate)."""
    out, t = [], 0.0
    for span, rate in rates:
        out.extend(t + np.arange(0.0, span, 1.0 / rate))
        t += span
    return np.array(out)


def test_a_viewer_that_slows_the_stack_by_a_fifth_reads_0_8():
    # away 2 s at 150 steps/s, reading 2 s at 120, three times; a slow drift of the
    # machine (x0.96 over the run) cancels between neighbours
    spans = [(2.0, 150.0), (2.0, 120.0), (2.0, 148.0), (2.0, 118.0), (2.0, 146.0),
             (2.0, 116.0), (2.0, 144.0)]
    reading = [(2.0, 4.0), (6.0, 8.0), (10.0, 12.0)]
    out = blink_ratios(steps_at(spans), reading)
    assert out['periods'] == 3 and len(out['ratios']) == 1    # the first and last lack a gap
    assert math.isclose(out['ratio'], 118.0 / 147.0, rel_tol=0.02)


def test_an_unchanged_pace_reads_1_and_short_periods_count_for_nothing():
    t = steps_at([(20.0, 100.0)])
    out = blink_ratios(t, [(1.0, 3.0), (5.0, 7.0), (9.0, 11.0), (13.0, 15.0)])
    assert len(out['ratios']) == 2 and all(math.isclose(r, 1.0, rel_tol=0.02) for r in out['ratios'])
    tiny = blink_ratios(t, [(1.0, 1.5), (2.0, 2.5), (3.0, 3.5)], trim_s=0.25)
    assert tiny['ratios'] == [] and math.isnan(tiny['ratio'])
