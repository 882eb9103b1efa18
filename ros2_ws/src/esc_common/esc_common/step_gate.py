"""Plausibility of the step counter that every stack message carries (no ROS).

A node believes a message's ``step`` only if it continues the sequence it is following.
One corrupt counter must never be adopted: a node that jumped to it would ignore every
genuine message after it and the ESC would be off for the rest of the drive.

Rule, for each node's driving input (sensors for the estimator and coordinator, the
vehicle state for the supervisor and identifier):

- ``ACCEPT``: ``0 < step - last <= max_gap`` (gaps up to ``max_gap`` steps are lost
  messages, not a fault).
- ``REVERT``: after a jump of more than one step, a step between the one before the
  jump and the one jumped to arrives next: the jump was a corrupt counter within
  ``max_gap``. The gate goes
  back to the genuine sequence (and forgets the jumped-to step), so one such message
  costs one step, not the ``max_gap`` steps until the genuine counter catches up.
- ``DUPLICATE``: ``step == last`` or a step already accepted: ignored.
- ``LATE``: ``last - max_gap <= step < last``, not seen: arrived out of order, ignored
  (its step has been handled without it).
- ``REJECT``: anything further ahead or behind: ignored with a diagnostic. Rejected steps
  are watched as a *candidate* sequence; when ``resync_count`` of them in a row are
  contiguous (``step = previous + 1``), the source really restarted or jumped (a plant
  restarted mid-drive): the gate ``RESYNC``s to it and accepts that step.

Epochs (run id rule): a run is one contiguous step sequence. A new run starting at
step 0 is announced by ``reset(0)`` (the stack-wide reset between runs, plant_sim's
esc/reset, calls it in every node), after which the first step must lie in
``0 .. max_gap - 1`` (step 0 itself may be lost): a late message of the run before is
rejected like any implausible counter. A node that starts (or restarts) mid-run uses
``reset()``: any first step joins the sequence. Without a reset a new sequence is
adopted only after ``resync_count`` contiguous steps (0.2 s at the defaults), so a
single message, or any number of non-contiguous ones, can never move a node's counter.
"""
from dataclasses import dataclass
from enum import Enum


class Verdict(Enum):
    ACCEPT = 'accept'
    DUPLICATE = 'duplicate'
    LATE = 'late'
    REJECT = 'reject'
    RESYNC = 'resync'
    REVERT = 'revert'

    @property
    def accepted(self) -> bool:
        """The message is to be used (its step is the newest of the sequence now)."""
        return self in (Verdict.ACCEPT, Verdict.RESYNC, Verdict.REVERT)


@dataclass
class StepCounts:
    """Messages a gate did not simply accept (for the diagnostics)."""

    duplicate: int = 0
    late: int = 0
    rejected: int = 0
    resyncs: int = 0


class StepGate:
    """Decides, message by message, whether a step counter continues the sequence."""

    def __init__(self, max_gap: int = 50, resync_count: int = 10) -> None:
        if max_gap < 1 or resync_count < 2:
            raise ValueError(f'step gate: max_gap {max_gap} must be >= 1 and resync_count '
                             f'{resync_count} >= 2')
        self.max_gap = max_gap
        self.resync_count = resync_count
        self.counts = StepCounts()
        self.last = -1                 # newest accepted step; -1 = none yet in this epoch
        self._recent: set[int] = set()
        self._candidate: list[int] = []
        self._jump: tuple[int, int] | None = None     # (last before, step of) a jump > 1
        self.first: int | None = None     # first step of the epoch (None: any)
        self.last_reason = ''

    def reset(self, first_step: int | None = None) -> None:
        """Start a new epoch: the next step is accepted if it lies in ``first_step ..
        first_step + max_gap - 1`` (any step for None)."""
        self.first = first_step
        self.counts = StepCounts()
        self.last = -1
        self._recent.clear()
        self._candidate.clear()
        self._jump = None
        self.last_reason = ''

    @property
    def expected(self) -> int:
        return self.last + 1

    def check(self, step: int) -> Verdict:
        """Classify ``step`` and, if accepted, make it the newest."""
        verdict = self._classify(step)
        if verdict.accepted:
            if verdict is Verdict.REVERT:
                self.last_reason = (f'step counter jump from {self._jump[0]} to {self._jump[1]} '
                                    f'reverted: {step} continues the sequence')
                self._recent.discard(self._jump[1])
                self._jump = None
            elif verdict is Verdict.ACCEPT and self.last >= 0:
                self._jump = (self.last, step) if step - self.last > 1 else None
            if verdict is Verdict.RESYNC:
                self.last_reason = (f'step counter resynchronised from {self.last} to {step} after '
                                    f'{self.resync_count} contiguous steps')
                self._recent.clear()
                self.counts.resyncs += 1
            self._candidate.clear()
            self.last = step
            self._recent.add(step)
            self._recent = {s for s in self._recent if s >= step - self.max_gap}
        elif verdict is Verdict.DUPLICATE:
            self.counts.duplicate += 1
            self.last_reason = f'duplicate step {step} ignored'
        elif verdict is Verdict.LATE:
            self.counts.late += 1
            self.last_reason = f'late step {step} ignored (newest {self.last})'
        else:
            self.counts.rejected += 1
            self.last_reason = (f'implausible step {step} rejected (expected {self.expected}, '
                                f'accepted range {self.expected}..{self.last + self.max_gap})')
        return verdict

    def _classify(self, step: int) -> Verdict:
        if self.last < 0:
            if self.first is None or 0 <= step - self.first < self.max_gap:
                return Verdict.ACCEPT
            return self._candidate_verdict(step)
        ahead = step - self.last
        if 0 < ahead <= self.max_gap:
            return Verdict.ACCEPT
        if step in self._recent:
            return Verdict.DUPLICATE
        if self._jump is not None and self._jump[0] < step < self._jump[1]:
            return Verdict.REVERT
        if -self.max_gap <= ahead < 0:
            return Verdict.LATE
        return self._candidate_verdict(step)

    def _candidate_verdict(self, step: int) -> Verdict:
        """REJECT, or RESYNC once resync_count rejected steps in a row were contiguous."""
        if self._candidate and step != self._candidate[-1] + 1:
            self._candidate.clear()
        self._candidate.append(step)
        if len(self._candidate) >= self.resync_count:
            return Verdict.RESYNC
        return Verdict.REJECT
