"""Per-wheel slip limiting (ABS-like): while a wheel's braking slip is beyond the
threshold its pressure cap is released step by step; once the slip recovers the cap
rises again. Driver braking on low mu therefore cannot lock a wheel, and neither can
the ESC's own pressure."""
import numpy as np

from esc_coordinator.pressure_maths import limit_slip


class SlipLimiter:
    def __init__(self, threshold: float, release_rate: float, recovery_rate: float,
                 max_pressure: float, period: float) -> None:
        self.threshold = threshold
        self.release = release_rate * period
        self.recovery = recovery_rate * period
        self.max_pressure = max_pressure
        self.cap = np.full(4, max_pressure)

    def reset(self) -> None:
        self.cap[:] = self.max_pressure

    def apply(self, target: np.ndarray, slip: np.ndarray, measured: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Limited targets and which wheels were limited."""
        return limit_slip(self.cap, target, slip, measured, self.threshold, self.release,
                          self.recovery, self.max_pressure)
