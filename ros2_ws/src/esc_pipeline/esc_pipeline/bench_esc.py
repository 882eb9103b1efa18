"""ESC benchmark (JSON): supervisor step and its compiled parts, the closed-form solve against
OSQP on the identical condensed QP and in the identical whole step, one full pipeline
step, and the offline closed loop.

    python -m esc_pipeline.bench_esc --output results/bench_esc.json

Inputs are the states of a closed-loop run of the high-mu paper scenario, so every stage
is timed on the problems the ESC really solves (active steps only for the MPC stages).
Step times are given as CPU time of the thread (``time.thread_time_ns``: what the step
costs, whatever else the machine runs) and wall time, after one warm-up pass that is not
counted. "Whole step with OSQP" is the supervisor's step with its closed-form solve
replaced by warm-started OSQP on the same condensed QP (everything else identical).
"""
import argparse
from collections.abc import Callable
import contextlib
import gc
import time

import numpy as np
import osqp
from scipy import sparse

from esc_common.reports import emit_json, load_average, machine
from esc_common.vehicle import load_vehicle
from esc_pipeline.closed_loop import run_closed_loop
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.offline import make_plant
from esc_plant_sim.scenario import load_scenario
from esc_supervisor import mpc
from esc_supervisor.step_maths import horizon_qp, plan
from esc_supervisor.supervisor import DESIGNS, Supervisor

SCENARIO = 'paper_high_mu_turn_brake'
TARGETS = {'closed_form_speedup_over_osqp': 10.0, 'supervisor_p99_cpu_us': 100.0,
           'pipeline_p99_cpu_us': 250.0, 'offline_8s_scenario_ms': 120.0}


class Timings:
    """Wall and thread CPU time of calls (s)."""

    def __init__(self) -> None:
        self.wall: list[float] = []
        self.cpu: list[float] = []

    def __call__(self, fn: Callable, *args):
        c0, w0 = time.thread_time_ns(), time.perf_counter_ns()
        out = fn(*args)
        self.wall.append((time.perf_counter_ns() - w0) * 1e-9)
        self.cpu.append((time.thread_time_ns() - c0) * 1e-9)
        return out

    def stats(self) -> dict:
        return {'cpu': stats(self.cpu), 'wall': stats(self.wall)}


def stats(samples_s: list[float]) -> dict:
    us = np.array(samples_s) * 1e6
    return {'median_us': float(np.median(us)), 'p99_us': float(np.percentile(us, 99)),
            'n': int(us.size)}


class OsqpSolve:
    """mpc.solve's contract (the condensed QP's unconstrained minimiser) by OSQP, set up
    once, then updated in place and warm started with its last solution."""

    def __init__(self) -> None:
        self.solver = None
        self.last = None
        self.wall = Timings()

    def __call__(self, qp: mpc.CondensedQp) -> np.ndarray:
        return self.wall(self._solve, qp)

    def _solve(self, qp: mpc.CondensedQp) -> np.ndarray:
        n = len(qp.gradient)
        hessian = sparse.csc_matrix(np.triu(qp.hessian))
        if self.solver is None:
            self.solver = osqp.OSQP()
            self.solver.setup(P=hessian, q=-qp.gradient, A=sparse.csc_matrix(np.eye(n)),
                              l=np.full(n, -1e20), u=np.full(n, 1e20), eps_abs=1e-9, eps_rel=1e-9,
                              polishing=False, verbose=False, warm_starting=True, max_iter=20000)
        else:
            self.solver.update(q=-qp.gradient, Px=hessian.data)
            self.solver.warm_start(x=self.last)
        self.last = self.solver.solve(False).x
        return self.last


@contextlib.contextmanager
def solved_by(solve: Callable):
    """mpc.solve replaced by ``solve`` inside the block (the supervisor calls mpc.solve)."""
    original = mpc.solve
    mpc.solve = solve
    try:
        yield
    finally:
        mpc.solve = original


def supervisor_steps(vehicle, config, inputs, repeats: int) -> tuple[Timings, list[float]]:
    """Every step of ``inputs`` ``repeats`` times after one warm-up pass; the M_z of the
    last pass."""
    timings = Timings()
    for k in range(repeats + 1):
        sup = Supervisor(vehicle, config)
        pass_timings = Timings()
        mz = [pass_timings(sup.step, state, tires).mz for state, tires in inputs]
        if k:
            timings.wall += pass_timings.wall
            timings.cpu += pass_timings.cpu
    return timings, mz


def stages(vehicle, config, inputs) -> tuple[dict, dict]:
    """The step's compiled parts timed alone on each active step's problem: the plan
    (axles, reference, desired states), the QP (model, ZOH, condensing) and the solve; and
    the closed-form solve against OSQP on the identical condensed QP."""
    sup = Supervisor(vehicle, config)
    timings = {k: Timings() for k in ('plan', 'horizon_qp', 'solve')}
    osqp_solve, agreement = OsqpSolve(), []
    cfg, v, design = sup.cfg, vehicle, DESIGNS[config.variant]
    scale = 10.0 ** cfg.weight_exponent
    for state, tires in inputs:
        reference = sup.reference.state.copy()
        sup.step(state, tires)
        if sup.last_qp is None:
            continue
        p = timings['plan'](
            plan, reference, v.mass, v.yaw_inertia, v.lf, v.lr, sup.reference.tires.c_front,
            sup.reference.tires.c_rear, cfg.period, cfg.prediction_step, cfg.horizon,
            cfg.saturation_threshold, cfg.linearisation == 'per_tire', v.longitudinal_stiffness,
            v.relaxation_length, cfg.min_tau, state.vx, state.steer_angle, state.fy_front,
            state.fy_rear, state.fx, state.fz, state.slip_angle, state.slip_ratio,
            tires.c_front, tires.c_rear, tires.mu)
        h, g = timings['horizon_qp'](
            horizon_qp, design.lagged, v.mass, v.yaw_inertia, v.lf, v.lr, p.c_front0, p.c_rear0,
            p.fy_front0, p.fy_rear0, state.vx, state.steer_angle, p.tau, cfg.prediction_step,
            state.beta, state.beta_dot, state.yaw_rate, state.yaw_acceleration, p.beta_d, p.r_d,
            p.mz_d, cfg.q_beta * scale, cfg.q_yaw_rate * scale, cfg.r_weight)
        qp = mpc.CondensedQp(h, g)
        u = timings['solve'](mpc.solve, qp)
        x = osqp_solve(qp)
        agreement.append(float(np.max(np.abs(x - u)) / max(1.0, np.max(np.abs(u)))))
    solve = stats(timings['solve'].wall)
    osqp_stats = stats(osqp_solve.wall.wall)
    return {k: stats(v.wall) for k, v in timings.items()}, {
        'closed_form': solve, 'osqp_warm_started': osqp_stats,
        'osqp_over_closed_form_median': osqp_stats['median_us'] / solve['median_us'],
        'osqp_max_relative_difference': max(agreement) if agreement else None}


def pipeline_steps(vehicle, repeats: int) -> Timings:
    timings = Timings()
    for k in range(repeats + 1):
        plant = make_plant(SCENARIO)
        pipeline = EscPipeline.from_config(vehicle, 'proposed')
        pass_timings = Timings()
        while not plant.done:
            sample, _ = plant.sample()
            plant.advance(pass_timings(pipeline, sample))
        if k:
            timings.wall += pass_timings.wall
            timings.cpu += pass_timings.cpu
    return timings


def offline_run_ms(repeats: int) -> dict:
    """Wall time of the whole offline closed loop (plant + ESC, 8 s of sim time)."""
    run_closed_loop(SCENARIO, 'proposed')            # warm-up (numba cache, imports)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_closed_loop(SCENARIO, 'proposed')
        times.append((time.perf_counter() - t0) * 1e3)
    return {'median_ms': float(np.median(times)), 'min_ms': float(np.min(times)),
            'max_ms': float(np.max(times)), 'n': repeats}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args(argv)
    load_before = load_average()

    run = run_closed_loop(SCENARIO, 'proposed')
    inputs = [(o.state, o.tires) for o in run.outputs]
    gc.freeze()     # as a node does after start-up (esc_ros.ros_node): these live throughout
    vehicle = load_vehicle(load_scenario(SCENARIO).vehicle)      # the ESC's calibration
    config = EscPipeline.from_config(vehicle, 'proposed').supervisor.cfg

    closed_form, mz = supervisor_steps(vehicle, config, inputs, args.repeats)
    with solved_by(OsqpSolve()):
        with_osqp, mz_osqp = supervisor_steps(vehicle, config, inputs, args.repeats)
    stage_stats, solve = stages(vehicle, config, inputs)
    step = closed_form.stats()
    step_osqp = with_osqp.stats()
    report = {
        'benchmark': 'esc', 'scenario': SCENARIO, 'machine': machine(), 'load_before': load_before,
        'supervisor_step': step,
        'supervisor_step_with_osqp': step_osqp,
        'whole_step_osqp_over_closed_form_median_cpu':
            step_osqp['cpu']['median_us'] / step['cpu']['median_us'],
        'whole_step_max_mz_difference_nm': float(np.max(np.abs(np.subtract(mz, mz_osqp)))),
        'supervisor_stages_wall': stage_stats,
        'solve': solve,
        'pipeline_step': pipeline_steps(vehicle, args.repeats).stats(),
        'offline_closed_loop_8s': offline_run_ms(args.repeats),
        'load_after': load_average(),
        'targets': TARGETS,
    }
    report['meets_targets'] = {
        'closed_form_10x_faster_solve': solve['osqp_over_closed_form_median'] >= 10.0,
        'supervisor_p99_cpu_below_100us': step['cpu']['p99_us'] < TARGETS['supervisor_p99_cpu_us'],
        'pipeline_p99_cpu_below_250us':
            report['pipeline_step']['cpu']['p99_us'] < TARGETS['pipeline_p99_cpu_us'],
        'offline_8s_below_120ms':
            report['offline_closed_loop_8s']['median_ms'] <= TARGETS['offline_8s_scenario_ms'],
    }
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
