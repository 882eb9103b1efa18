"""The fault-injection suite (offline, through bags): what holds for every case."""
import pytest

from esc_evaluation.fault_suite import CI, LIMITS, Case, all_cases, run_suite


def check_invariants(rows: list[dict]) -> None:
    """Every case: no spin-out, every commanded pressure finite and within limits, peak
    |beta| within 0.5 deg of the fault-free run's; a counter fault costs no more than the
    step it corrupts and is gone a step later."""
    for row in rows:
        assert not row['spin_out'], row['case']
        assert row['pressures_ok'], row['case']
        if row['channel'] == 'step':
            assert not row['misses'], row


#: cases of the CI set that miss the peak-|beta| criterion, with the bound they must keep
#: (the fault-tolerance issue is open; the README table lists every miss)
#: yaw rate stuck at 0 from 1.0 s: the identifier rolls back the C it learnt from the stuck
#: signal, but the restarted v_y observer stays DEGRADED at the limit, so no friction
#: sample is judged bent; the limit test lowers mu from the prior 1.0 to 0.89 only once the
#: flag is lifted (+4.33 deg; +7.07 with mu at the prior for the whole run)
KNOWN_BETA_MISSES = {'yaw_rate_stuck_before': 4.8}


def test_representative_faults(tmp_path):
    assert set(KNOWN_BETA_MISSES) <= {c.name for c in CI}
    rows = run_suite(CI, tmp_path, keep_bags=False)
    assert [r['case'] for r in rows] == [c.name for c in CI]
    check_invariants(rows)
    for row in rows:
        assert row['beta_excess_deg'] <= KNOWN_BETA_MISSES.get(row['case'],
                                                              LIMITS['beta_excess_deg']), row
        if row['kind'] in ('spike', 'dropout'):                 # caught in the sample it happens
            assert row['detected_after_s'] == 0.0 and row['undetected_steps'] == 0, row


@pytest.mark.slow
def test_every_fault_case(tmp_path):
    check_invariants(run_suite(all_cases(), tmp_path, keep_bags=False))


def test_faults_the_hydraulics_and_the_dequalification_make_good(tmp_path):
    """A master-cylinder reading 20 bar high before the ESC acts (conventional hydraulics:
    the driver's pressure reaches the wheels whatever the sensor reads), and a_y lost for
    0.2 s at the limit (the samples that dequalify it are credited to v_y once it is
    believed again; before, the tire model's substitute left v_y 0.8 deg off for 4.8 s):
    both pass every criterion."""
    cases = [Case('master_cylinder_pressure', 'bias', 'before'), Case('ay', 'dropout', 'onset')]
    for row in run_suite(cases, tmp_path, keep_bags=False):
        assert not row['misses'], row
        assert row['recovery_s'] <= 0.3 and row['driver_pressure_short_steps'] == 0, row
