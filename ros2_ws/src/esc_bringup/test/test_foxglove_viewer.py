"""esc_ros.foxglove_server without ROS: a LiveServer serves what it is handed, with
decimation and the header stamp as log time, says when a viewer reads,
refuses a port in use in one line, runs its sending threads at SCHED_IDLE; the
benchmark's CountingViewer counts every message and blinks (leaves and comes back)."""
import logging
import os
import struct
import time

import pytest

from esc_bringup.bus_testing import wait_until
from esc_bringup.foxglove_client import CountingViewer, FoxgloveClient
from esc_ros.foxglove_server import LiveServer, sdk_threads

TYPE = 'std_msgs/msg/Header'


def header(sec: int, nanosec: int = 0) -> bytes:
    """CDR (little endian) of a std_msgs/Header with frame_id 'x'."""
    return b'\x00\x01\x00\x00' + struct.pack('<iII', sec, nanosec, 2) + b'x\x00'


def server(port: int = 0) -> LiveServer:
    return LiveServer('test', '127.0.0.1', port, 100000, logging.getLogger('test'), '/clock',
                      time.time_ns)


def test_served_messages_carry_their_stamp_and_decimation_drops_between():
    live = server()
    try:
        every = live.serve('/a', TYPE)
        third = live.serve('/b', TYPE, every=3)
        with FoxgloveClient(live.port) as client:
            assert wait_until(live.viewer_ready, 10)
            for k in range(9):
                every(header(k, 5))
                third(header(k, 5))
            assert wait_until(lambda: len(client.received.messages) >= 12, 10)
        got = client.received.by_topic()
        assert [t for t, _ in got['/a']] == [k * 1_000_000_000 + 5 for k in range(9)]
        assert [t for t, _ in got['/b']] == [k * 1_000_000_000 + 5 for k in (0, 3, 6)]
        assert got['/a'][4][1] == header(4, 5)                       # the bytes as handed
        assert live.counts() == {'/a': '9/9', '/b': '3/9'}
        assert wait_until(lambda: not live.viewer_ready(), 10)        # the viewer left
    finally:
        live.close()


def test_a_port_in_use_is_one_line_naming_it():
    live = server()
    try:
        with pytest.raises(ValueError, match=rf'^port: {live.port} on 127.0.0.1: .*free port'):
            server(live.port)
    finally:
        live.close()


def test_the_counting_viewer_counts_everything_and_blinks():
    live = server()
    try:
        send = live.serve('/a', TYPE)
        with CountingViewer(live.port, leave_after_s=0.3, come_back_after_s=0.3) as viewer:
            assert wait_until(live.viewer_ready, 10)
            deadline = time.monotonic() + 30.0
            k = 0
            while len(viewer.reading) < 2 and time.monotonic() < deadline:
                send(header(k))
                k += 1
                time.sleep(0.005)
        assert len(viewer.reading) >= 2                     # read, left, came back, read
        assert all(b > a for a, b in viewer.reading)
        assert 0 < viewer.frames < k
    finally:
        live.close()


@pytest.mark.skipif(not hasattr(os, 'SCHED_IDLE'), reason='Linux scheduling classes')
def test_the_servers_sending_threads_get_cpu_only_when_nothing_else_wants_it():
    # (a server started earlier in this process may have started the SDK's runtime)
    live = server()
    try:
        assert live.idle_threads >= 1 and sdk_threads()
        # (a helper thread of the runtime may exit between the two looks)
        assert all(os.sched_getscheduler(t) == os.SCHED_IDLE for t in sdk_threads())
        assert os.sched_getscheduler(0) != os.SCHED_IDLE            # the caller's own is left
    finally:
        live.close()
