"""A Foxglove WebSocket client in a background thread (Python ``websockets``), as the
bus test and the benchmark use it: it connects (retrying until the server is up), keeps
what the server advertises, subscribes to every channel and stores each message frame.

Behaviours a viewer can have: ``read=True`` reads everything; ``read=False`` subscribes
and then never reads (the socket backs up: the server must drop, not wait);
``leave_after_s`` closes the connection that long after the first message;
``niceness`` lowers the client thread's CPU priority (Linux: per thread).
``CountingViewer`` is the benchmark's lean reader, which can also come back.

Frames (Foxglove WebSocket protocol, subprotocol ``foxglove.sdk.v1``): JSON text for
control (``serverInfo``, ``advertise``, ...), binary for data: opcode 1 = message data
(u32 subscription id, u64 log time ns, payload), opcode 2 = time (u64 ns), little endian.
"""
import asyncio
from dataclasses import dataclass, field
import json
import os
import re
import struct
import threading
import time

import websockets
from websockets.sync.client import connect as sync_connect

SUBPROTOCOL = 'foxglove.sdk.v1'
UNKNOWN_CHANNEL = re.compile(r'unknown channel(?: id)?:? (\d+)', re.IGNORECASE)
MESSAGE_DATA = 1
TIME = 2


@dataclass
class Received:
    """What one client got: the advertised channels by the subscription id given to each, message frames as
    (topic, log time ns, payload), the server times, the server's info."""
    server_info: dict = field(default_factory=dict)
    channels: dict[int, dict] = field(default_factory=dict)
    messages: list[tuple[str, int, bytes]] = field(default_factory=list)
    times: list[int] = field(default_factory=list)
    error: str = ''

    def by_topic(self) -> dict[str, list[tuple[int, bytes]]]:
        out: dict[str, list[tuple[int, bytes]]] = {}
        for topic, stamp, payload in self.messages:
            out.setdefault(topic, []).append((stamp, payload))
        return out


class FoxgloveClient:
    """``with FoxgloveClient(port) as client: ...; client.received``."""

    def __init__(self, port: int, read: bool = True, leave_after_s: float | None = None,
                 connect_timeout_s: float = 30.0, niceness: int = 0) -> None:
        self.url = f'ws://127.0.0.1:{port}'
        self.read = read
        self.leave_after_s = leave_after_s
        self.connect_timeout_s = connect_timeout_s
        self.received = Received()
        self.subscribed = threading.Event()       # set once a subscribe op went out
        self._stop = threading.Event()
        self.niceness = niceness
        self._next_id = 0                          # subscription ids, over reconnects
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> 'FoxgloveClient':
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10.0)

    def _run(self) -> None:
        if self.niceness:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), self.niceness)
        asyncio.run(self._main())

    async def _main(self) -> None:
        deadline = time.monotonic() + self.connect_timeout_s
        while not self._stop.is_set():
            try:
                async with websockets.connect(self.url, subprotocols=[SUBPROTOCOL],
                                              max_size=None) as ws:
                    await self._session(ws)
                return
            except OSError as err:
                if time.monotonic() > deadline:
                    self.received.error = f'no server at {self.url}: {err}'
                    return
                await asyncio.sleep(0.05)

    async def _session(self, ws) -> None:
        """Read frames until the client is closed (or leaves); ``read=False`` stops reading
        once subscribed, so the socket backs up."""
        self._first_message: float | None = None
        watcher = asyncio.create_task(self._watch(ws))
        try:
            async for frame in ws:
                if isinstance(frame, str):
                    await self._control(ws, json.loads(frame))
                    if not self.read and self.subscribed.is_set():
                        while not self._stop.is_set():
                            await asyncio.sleep(0.05)
                        return
                elif frame[0] == MESSAGE_DATA:
                    subscription, log_time = struct.unpack_from('<IQ', frame, 1)
                    self.received.messages.append(
                        (self.received.channels[subscription]['topic'], log_time, bytes(frame[13:])))
                    if self._first_message is None:
                        self._first_message = time.monotonic()
                elif frame[0] == TIME:
                    self.received.times.append(struct.unpack_from('<Q', frame, 1)[0])
        except websockets.ConnectionClosed:
            return
        finally:
            watcher.cancel()

    async def _watch(self, ws) -> None:
        """Close the connection when the client is closed, or ``leave_after_s`` after the
        first message."""
        while not self._stop.is_set():
            if self._first_message is not None and self.leave_after_s is not None \
                    and time.monotonic() - self._first_message > self.leave_after_s:
                break
            await asyncio.sleep(0.02)
        await ws.close()

    async def _control(self, ws, op: dict) -> None:
        if op['op'] == 'serverInfo':
            self.received.server_info = op
        elif op['op'] == 'status' and (unknown := UNKNOWN_CHANNEL.search(op.get('message', ''))):
            # the SDK advertises a new channel before it can take subscriptions to it: a
            # client that answers at once is told the channel is unknown; ask again
            channel = int(unknown[1])
            again = [{'id': sid, 'channelId': channel}
                     for sid, c in self.received.channels.items() if c['id'] == channel]
            await asyncio.sleep(0.05)
            await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': again}))
        elif op['op'] == 'advertise':
            subscriptions = []
            for channel in op['channels']:
                self._next_id += 1
                self.received.channels[self._next_id] = channel
                subscriptions.append({'id': self._next_id, 'channelId': channel['id']})
            await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subscriptions}))
            self.subscribed.set()


class CountingViewer:
    """A lean reading viewer for the benchmark (``websockets.sync``, a thread): subscribes
    to every channel and counts each message frame without keeping it, so what it costs
    this machine is little more than receiving; ``leave_after_s`` as in FoxgloveClient,
    ``come_back_after_s`` connects again that long after leaving (a viewer that blinks),
    ``reading`` holds each reading period's (first message, left) in time.time().
    ``with CountingViewer(port) as v: ...; v.frames``."""

    def __init__(self, port: int, leave_after_s: float | None = None,
                 come_back_after_s: float | None = None, niceness: int = 0,
                 connect_timeout_s: float = 30.0) -> None:
        self.url = f'ws://127.0.0.1:{port}'
        self.leave_after_s = leave_after_s
        self.come_back_after_s = come_back_after_s
        self.niceness = niceness
        self.connect_timeout_s = connect_timeout_s
        self.frames = 0
        self.reading: list[tuple[float, float]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> 'CountingViewer':
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=10.0)

    def _run(self) -> None:
        if self.niceness:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), self.niceness)
        deadline = time.monotonic() + self.connect_timeout_s
        while not self._stop.is_set() and time.monotonic() < deadline:
            try:
                with sync_connect(self.url, subprotocols=[SUBPROTOCOL], max_size=None) as ws:
                    self._session(ws)
            except (OSError, websockets.ConnectionClosed):
                time.sleep(0.05)
                continue
            if self.come_back_after_s is None:
                return
            self._stop.wait(self.come_back_after_s)
            deadline = time.monotonic() + self.connect_timeout_s

    def _session(self, ws) -> None:
        first = None
        while not self._stop.is_set():
            if first is not None and self.leave_after_s is not None \
                    and time.monotonic() - first[0] > self.leave_after_s:
                self.reading.append((first[1], time.time()))
                return
            try:
                frame = ws.recv(timeout=0.05)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                op = json.loads(frame)
                if op['op'] == 'advertise':
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': c['id'], 'channelId': c['id']} for c in op['channels']]}))
            elif frame[0] == MESSAGE_DATA:
                self.frames += 1
                if first is None:
                    first = (time.monotonic(), time.time())
