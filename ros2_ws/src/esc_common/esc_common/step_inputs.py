"""Inputs of a step-driven node, keyed by the step counter of the messages (no ROS).

The *driving* topic (the one a node produces one output per step for) goes through a
:class:`~esc_common.step_gate.StepGate`: only steps that continue its sequence are stored,
so a corrupt counter is never adopted. Other topics are stored only when their step lies
near the driving sequence (``keep`` behind to ``max_gap`` ahead). A resynchronisation
(the source restarted) or :meth:`reset` starts a new epoch and drops every stored input.
Old steps are dropped so memory stays bounded: a table is cut back to its ``keep``
newest steps whenever it holds ``TRIM_SLACK`` more (sorting once per TRIM_SLACK
messages instead of on every one), so it never exceeds keep + TRIM_SLACK entries.
"""
import time
from typing import Any

from esc_common.step_gate import StepGate, Verdict

TRIM_SLACK = 50


class StepInputs:
    """Step-keyed inputs of one node: the driving topic gated, the others windowed."""

    def __init__(self, driving: str, keep: int = 200) -> None:
        self.driving = driving
        self.keep = keep
        self.gate = StepGate()
        self.by_topic: dict[str, dict[int, Any]] = {}
        self.arrival: dict[int, float] = {}
        self.processed = -1            # newest step the node has produced an output for
        self.ignored = 0               # secondary-topic messages outside the window

    def reset(self, first_step: int | None = None) -> None:
        """New epoch (a new run): forget every input and the step sequence (``first_step``
        as in StepGate.reset)."""
        self.gate.reset(first_step)
        self.by_topic.clear()
        self.arrival.clear()
        self.processed = -1
        self.ignored = 0

    def add(self, topic: str, step: int, value: Any) -> Verdict:
        """Store ``value`` of ``topic`` for ``step`` if its counter is plausible."""
        if topic == self.driving:
            verdict = self.gate.check(step)
            if verdict is Verdict.RESYNC:
                self.by_topic.clear()
                self.arrival.clear()
                self.processed = step - 1
            elif verdict is Verdict.REVERT:            # drop the corrupt step jumped to
                table = self.by_topic.get(topic, {})
                for bogus in [s for s in table if s > step]:
                    del table[bogus]
                self.processed = min(self.processed, step - 1)
            if not verdict.accepted:
                return verdict
        elif not self._near_driving(step):
            self.ignored += 1
            return Verdict.REJECT
        table = self.by_topic.setdefault(topic, {})
        if step in table:
            return Verdict.DUPLICATE
        table[step] = value
        self.arrival.setdefault(step, time.time())
        self._trim(table)
        return verdict if topic == self.driving else Verdict.ACCEPT

    def _near_driving(self, step: int) -> bool:
        """A secondary topic's step lies near the driving sequence (``keep`` behind to
        ``max_gap`` ahead of its newest step, or of the epoch's first step before that)."""
        reference = self.gate.last if self.gate.last >= 0 else self.gate.first
        return reference is None or -self.keep <= step - reference <= self.gate.max_gap

    def _trim(self, table: dict[int, Any]) -> None:
        for entries in (table, self.arrival):
            if len(entries) > self.keep + TRIM_SLACK:
                for old in sorted(entries)[:len(entries) - self.keep]:
                    del entries[old]

    def get(self, topic: str, step: int) -> Any:
        """The value of ``topic`` for ``step`` (None if it has not come)."""
        return self.by_topic.get(topic, {}).get(step)

    def newest(self, topic: str, before: int) -> Any:
        """The newest value of ``topic`` with a step below ``before`` (None if none)."""
        table = self.by_topic.get(topic, {})
        steps = [s for s in table if s < before]
        return table[max(steps)] if steps else None

    def pending(self) -> list[int]:
        """Driving steps received but not yet processed, oldest first. The gate stores
        driving steps in increasing order (ACCEPT: after the newest; REVERT: after the one
        before the corrupt jump, which it deletes; RESYNC: into an emptied table), so they
        are the table's last entries."""
        out = []
        for step in reversed(self.by_topic.get(self.driving, {})):
            if step <= self.processed:
                break
            out.append(step)
        return out[::-1]

    def done(self, step: int) -> None:
        """The node has produced its output for ``step``."""
        self.processed = step

    def age(self, step: int) -> float:
        """Wall time since the first input of ``step`` arrived."""
        return time.time() - self.arrival.get(step, time.time())
