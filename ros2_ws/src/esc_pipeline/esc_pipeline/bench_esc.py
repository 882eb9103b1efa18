"""ESC benchmark (JSON): supervisor step and its stages, the closed-form solve against
OSQP on the identical condensed QP, and one full pipeline step.

    python -m esc_pipeline.bench_esc --output results/bench_esc.json

Inputs are the states of a closed-loop run of the high-mu paper scenario, so every stage
is timed on the problems the ESC really solves (active steps only for the MPC stages).
"""
import argparse
import time

import numpy as np
import osqp
from scipy import sparse

from esc_common.reports import emit_json, machine
from esc_common.vehicle import load_vehicle
from esc_pipeline.closed_loop import run_closed_loop
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.offline import make_plant
from esc_plant_sim.scenario import load_scenario
from esc_supervisor import mpc
from esc_supervisor.discretization import zoh
from esc_supervisor.prediction_models import AxleForces, lagged_model
from esc_supervisor.supervisor import Supervisor

SCENARIO = 'paper_high_mu_turn_brake'


def stats(samples_s: list[float]) -> dict:
    us = np.array(samples_s) * 1e6
    return {'median_us': float(np.median(us)), 'p99_us': float(np.percentile(us, 99)),
            'n': int(us.size)}


def timed(fn, *args) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t0, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args(argv)

    run = run_closed_loop(SCENARIO, 'proposed')
    inputs = [(o.state, o.tires) for o in run.outputs]
    vehicle = load_vehicle(load_scenario(SCENARIO).vehicle)      # the ESC's calibration
    pipeline_cfg = EscPipeline.from_config(vehicle, 'proposed')

    step_times, stages = [], {k: [] for k in ('linearize', 'discretize', 'condense', 'solve')}
    osqp_times, agreement = [], []
    solver = None
    for _ in range(args.repeats):
        sup = Supervisor(vehicle, pipeline_cfg.supervisor.cfg)
        for state, tires in inputs:
            dt, _ = timed(sup.step, state, tires)
            step_times.append(dt)
            info = sup.last_info
            if info is None or info.qp is None:
                continue
            # the stages on this step's problem, timed alone
            t_lin, lin = timed(sup._axles, state, tires)
            _, _, lin_f, lin_r = lin
            tires_lin = AxleForces(lin_f.slope, lin_r.slope, lin_f.intercept, lin_r.intercept)
            a, b_u, w = lagged_model(sup.chassis, tires_lin, state.vx, state.steer_angle, info.tau)
            t_zoh, (ad, bd, ed) = timed(zoh, a, b_u, w, sup.cfg.prediction_step)
            n = sup.cfg.horizon
            x0 = np.array([state.beta, state.beta_dot, state.yaw_rate, state.yaw_acceleration])
            x_ref = np.column_stack([info.beta_d, np.zeros(n), info.r_d, np.zeros(n)])
            q = np.array([sup.cfg.q_beta, 0.0, sup.cfg.q_yaw_rate, 0.0]) * 10 ** sup.cfg.weight_exponent
            t_cond, qp = timed(mpc.condense, ad, bd, ed, x0, x_ref, info.mz_d, q, q, sup.cfg.r_weight)
            t_solve, u = timed(mpc.solve, qp)
            for key, value in zip(stages, (t_lin, t_zoh, t_cond, t_solve), strict=True):
                stages[key].append(value)
            # OSQP on the identical condensed QP, set up once, updated in place, warm started
            hessian = sparse.csc_matrix(np.triu(qp.hessian))
            if solver is None:
                solver = osqp.OSQP()
                solver.setup(P=hessian, q=-qp.gradient, A=sparse.csc_matrix(np.eye(n)),
                             l=np.full(n, -1e20), u=np.full(n, 1e20), eps_abs=1e-9, eps_rel=1e-9,
                             polishing=False, verbose=False, warm_starting=True, max_iter=20000)
                t_osqp, result = timed(solver.solve, False)
            else:
                t0 = time.perf_counter()
                solver.update(q=-qp.gradient, Px=hessian.data)
                solver.warm_start(x=u)
                result = solver.solve(False)
                t_osqp = time.perf_counter() - t0
            osqp_times.append(t_osqp)
            agreement.append(float(np.max(np.abs(result.x - u)) / max(1.0, np.max(np.abs(u)))))

    pipeline_times = []
    for _ in range(args.repeats):
        plant = make_plant(SCENARIO)
        pipeline = EscPipeline.from_config(vehicle, 'proposed')
        while not plant.done:
            sample, _ = plant.sample()
            dt, out = timed(pipeline, sample)
            pipeline_times.append(dt)
            plant.advance(out)

    solve = stats(stages['solve'])
    osqp_stats = stats(osqp_times)
    report = {
        'benchmark': 'esc', 'scenario': SCENARIO,
        'machine': machine(),
        'supervisor_step': stats(step_times),
        'supervisor_stages': {k: stats(v) for k, v in stages.items()},
        'solve_closed_form': solve,
        'solve_osqp_warm_started': osqp_stats,
        'osqp_over_closed_form_median': osqp_stats['median_us'] / solve['median_us'],
        'osqp_max_relative_difference': max(agreement) if agreement else None,
        'pipeline_step': stats(pipeline_times),
        'targets': {'closed_form_speedup_over_osqp': 10.0, 'pipeline_median_us': 500.0},
    }
    report['meets_targets'] = {
        'closed_form_10x_faster': report['osqp_over_closed_form_median'] >= 10.0,
        'pipeline_median_below_500us': report['pipeline_step']['median_us'] < 500.0,
    }
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
