"""The plant simulator core: one object stepping the vehicle at the 50 Hz control period.

Integration: fixed-step RK4 at ``rate_hz`` (default 1 kHz, 20 sub-steps per 20 ms
period). 1 kHz resolves the fastest mode, the wheel-spin/longitudinal-relaxation
oscillation (about 35 Hz, eigenvalues near 230 rad/s at 0.2 m relaxation length), with
RK4 well inside its stability region (|lambda dt| = 0.23), and the 30 ms brake
hydraulics with 30 steps per time constant. Everything is deterministic: the same
scenario and commands give bit-identical states.

Contract per control step k: ``sample()`` returns the sensor sample and ground truth at
t_k; ``advance(target)`` applies the brake target for step k (held over the period)
and moves to t_{k+1}. ``advance(None)`` means no brake command: every wheel gets the
driver's master-cylinder pressure. ``deliveries(sensor)`` gives the samples of step k the
ESC receives, in order: ``[sensor]``, unless faults (the scenario's and those passed to the
plant) corrupt them; the truth is never faulted.
"""
from collections.abc import Sequence
import math

import numpy as np

from esc_common.signals import MasterRelative, SensorSample, TruthSample
from esc_common.vehicle import GRAVITY
from esc_plant_sim import vehicle_dynamics as vd
from esc_plant_sim.driver import DriverCommand, Pose
from esc_plant_sim.faults import Fault, FaultInjector
from esc_plant_sim.plant_model import PlantModel
from esc_plant_sim.scenario import Scenario
from esc_plant_sim.sensors import SensorModel, SensorNoise

CONTROL_PERIOD = 0.02   # s, 50 Hz


class Plant:
    """Vehicle + driver + road of one scenario; ``faults`` are applied after the
    scenario's own, their noise seeded by the sensor noise's seed."""

    def __init__(self, model: PlantModel, scenario: Scenario, rate_hz: float = 1000.0,
                 noise: SensorNoise | None = None, period: float = CONTROL_PERIOD,
                 faults: Sequence[Fault] = ()) -> None:
        substeps = rate_hz * period
        if substeps < 1 or abs(substeps - round(substeps)) > 1e-9:
            raise ValueError(f'rate_hz {rate_hz} must be a whole multiple of 1/period ({1 / period} Hz)')
        self.model = model
        self.scenario = scenario
        self.period = period
        self.substeps = int(round(substeps))
        self.dt = period / self.substeps
        self.driver = scenario.make_driver(model.vehicle)
        self.sensors = SensorModel(noise)
        self.faults = (*scenario.faults, *faults)
        self.injector = FaultInjector(self.faults, self.sensors.noise.seed) if self.faults else None
        self.step_index = 0
        self.invalid_targets = 0
        self.state = self._initial_state(scenario.initial_speed)
        self._aux = np.zeros(vd.N_AUX)
        self._dx = np.zeros(vd.N_STATE)
        self._mu = np.zeros(4)
        self._command: DriverCommand | None = None

    def warm_up(self) -> None:
        """Load (or compile) the JIT functions now, on a copy of the state, so the first
        real step is not slow; the plant's state and driver are untouched."""
        x = self.state.copy()
        road = self.scenario.road
        vd.evaluate(x, self.model.params, self.model.lateral, self.model.longitudinal, 0.0, 0.0,
                    road.start, road.left, road.right, np.zeros(vd.N_STATE), np.zeros(vd.N_AUX),
                    np.zeros(4))
        vd.advance(x, self.model.params, self.model.lateral, self.model.longitudinal, 0.0, 0.0,
                   0.0, np.zeros(4), road.start, road.left, road.right, self.dt, 1,
                   np.zeros(vd.N_AUX))

    def _initial_state(self, speed: float) -> np.ndarray:
        x = np.zeros(vd.N_STATE)
        x[vd.VX] = speed
        x[vd.OMEGA:vd.OMEGA + 4] = speed / self.model.vehicle.wheel_radius
        return x

    @property
    def time(self) -> float:
        return self.step_index * self.period

    @property
    def done(self) -> bool:
        return self.time >= self.scenario.duration - 1e-9

    def pose(self) -> Pose:
        s = self.state
        return Pose(s[vd.X], s[vd.Y], s[vd.PSI], s[vd.VX])

    def _driver_command(self) -> DriverCommand:
        if self._command is None:
            self._command = self.driver.command(self.time, self.pose(), self.period)
        return self._command

    def _steer(self, steering_wheel_angle: float) -> float:
        return steering_wheel_angle / self.model.vehicle.steering_ratio

    def sample(self) -> tuple[SensorSample, TruthSample]:
        """Sensor sample and ground truth at t_k (fixes the driver's inputs for step k)."""
        cmd = self._driver_command()
        road = self.scenario.road
        s = self.state
        aux = self._aux
        vd.evaluate(s, self.model.params, self.model.lateral, self.model.longitudinal,
                    self._steer(cmd.steering_wheel_angle), cmd.throttle,
                    road.start, road.left, road.right, self._dx, aux, self._mu)
        ax, ay = aux[vd.A_AX], aux[vd.A_AY]
        wheel_speed = s[vd.OMEGA:vd.OMEGA + 4].copy()
        pressure = s[vd.PRESSURE:vd.PRESSURE + 4].copy()
        phi = s[vd.PHI]
        sensor = SensorSample(
            step=self.step_index, time=self.time,
            steering_wheel_angle=cmd.steering_wheel_angle, wheel_speed=wheel_speed,
            engine_torque=aux[vd.A_TE], master_cylinder_pressure=cmd.master_pressure,
            brake_pressure=pressure, ax=ax,
            ay=ay * math.cos(phi) + GRAVITY * math.sin(phi),   # accelerometer rolls with the body
            yaw_rate=s[vd.R])
        truth = TruthSample(
            step=self.step_index, time=self.time, vx=s[vd.VX], vy=s[vd.VY],
            beta=math.atan2(s[vd.VY], s[vd.VX]), yaw_rate=s[vd.R],
            yaw_acceleration=aux[vd.A_RDOT], ax=ax, ay=ay, roll=phi, roll_rate=s[vd.PHI_DOT],
            steering_wheel_angle=cmd.steering_wheel_angle,
            steer_angle=self._steer(cmd.steering_wheel_angle), wheel_speed=wheel_speed,
            fx=aux[vd.A_FX:vd.A_FX + 4].copy(), fy=aux[vd.A_FY:vd.A_FY + 4].copy(),
            fz=aux[vd.A_FZ:vd.A_FZ + 4].copy(), slip_ratio=aux[vd.A_KAPPA:vd.A_KAPPA + 4].copy(),
            slip_angle=aux[vd.A_ALPHA:vd.A_ALPHA + 4].copy(), mu=self._mu.copy(),
            cornering_stiffness=np.array(self.model.axle_cornering_stiffness(aux[vd.A_FZ:vd.A_FZ + 4])),
            brake_pressure=pressure, mz_tires=aux[vd.A_MZ], engine_torque=aux[vd.A_TE],
            master_cylinder_pressure=cmd.master_pressure, x=s[vd.X], y=s[vd.Y], yaw=s[vd.PSI],
            lateral_displacement=s[vd.Y], distance=s[vd.DISTANCE])
        return self.sensors.corrupt(sensor), truth

    def deliveries(self, sensor: SensorSample) -> list[SensorSample]:
        """The samples of this step the ESC receives, in order (``[sensor]`` without faults);
        call once per step with the sensor sample of :meth:`sample`."""
        return self.injector.deliveries(sensor) if self.injector else [sensor]

    def advance(self, brake_target: 'np.ndarray | MasterRelative | None' = None) -> None:
        """Apply the brake target of step k (Pa per wheel, held) and move to t_{k+1}.

        Non-finite entries fall back to the driver's pressure for that wheel (counted in
        ``invalid_targets``); the hydraulics clip the rest to [0, max_pressure].
        """
        cmd = self._driver_command()
        target = np.full(4, cmd.master_pressure)
        if isinstance(brake_target, MasterRelative):
            brake_target = np.asarray(brake_target.pressure, dtype=float) \
                + (cmd.master_pressure - brake_target.assumed_master)
        if brake_target is not None:
            given = np.asarray(brake_target, dtype=float)
            ok = np.isfinite(given)
            self.invalid_targets += int(np.count_nonzero(~ok))
            target[ok] = given[ok]
        delta0 = self._steer(cmd.steering_wheel_angle)
        if self.driver.steering.open_loop:
            delta1 = self._steer(self.driver.steering(self.time + self.period, self.pose()))
        else:
            delta1 = delta0
        road = self.scenario.road
        vd.advance(self.state, self.model.params, self.model.lateral, self.model.longitudinal,
                   delta0, delta1, cmd.throttle, target, road.start, road.left, road.right,
                   self.dt, self.substeps, self._aux)
        self.step_index += 1
        self._command = None
