"""Bags recorded before a message's VERSION bump still read: every reader decodes with the
definitions stored in the bag, and replay refuses them with the topic named."""
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from esc_common import topics
from esc_interfaces.msg import BrakeCommand
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import definition_mismatches

#: esc_interfaces/msg/BrakeCommand as recorded by VERSION 3 (before allocation_saturated)
BRAKE_COMMAND_V3 = """uint16 VERSION=3
std_msgs/Header header
uint16 version
uint64 step
float64[4] pressure
float64[4] esc_pressure
float64 driver_pressure
bool[4] slip_limited
bool esc_active
bool safe_state
bool master_relative
"""


def write_v3_bag(path: Path, steps: int = 5) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(BRAKE_COMMAND_V3, 'esc_interfaces/msg/BrakeCommand'))
    msg_type = store.types['esc_interfaces/msg/BrakeCommand']
    header = store.types['std_msgs/msg/Header']
    stamp = store.types['builtin_interfaces/msg/Time']
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topics.absolute(topics.BRAKE_COMMAND),
                                     'esc_interfaces/msg/BrakeCommand', typestore=store)
        for k in range(steps):
            msg = msg_type(header=header(stamp=stamp(sec=0, nanosec=20_000_000 * k), frame_id=''),
                           version=3, step=k, pressure=np.full(4, 1e5 * k),
                           esc_pressure=np.zeros(4), driver_pressure=1e5 * k,
                           slip_limited=np.zeros(4, dtype=bool), esc_active=False,
                           safe_state=False, master_relative=False)
            writer.write(conn, 20_000_000 * k, store.serialize_cdr(msg, conn.msgtype))


def test_a_version_3_brake_command_bag_still_reads(tmp_path):
    assert BrakeCommand.VERSION == 4
    bag = tmp_path / 'v3'
    write_v3_bag(bag)
    series = bag_series(bag, topics.BRAKE_COMMAND, ('pressure', 'driver_pressure', 'safe_state'))
    assert list(series['step']) == [0, 1, 2, 3, 4]
    assert np.all(series['pressure'][3] == 3e5)
    assert not series['safe_state'].any()
    # its CDR does not fit today's type: replay refuses it, naming the topic
    assert definition_mismatches(bag) == [
        f'{topics.absolute(topics.BRAKE_COMMAND)} (esc_interfaces/msg/BrakeCommand)']
