"""The Foxglove WebSocket server that serves stack topics live (Foxglove's Python SDK,
``foxglove-sdk``), shared by the foxglove_bridge node and the recorder.

Each topic is a channel with its ``ros2msg`` schema (the installed .msg definition with
every type it uses) and the CDR bytes exactly as received, at the message's header stamp
(``bridge_topics.BridgeTopic``); the server's time follows the clock topic (Capability
Time). Each client has its own bounded queue in the SDK (``backlog`` messages, the oldest
is dropped when it is full), so a slow client loses messages and a vanished one is just
gone: logging a message never waits for a client. The SDK's sending threads run at
SCHED_IDLE (Linux): they take CPU only when no other thread of the machine wants it, so
a viewer slows its own view before the stack. No ROS here: the caller subscribes and
hands over the bytes.
"""
from collections.abc import Callable
import os
import threading
import time

import foxglove
from foxglove.websocket import Capability

from esc_ros.bridge_topics import BridgeTopic

#: s a client's subscriptions must be unchanged before it counts as a ready viewer
VIEWER_SETTLE_S = 0.5
#: s the server lingers at close while a client reads, so its queue goes out
CLOSE_LINGER_S = 0.5


def own_threads() -> set[int]:
    """The thread ids of this process (Linux; empty elsewhere)."""
    try:
        return {int(t) for t in os.listdir('/proc/self/task')}
    except OSError:
        return set()


def sdk_threads() -> set[int]:
    """The threads of the SDK's runtime in this process (tokio's workers, named so), which
    a first server starts and later ones reuse."""
    out = set()
    for tid in own_threads():
        try:
            with open(f'/proc/self/task/{tid}/comm') as f:
                if f.read().startswith('tokio'):
                    out.add(tid)
        except OSError:
            pass
    return out


def idle(threads: set[int]) -> int:
    """Put ``threads`` on SCHED_IDLE where the OS has it; how many were."""
    if not hasattr(os, 'SCHED_IDLE'):
        return 0
    done = 0
    for tid in threads:
        try:
            os.sched_setscheduler(tid, os.SCHED_IDLE, os.sched_param(0))
            done += 1
        except OSError:           # gone already, or not permitted
            pass
    return done


class LiveServer:
    """``serve(topic, type)`` gives the function to call with each received CDR message;
    ``close()`` stops the server. A port in use raises ValueError naming it (what to do
    next included); ``port`` 0 takes any free port (``self.port`` says which). The log
    says when a client starts and stops reading; ``viewer_ready()`` says whether some
    client reads (what a viewer such as Foxglove subscribes to: the topics its panels
    use) and the SDK delivers to it."""

    def __init__(self, name: str, address: str, port: int, backlog: int, logger,
                 clock_topic: str, now_ns: Callable[[], int], parameter: str = 'port') -> None:
        self.clock_topic = clock_topic
        self.now_ns = now_ns
        self.logger = logger
        self.reading: dict[int, int] = {}      # client id -> channels subscribed
        self._subscribed: dict[int, foxglove.Channel] = {}   # channel id -> channel read
        self._last_subscribe = 0.0             # time.monotonic() of the last subscription
        self._lock = threading.Lock()
        self.context = foxglove.Context()
        before = own_threads()
        try:
            self.server = foxglove.start_server(
                name=name, host=address, port=port, capabilities=[Capability.Time],
                supported_encodings=['cdr'], server_listener=self,
                context=self.context, message_backlog_size=backlog)
        except RuntimeError as err:            # the SDK's FoxgloveError: bind failed
            raise ValueError(f'{parameter}: {port} on {address}: {str(err).split(": ", 1)[-1]}; '
                             f'give a free port (-p {parameter}:=8766) or stop what holds it') \
                from None
        self.port = self.server.port
        # the SDK's sending threads (started with the first server of the process) run at
        # SCHED_IDLE: CPU only when no other thread wants it (threads they start inherit it)
        self.idle_threads = idle((own_threads() - before) | sdk_threads())
        self.served: dict[str, BridgeTopic] = {}
        self.channels: list[foxglove.Channel] = []

    def serve(self, topic: str, type_name: str, every: int = 1) -> Callable[[bytes], None]:
        """A channel for ``topic`` (resolved name) of ``type_name``, decimated to the first
        and every ``every``-th message; raises LookupError / ValueError for a type whose
        definition is not installed."""
        served = BridgeTopic(topic, type_name, every)
        channel = foxglove.Channel(
            topic, message_encoding='cdr', context=self.context,
            schema=foxglove.Schema(name=served.type_name, encoding='ros2msg',
                                   data=served.schema.encode()))
        broadcast = self.server.broadcast_time if topic == self.clock_topic else None
        now_ns, log = self.now_ns, channel.log

        def on_message(data: bytes) -> None:
            when = served.take(data, now_ns)
            if when is not None:
                log(data, log_time=when)
                if broadcast is not None:
                    broadcast(when)
        self.served[topic] = served
        self.channels.append(channel)
        return on_message

    def on_subscribe(self, client, channel) -> None:
        """(SDK thread) a client subscribed to a channel."""
        with self._lock:
            self.reading[client.id] = self.reading.get(client.id, 0) + 1
            first = self.reading[client.id] == 1
            self._last_subscribe = time.monotonic()
            self._subscribed.update((c.id(), c) for c in self.channels if c.id() == channel.id)
        if first:
            self.logger.info(f'client {client.id} reading (first channel {channel.topic})')

    def on_unsubscribe(self, client, channel) -> None:
        """(SDK thread) a client unsubscribed from a channel or left."""
        with self._lock:
            self.reading[client.id] = self.reading.get(client.id, 1) - 1
            gone = self.reading[client.id] <= 0
            if gone:
                self.reading.pop(client.id, None)
        if gone:
            self.logger.info(f'client {client.id} stopped reading')

    def viewer_ready(self, settle_s: float = VIEWER_SETTLE_S) -> bool:
        """A client reads, its last subscription is ``settle_s`` old (a viewer subscribes
        to its panels' topics in one go) and the SDK delivers every channel subscribed
        (it registers the client a moment after telling us)."""
        with self._lock:
            if not self.reading or time.monotonic() - self._last_subscribe < settle_s:
                return False
            read = [c for c in self._subscribed.values() if c.has_sinks()]
            return bool(read) and len(read) == len(self._subscribed)

    def counts(self) -> dict[str, str]:
        """Messages served / received per topic."""
        return {name: f'{t.sent}/{t.received}' for name, t in self.served.items()}

    def close(self, linger_s: float = CLOSE_LINGER_S) -> None:
        """Stop serving: while a client reads, first ``linger_s`` for the SDK to send what
        its queue holds (stopping the server drops it), then close every channel."""
        if self.reading:
            time.sleep(linger_s)
        for channel in self.channels:
            channel.close()
        self.server.stop()
