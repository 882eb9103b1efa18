"""Step counters: a corrupt counter is never adopted; a restarted source is, after a run."""
import pytest

from esc_common.step_gate import StepGate, Verdict
from esc_common.step_inputs import TRIM_SLACK, StepInputs


def feed(gate: StepGate, steps) -> list[Verdict]:
    return [gate.check(s) for s in steps]


def test_far_ahead_or_behind_single_counter_is_rejected_and_not_adopted():
    gate = StepGate()
    feed(gate, range(100))
    assert gate.check(1100) is Verdict.REJECT
    assert gate.check(100) is Verdict.ACCEPT          # the genuine sequence goes on
    assert gate.check(5) is Verdict.REJECT            # far behind
    assert gate.check(101) is Verdict.ACCEPT and gate.last == 101
    assert gate.counts.rejected == 2


def test_duplicates_and_late_messages_are_ignored():
    gate = StepGate()
    feed(gate, range(10))
    assert gate.check(9) is Verdict.DUPLICATE
    assert gate.check(12) is Verdict.ACCEPT           # 10 and 11 lost: a gap, not a fault
    assert gate.check(13) is Verdict.ACCEPT           # the jump is confirmed
    assert gate.check(11) is Verdict.LATE
    assert gate.check(13) is Verdict.DUPLICATE
    assert gate.last == 13


def test_restarted_source_is_adopted_after_contiguous_steps_only():
    gate = StepGate(resync_count=10)
    feed(gate, range(500))
    verdicts = feed(gate, range(0, 10))               # a plant restarted at step 0
    assert verdicts[:9] == [Verdict.REJECT] * 9 and verdicts[9] is Verdict.RESYNC
    assert gate.check(10) is Verdict.ACCEPT
    # scattered corrupt counters never add up to a resynchronisation
    gate = StepGate(resync_count=10)
    feed(gate, range(100))
    for k in range(100, 200):
        assert gate.check(k).accepted
        assert gate.check(5000 + 3 * k) is Verdict.REJECT


def test_reset_starts_a_new_epoch_at_step_zero():
    gate = StepGate()
    feed(gate, range(300))
    gate.reset(0)
    assert gate.check(0) is Verdict.ACCEPT and gate.check(1) is Verdict.ACCEPT


def test_after_a_reset_a_late_message_of_the_old_run_cannot_start_the_new_one():
    gate = StepGate(max_gap=50)
    feed(gate, range(300))
    gate.reset(0)
    assert gate.check(299) is Verdict.REJECT          # the old run's, delivered late
    assert gate.check(2) is Verdict.ACCEPT            # steps 0 and 1 of the new run lost
    assert gate.check(3) is Verdict.ACCEPT and gate.last == 3
    gate.reset(0)
    assert gate.check(50) is Verdict.REJECT and gate.check(49) is Verdict.ACCEPT
    gate.reset()                                      # a node started mid-run joins anywhere
    assert gate.check(1234) is Verdict.ACCEPT


def test_after_a_reset_secondary_inputs_of_the_old_run_are_not_stored():
    inputs = StepInputs('sensors', keep=200)
    for step in range(400):
        inputs.add('sensors', step, step)
        inputs.add('tires', step, step)
    inputs.reset(0)
    assert inputs.add('tires', 399, 'old') is Verdict.REJECT
    assert inputs.add('tires', 0, 'new') is Verdict.ACCEPT
    assert inputs.get('tires', 399) is None and inputs.get('tires', 0) == 'new'


def test_bad_gate_parameters_are_refused():
    with pytest.raises(ValueError, match='max_gap'):
        StepGate(max_gap=0)


def test_inputs_keep_only_plausible_steps_and_drop_old_ones():
    inputs = StepInputs('sensors', keep=20)
    for k in range(50):
        inputs.add('sensors', k, k)
        inputs.add('tires', k, k)
        inputs.done(k)
    assert inputs.add('sensors', 1050, 'poison') is Verdict.REJECT
    assert inputs.add('tires', 1050, 'poison') is Verdict.REJECT
    assert inputs.pending() == [] and inputs.newest('tires', 10_000) == 49
    assert len(inputs.by_topic['sensors']) <= 20 + TRIM_SLACK
    assert inputs.add('sensors', 50, 50) is Verdict.ACCEPT and inputs.pending() == [50]


def test_every_table_stays_bounded_over_a_long_drive():
    """Ten minutes at 50 Hz with every input of the coordinator, lost and late messages
    included: no table holds more than keep + TRIM_SLACK steps."""
    inputs = StepInputs('sensors', keep=200)
    largest = 0
    for k in range(30_000):
        if k % 97 == 0:
            continue                                  # a lost sample
        inputs.add('sensors', k, k)
        for topic in ('state', 'command', 'tires'):
            inputs.add(topic, k, k)
        if k % 13 == 0:
            inputs.add('tires', k - 3, 'late')
        for step in inputs.pending():
            inputs.done(step)
        largest = max(largest, len(inputs.arrival), *map(len, inputs.by_topic.values()))
    assert largest <= 200 + TRIM_SLACK
    assert inputs.get('sensors', 29_999) == 29_999 and inputs.pending() == []


def test_inputs_resync_drops_the_old_epoch():
    inputs = StepInputs('sensors')
    for k in range(100):
        inputs.add('sensors', k, k)
        inputs.done(k)
    for k in range(10):
        inputs.add('sensors', k, f'new {k}')
    assert inputs.pending() == [9] and inputs.get('sensors', 9) == 'new 9'
    assert inputs.get('sensors', 99) is None


def test_a_corrupt_counter_within_the_gap_costs_one_step():
    """Step 40 ahead (inside max_gap): accepted at first, then the genuine next step
    reverts the jump; the genuine sequence goes on and the jumped-to step is forgotten."""
    inputs = StepInputs('sensors')
    for k in range(100):
        assert inputs.add('sensors', k, k) is Verdict.ACCEPT
        inputs.done(k)
    assert inputs.add('sensors', 140, 'corrupt') is Verdict.ACCEPT
    inputs.done(140)
    assert inputs.add('sensors', 101, 101) is Verdict.REVERT
    assert inputs.pending() == [101] and inputs.get('sensors', 140) is None
    inputs.done(101)
    for k in range(102, 150):
        assert inputs.add('sensors', k, k) is Verdict.ACCEPT, k       # 140 included
        inputs.done(k)


def test_a_genuine_gap_is_kept():
    gate = StepGate()
    feed(gate, range(10))
    assert gate.check(15) is Verdict.ACCEPT                # 10-14 lost
    assert gate.check(16) is Verdict.ACCEPT and gate.check(11) is Verdict.LATE


def test_inputs_report_a_resync():
    inputs = StepInputs('sensors')
    for k in range(100):
        inputs.add('sensors', k, k)
        inputs.done(k)
    verdicts = [inputs.add('sensors', k, k) for k in range(10)]
    assert verdicts[-1] is Verdict.RESYNC
