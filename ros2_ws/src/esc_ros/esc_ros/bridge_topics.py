"""What the Foxglove bridge serves per topic, without ROS or the SDK: the channel's
schema, which messages go out (decimation) and the time each one carries.

A message whose type starts with std_msgs/Header (or is a Clock) goes out at its
header stamp, read from the CDR bytes as received; any other at the bridge's clock.
"""
from collections.abc import Callable
from dataclasses import dataclass, field

from esc_ros.bag_io import stamp_of
from esc_ros.msg_definitions import fields, full_name, ros2msg_schema

STAMP_FIRST = ('std_msgs/msg/Header', 'builtin_interfaces/msg/Time')


def stamped_first(type_name: str) -> bool:
    """True when a message of ``type_name`` starts with a stamp (a Header or a Time)."""
    first = fields(type_name)[:1]
    return bool(first) and first[0].type in STAMP_FIRST and first[0].array is None


@dataclass
class BridgeTopic:
    """One served topic: ``name`` as resolved on the bus, ``every`` the decimation (1:
    every message, n: the first and every n-th after it)."""
    name: str
    type_name: str
    every: int = 1
    received: int = 0
    sent: int = 0
    schema: str = field(init=False)
    stamped: bool = field(init=False)

    def __post_init__(self) -> None:
        self.type_name = full_name(self.type_name)
        self.schema = ros2msg_schema(self.type_name)
        self.stamped = stamped_first(self.type_name)

    def take(self, cdr: bytes, now_ns: Callable[[], int]) -> int | None:
        """The log time (ns) of a received message, or None if decimation drops it."""
        self.received += 1
        if (self.received - 1) % self.every:
            return None
        self.sent += 1
        return stamp_of(cdr) if self.stamped else now_ns()

