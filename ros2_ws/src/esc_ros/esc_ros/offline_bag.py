"""Writes an offline Recording as a bag with the same bytes the plant node publishes."""
from pathlib import Path
from typing import TYPE_CHECKING

from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from esc_common import topics
from esc_common.signals import SensorSample, TruthSample
from esc_ros.adapters import StepMessages
from esc_ros.bag_io import BagWriter
from esc_ros.conversions import pose_message, sensor_message, step_stamp, truth_message

if TYPE_CHECKING:        # the plant's offline run is the caller's (no package dependency)
    from esc_plant_sim.offline import Recording

PLANT_TOPICS = (topics.CLOCK, topics.SENSORS, topics.PLANT_TRUTH, topics.PLANT_POSE)


def write_recording(rec: 'Recording', path: str | Path, period: float = 0.02,
                    extra_topics: tuple[str, ...] = (), extra: StepMessages | None = None,
                    custom_data: dict[str, str] | None = None) -> Path:
    """The plant's topics of every step, plus what ``extra`` returns for the step (on
    ``extra_topics``, e.g. the ESC's outputs of an offline closed loop)."""
    period_ns = int(round(period * 1e9))
    names = {t: topics.absolute(t) for t in (*PLANT_TOPICS, *extra_topics)}
    bag = BagWriter(path, {names[t]: topics.STACK_TOPICS[t] for t in names},
                    custom_data=custom_data or {'recorder': 'esc_plant_sim/offline_run',
                                                'scenario': rec.scenario.name})
    for k in range(len(rec.time)):
        when = step_stamp(k, period_ns)
        sensor = SensorSample(**{name: rec.sensors[name][k] for name in rec.sensors})
        truth = TruthSample(**{name: rec.truth[name][k] for name in rec.truth})
        bag.write(names[topics.CLOCK], serialize_message(Clock(clock=when)))
        bag.write(names[topics.SENSORS], serialize_message(sensor_message(sensor, period_ns)))
        bag.write(names[topics.PLANT_TRUTH], serialize_message(truth_message(truth, period_ns)))
        bag.write(names[topics.PLANT_POSE], serialize_message(pose_message(truth, period_ns)))
        for topic, msg in (extra(k, when) if extra else ()):
            bag.write(names[topic], serialize_message(msg))
    bag.close()
    return Path(path)
