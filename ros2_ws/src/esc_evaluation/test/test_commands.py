"""The evaluation commands end to end, offline (the bus runs are the same code on the
same topics; test_bus_esc.py shows bus == offline)."""
import json

import pytest

from esc_evaluation import fault_suite, fmvss, paper


@pytest.mark.parametrize('vehicle', ['d_class_sedan', 'mid_size_suv'])
def test_fmvss126_verdicts_for_the_esc_and_the_bare_car(tmp_path, vehicle):
    for variant, expected in (('proposed', True), ('none', False)):
        out = tmp_path / variant
        assert fmvss.main(['--variant', variant, '--offline', '--amplitudes', '150', '270',
                           '--vehicle', vehicle, '--out', str(out),
                           '--bags', str(tmp_path / f'bags_{variant}')]) == 0
        report = json.loads((out / 'report.json').read_text())
        assert report['passed'] is expected and report['vehicle'] == vehicle
        assert 20.0 < report['A_deg'] < 30.0
        assert len(report['runs']) == 4
        assert (out / 'report.md').is_file() and (out / 'swd_criteria.png').stat().st_size > 10000
    proposed = json.loads((tmp_path / 'proposed' / 'report.json').read_text())
    assert proposed['margins']['yaw_ratio_1000'] > 0.0
    assert proposed['margins']['lateral_displacement_m'] > 0.0


def test_reproduce_paper_writes_tables_figures_and_claims(tmp_path):
    assert paper.main(['--offline', '--out', str(tmp_path / 'out'),
                       '--bags', str(tmp_path / 'bags')]) == 0
    result = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    high = result['metrics']['paper_high_mu_turn_brake']
    assert high['none']['spin_out'] and not high['proposed']['spin_out']
    assert len(result['claims']) >= 10
    for name in ('fig6a_high_mu.png', 'fig6b_low_mu.png', 'fig7_ablations.png', 'metrics.md'):
        assert (tmp_path / 'out' / name).stat().st_size > 1000


@pytest.mark.parametrize(('command', 'flags'), [(fmvss.main, ['--offline', '--vehicle']),
                                              (paper.main, ['--offline', '--vehicle']),
                                              (fault_suite.main, ['--plant-vehicle'])])
def test_an_unknown_vehicle_is_refused_before_any_run(tmp_path, capsys, command, flags):
    with pytest.raises(SystemExit) as stop:
        command([*flags, 'no_such_car', '--out', str(tmp_path / 'out')])
    assert stop.value.code == 2
    assert "vehicle 'no_such_car' not found" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())
