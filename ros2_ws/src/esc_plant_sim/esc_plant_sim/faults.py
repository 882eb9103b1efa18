"""Scriptable faults of what the ESC receives: sensor values and the step counter.

A :class:`Fault` corrupts one channel over a window of sim time [start_s, end_s) (a
sample at t belongs to it when start_s <= t < end_s). Faults change only the sensor
samples the plant delivers, never the vehicle or its ground truth.

Sensor channels (``sensors.CHANNELS``; ``wheel`` 0-3 = FL FR RL RR selects one element
of ``wheel_speed`` / ``brake_pressure``, None all four):

- ``spike``: the value becomes ``magnitude``;   ``stuck``: held at its value at start_s;
- ``bias``: value + magnitude;   ``scale``: value * magnitude;   ``dropout``: NaN;
- ``noise``: value + Gaussian of standard deviation ``magnitude`` (seeded per fault).

Channel ``step`` (the counter of the sample): ``ahead`` / ``behind`` publish step +/-
magnitude (never below 0), ``duplicate`` delivers each sample twice, ``reorder`` delivers
the previous step's sample again after the current one (late), ``drop`` delivers none.

Several faults apply in list order: the sensor faults, then ``ahead``/``behind``, then the
delivery faults. In YAML (a scenario's ``faults:``, the plant node's ``faults``)::

    - {channel: yaw_rate, kind: spike, magnitude: 1.0e+6, start_s: 1.0, end_s: 1.2}
    - {channel: wheel_speed, wheel: FL, kind: dropout, start_s: 2.0, end_s: 2.5}
    - {channel: step, kind: ahead, magnitude: 5, start_s: 3.0, end_s: 3.1}
"""
from collections.abc import Sequence
from dataclasses import dataclass, replace
import math
from typing import Any

import numpy as np
import yaml

from esc_common.signals import SensorSample
from esc_common.validation import ConfigError, Fields
from esc_plant_sim.sensors import CHANNELS

STEP = 'step'
SENSOR_KINDS = ('spike', 'stuck', 'bias', 'dropout', 'noise', 'scale')
COUNTER_KINDS = ('ahead', 'behind', 'duplicate', 'reorder', 'drop')
WHEEL_CHANNELS = ('wheel_speed', 'brake_pressure')
WHEELS = ('FL', 'FR', 'RL', 'RR')
#: kinds that take no magnitude (a magnitude given for them is refused)
NO_MAGNITUDE = ('stuck', 'dropout', 'duplicate', 'reorder', 'drop')
TIME_EPS = 1e-9          # s: window edges are compared with this slack (k x 0.02 in floats)


def _text_hint(value: Any) -> str:
    """A hint for a number PyYAML (YAML 1.1) read as text, e.g. 1.0e6 (no exponent sign)."""
    try:
        float(value)
    except (TypeError, ValueError):
        return ''
    return ' (YAML reads 1.0e6 as text: write 1.0e+6)' if isinstance(value, str) else ''


def _check(where: str, channel: Any, kind: Any, magnitude: Any, start_s: Any, end_s: Any,
           wheel: Any) -> None:
    """Refuse an invalid fault with one message naming the field and its value."""
    if channel not in (*CHANNELS, STEP):
        raise ConfigError(f'{where}.channel: {channel!r} is not one of {[*CHANNELS, STEP]}')
    kinds = COUNTER_KINDS if channel == STEP else SENSOR_KINDS
    if kind not in kinds:
        raise ConfigError(f'{where}.kind: {kind!r} is not one of {list(kinds)} (channel {channel!r})')
    for name, value in (('magnitude', magnitude), ('start_s', start_s), ('end_s', end_s)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f'{where}.{name}: {value!r} is not a finite number{_text_hint(value)}')
    if kind in NO_MAGNITUDE and magnitude != 0:
        raise ConfigError(f'{where}.magnitude: {magnitude!r} is not used by kind {kind!r}; omit it')
    if kind == 'noise' and magnitude < 0:
        raise ConfigError(f'{where}.magnitude: {magnitude!r} is negative (a standard deviation)')
    if kind in ('ahead', 'behind') and (magnitude < 1 or magnitude != int(magnitude)):
        raise ConfigError(f'{where}.magnitude: {magnitude!r} is not a whole number of steps >= 1')
    if start_s < 0:
        raise ConfigError(f'{where}.start_s: {start_s!r} is negative')
    if end_s <= start_s:
        raise ConfigError(f'{where}.end_s: {end_s!r} is not after start_s {start_s!r}')
    if wheel is not None:
        if channel not in WHEEL_CHANNELS:
            raise ConfigError(f'{where}.wheel: {wheel!r} given, but only {list(WHEEL_CHANNELS)} '
                              f'have wheels (channel {channel!r})')
        if isinstance(wheel, bool) or not isinstance(wheel, int) or not 0 <= wheel <= 3:
            raise ConfigError(f'{where}.wheel: {wheel!r} is not 0-3 or one of {list(WHEELS)}')


def _seconds(value: float) -> str:
    text = f'{value:.3f}'.rstrip('0')
    return text + '0' if text.endswith('.') else text


@dataclass(frozen=True)
class Fault:
    """One fault: ``channel`` corrupted by ``kind`` of ``magnitude`` for start_s <= t < end_s."""

    channel: str
    kind: str
    magnitude: float
    start_s: float
    end_s: float
    wheel: int | None = None

    def __post_init__(self) -> None:
        _check('fault', self.channel, self.kind, self.magnitude, self.start_s, self.end_s,
               self.wheel)

    def active(self, time: float) -> bool:
        """Whether the sample at sim time ``time`` is in the window."""
        return self.start_s - TIME_EPS <= time < self.end_s - TIME_EPS

    @property
    def label(self) -> str:
        """Short description, e.g. 'yaw_rate spike 1e+06 @ 1.0-1.2 s'."""
        channel = self.channel if self.wheel is None else f'{self.channel}[{WHEELS[self.wheel]}]'
        amount = '' if self.kind in NO_MAGNITUDE else f' {self.magnitude:g}'
        return f'{channel} {self.kind}{amount} @ {_seconds(self.start_s)}-{_seconds(self.end_s)} s'


def describe(faults: Sequence[Fault]) -> str:
    """A fault list as one short label for tables ('none' for no faults)."""
    return '; '.join(f.label for f in faults) or 'none'


def parse_fault(data: Any, where: str) -> Fault:
    """One fault from a YAML mapping; ``where`` names it in errors ('x.yaml: faults[0]')."""
    fields = Fields(data, where)
    values = {name: fields.raw(name) for name in ('channel', 'kind', 'start_s', 'end_s')}
    values['magnitude'] = fields.raw('magnitude', default=0.0)
    wheel = fields.raw('wheel', default=None)
    values['wheel'] = WHEELS.index(wheel) if isinstance(wheel, str) and wheel in WHEELS else wheel
    fields.finish()
    _check(where, **values)
    return Fault(**values)


def parse_faults(data: Any, where: str) -> tuple[Fault, ...]:
    """A list of fault mappings (None: no faults)."""
    if data is None:
        return ()
    if not isinstance(data, list):
        raise ConfigError(f'{where}: must be a list of fault mappings, got {data!r}')
    return tuple(parse_fault(item, f'{where}[{i}]') for i, item in enumerate(data))


def check_within(faults: Sequence[Fault], duration: float, where: str) -> None:
    """Refuse a fault that starts after a run of ``duration`` s has ended (a typo, s vs ms)."""
    for i, fault in enumerate(faults):
        if fault.start_s >= duration - TIME_EPS:
            raise ConfigError(f'{where}[{i}].start_s: {fault.start_s!r} is not before the end of '
                              f'the run ({duration:g} s)')


def faults_from_text(text: str, where: str) -> tuple[Fault, ...]:
    """Faults from YAML/JSON text ('' = none), e.g. a node parameter."""
    if not text.strip():
        return ()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ConfigError(f'{where}: not valid YAML: {" ".join(str(err).split())}') from err
    return parse_faults(data, where)


class FaultInjector:
    """Applies faults to the sample of each step and says which samples to deliver.

    Call :meth:`deliveries` once per step, in step order (``stuck`` and ``reorder`` remember
    earlier samples; each ``noise`` fault has its own stream seeded by (seed, its index)).
    """

    def __init__(self, faults: Sequence[Fault], seed: int = 0) -> None:
        self.faults = tuple(faults)
        self._rng = {i: np.random.default_rng([seed, i])
                     for i, f in enumerate(self.faults) if f.kind == 'noise'}
        self._held: dict[int, np.ndarray] = {}
        self._previous: SensorSample | None = None

    def deliveries(self, sample: SensorSample) -> list[SensorSample]:
        """The samples to deliver for this step, in order (normally ``[sample]``)."""
        active = [(i, f) for i, f in enumerate(self.faults) if f.active(sample.time)]
        for i, f in active:
            if f.channel != STEP:
                sample = self._corrupt(i, f, sample)
        for _, f in active:
            if f.kind == 'ahead':
                sample = replace(sample, step=sample.step + int(f.magnitude))
            elif f.kind == 'behind':
                sample = replace(sample, step=max(0, sample.step - int(f.magnitude)))
        out = [sample]
        for _, f in active:
            if f.kind == 'drop':
                out = []
            elif f.kind == 'duplicate':
                out = [s for s in out for _ in range(2)]
            elif f.kind == 'reorder' and self._previous is not None:
                out.append(self._previous)
        self._previous = sample
        return out

    def _corrupt(self, index: int, fault: Fault, sample: SensorSample) -> SensorSample:
        value = np.array(getattr(sample, fault.channel), dtype=float)     # a copy: truth stays
        part = ... if fault.wheel is None else fault.wheel
        if fault.kind == 'spike':
            value[part] = fault.magnitude
        elif fault.kind == 'stuck':
            value[part] = self._held.setdefault(index, value.copy())[part]
        elif fault.kind == 'bias':
            value[part] += fault.magnitude
        elif fault.kind == 'dropout':
            value[part] = math.nan
        elif fault.kind == 'noise':
            value[part] += self._rng[index].normal(0.0, fault.magnitude, np.shape(value[part]))
        else:
            value[part] *= fault.magnitude
        return replace(sample, **{fault.channel: float(value) if value.ndim == 0 else value})
