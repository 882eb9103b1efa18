"""The names that moved in 0.2 keep working for one release, each with a warning naming
the new one: `ros2 run esc_bringup replay`, `ros2 run esc_plant_sim recorder` /
`bag_recover`, and `from esc_bringup.pipeline import EscPipeline`."""
import importlib
from pathlib import Path
import subprocess
import sys
import warnings

import pytest

from esc_pipeline.pipeline import EscPipeline

ROS2 = str(Path(__file__).resolve().parents[4] / 'scripts' / 'ros2')


@pytest.mark.parametrize(('old', 'new'), [(('esc_bringup', 'replay'), ('esc_ros', 'replay')),
                                          (('esc_plant_sim', 'recorder'), ('esc_ros', 'recorder')),
                                          (('esc_plant_sim', 'bag_recover'),
                                           ('esc_ros', 'bag_recover'))])
def test_a_moved_executable_still_runs_and_names_its_new_home(old, new):
    moved = subprocess.run([ROS2, 'run', *old, '--help'], capture_output=True, text=True,
                           timeout=60)
    current = subprocess.run([ROS2, 'run', *new, '--help'], capture_output=True, text=True,
                             timeout=60)
    assert moved.returncode == 0 == current.returncode, moved.stderr
    assert f'[deprecated] ros2 run {" ".join(old)} is now ros2 run {" ".join(new)}' in moved.stderr
    assert moved.stdout == current.stdout          # the same program behind both names


def test_the_old_pipeline_import_warns_and_gives_the_same_class():
    sys.modules.pop('esc_bringup.pipeline', None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        old = importlib.import_module('esc_bringup.pipeline')
    assert old.EscPipeline is EscPipeline
    assert any(issubclass(w.category, DeprecationWarning) and 'esc_pipeline.pipeline' in str(w.message)
               for w in caught)
