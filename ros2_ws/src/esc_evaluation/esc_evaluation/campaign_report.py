"""campaign report: what a campaign's rows say, as Markdown and PNG.

Pass rates with Wilson 95 % intervals per variant, family and factor level (continuous
factors in quartile bins) with the worst case and the margins to each criterion; heat
maps of peak |beta| over (mu, entry speed) per variant; the proposed ESC against every
other variant run on the same inputs; the factors ranked by their rank correlation with
peak |beta| (and Sobol indices where the spec asked for a Saltelli design); the failure
classes; the worst runs, each re-run with its bag and a plot and the command that
re-runs it.
"""
from collections import Counter, defaultdict
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.stats import sobol_indices, spearmanr  # noqa: E402

from esc_evaluation.campaign_run import failure_class  # noqa: E402
from esc_evaluation.campaign_spec import FACTORS  # noqa: E402
from esc_evaluation.campaign_store import RowStore  # noqa: E402
from esc_evaluation.run_data import RunData  # noqa: E402

Z95 = 1.959963984540054
MARGINS = {'beta_margin_deg': 'peak |beta| (deg)', 'yaw_ratio_1000_margin': 'r(COS+1.0)/peak',
           'yaw_ratio_1750_margin': 'r(COS+1.75)/peak', 'displacement_margin_m': 'displacement (m)'}
CATEGORICAL = ('vehicle', 'noise', 'split_mu')
HEAT_BINS = 5


def wilson(passed: int, total: int) -> tuple[float, float]:
    """95 % Wilson score interval of a pass rate."""
    if total == 0:
        return math.nan, math.nan
    p = passed / total
    centre = (p + Z95 ** 2 / (2 * total)) / (1 + Z95 ** 2 / total)
    half = Z95 * math.sqrt(p * (1 - p) / total + Z95 ** 2 / (4 * total ** 2)) / (1 + Z95 ** 2 / total)
    return max(0.0, centre - half), min(1.0, centre + half)


def _rate(rows: list[dict]) -> str:
    ok = [r for r in rows if not r['error']]
    passed = sum(bool(r['passed']) for r in ok)
    low, high = wilson(passed, len(ok))
    if not ok:
        return 'no runs'
    return f'{100 * passed / len(ok):.1f} % ({passed}/{len(ok)}; {100 * low:.1f}-{100 * high:.1f})'


def _worst(rows: list[dict]) -> str:
    values = [r['peak_abs_beta_deg'] for r in rows if r['peak_abs_beta_deg'] is not None]
    return f'{max(values):.2f}' if values else '-'


def _margin_cells(rows: list[dict]) -> list[str]:
    cells = []
    for name in MARGINS:
        values = [r[name] for r in rows if r[name] is not None]
        cells.append(f'{min(values):+.3g} / {np.median(values):+.3g}' if values else '-')
    return cells


def _levels(rows: list[dict], factor: str) -> list[tuple[str, list[dict]]]:
    present = [r for r in rows if r[factor] is not None]
    if not present:
        return []
    if factor in CATEGORICAL:
        groups = defaultdict(list)
        for r in present:
            groups[str(r[factor])].append(r)
        return sorted(groups.items())
    values = np.array([r[factor] for r in present], float)
    if len(np.unique(values)) <= 6:
        return [(f'{v:g}', [r for r in present if r[factor] == v]) for v in np.unique(values)]
    edges = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    out = []
    for i in range(4):
        inside = [r for r in present if edges[i] <= r[factor] <= edges[i + 1]
                  and (i == 3 or r[factor] < edges[i + 1])]
        out.append((f'{edges[i]:.3g}-{edges[i + 1]:.3g}', inside))
    return out


def _variants(rows: list[dict]) -> list[str]:
    return list(dict.fromkeys(r['variant'] for r in rows))


def heat_maps(rows: list[dict], path: Path) -> bool:
    """Median and worst peak |beta| per (mu, entry speed) cell, one column per variant."""
    use = [r for r in rows if r['mu'] is not None and r['speed_kmh'] is not None and not r['error']]
    if len(use) < 4:
        return False
    variants = _variants(use)
    mu_edges = np.linspace(min(r['mu'] for r in use), max(r['mu'] for r in use) + 1e-9, HEAT_BINS + 1)
    sp_edges = np.linspace(min(r['speed_kmh'] for r in use), max(r['speed_kmh'] for r in use) + 1e-9,
                           HEAT_BINS + 1)
    fig, axes = plt.subplots(2, len(variants), figsize=(4.2 * len(variants), 7.5), squeeze=False,
                             sharex=True, sharey=True)
    for col, variant in enumerate(variants):
        cells = defaultdict(list)
        for r in use:
            if r['variant'] == variant:
                i = min(np.searchsorted(mu_edges, r['mu'], 'right') - 1, HEAT_BINS - 1)
                j = min(np.searchsorted(sp_edges, r['speed_kmh'], 'right') - 1, HEAT_BINS - 1)
                cells[j, i].append(r['peak_abs_beta_deg'])
        for row, (label, reduce, top) in enumerate((('median', np.median, 10.0), ('worst', np.max, 20.0))):
            grid = np.full((HEAT_BINS, HEAT_BINS), np.nan)
            for (j, i), values in cells.items():
                grid[j, i] = reduce(values)
            ax = axes[row, col]
            image = ax.imshow(grid, origin='lower', aspect='auto', cmap='magma_r', vmin=0.0, vmax=top,
                              extent=(mu_edges[0], mu_edges[-1], sp_edges[0], sp_edges[-1]))
            ax.set_title(f'{variant}: {label}', fontsize=10)
            if row == 1:
                ax.set_xlabel('road mu')
            if col == 0:
                ax.set_ylabel('entry speed [km/h]')
            if col == len(variants) - 1:
                fig.colorbar(image, ax=axes[row].tolist(),
                             label=f'{label} peak |beta| [deg] (clipped at {top:g})')
    fig.suptitle('Peak side slip over road friction and entry speed (every family with both factors)')
    fig.savefig(path, dpi=90, bbox_inches='tight')
    plt.close(fig)
    return True


def paired(rows: list[dict], reference: str = 'proposed') -> list[str]:
    """The reference variant against each other on the same inputs: peak |beta| lower
    (by more than 0.1 deg), higher, or the same; pass / fail flips."""
    by_key = defaultdict(dict)
    for r in rows:
        if not r['error']:
            by_key[(r['family'], r['point'], r['direction'])][r['variant']] = r
    lines = []
    for other in _variants(rows):
        if other == reference:
            continue
        pairs = [(v[reference], v[other]) for v in by_key.values() if reference in v and other in v]
        if not pairs:
            continue
        diff = np.array([a['peak_abs_beta_deg'] - b['peak_abs_beta_deg'] for a, b in pairs])
        only_ref = sum(bool(a['passed']) and not b['passed'] for a, b in pairs)
        only_other = sum(bool(b['passed']) and not a['passed'] for a, b in pairs)
        lines.append(f'| {other} | {len(pairs)} | {np.sum(diff < -0.1)} | {np.sum(diff > 0.1)} | '
                     f'{np.sum(np.abs(diff) <= 0.1)} | {np.median(diff):+.2f} | '
                     f'{only_ref} | {only_other} |')
    return lines


def sensitivity(rows: list[dict]) -> list[str]:
    """Spearman's rank correlation of every numeric factor with peak |beta|, per variant."""
    lines = []
    numeric = [f for f in FACTORS if f not in CATEGORICAL]
    for variant in _variants(rows):
        use = [r for r in rows if r['variant'] == variant and not r['error']]
        ranked = []
        for factor in numeric:
            pairs = [(r[factor], r['peak_abs_beta_deg']) for r in use if r[factor] is not None]
            if len(pairs) >= 8 and len({p[0] for p in pairs}) > 1:
                rho, p = spearmanr(*zip(*pairs, strict=True))
                ranked.append((abs(rho), factor, rho, p, len(pairs)))
        for _, factor, rho, p, n in sorted(ranked, reverse=True):
            lines.append(f'| {variant} | {factor} | {rho:+.2f} | {p:.2g} | {n} |')
    return lines


def sobol(rows: list[dict]) -> list[str]:
    """First-order and total Sobol indices of peak |beta| per family and variant, where
    the rows come from a Saltelli design (A, B and every AB_i complete)."""
    lines = []
    groups = defaultdict(list)
    for r in rows:
        design = json.loads(r['inputs'])['design']
        if 'saltelli_matrix' in design and not r['error']:
            groups[(r['family'], r['variant'], r['direction'])].append((design, r))
    for (family, variant, direction), items in sorted(groups.items()):
        factors = items[0][0]['saltelli_factors']       # the design's column order
        n = 1 + max(d['saltelli_row'] for d, _ in items)
        d = len(factors)
        cells = {(x['saltelli_matrix'], x['saltelli_column'], x['saltelli_row']): r['peak_abs_beta_deg']
                 for x, r in items}
        if len(cells) != n * (d + 2):
            continue
        f_a = np.array([[cells['A', -1, j] for j in range(n)]])
        f_b = np.array([[cells['B', -1, j] for j in range(n)]])
        f_ab = np.array([[[cells['AB', i, j] for j in range(n)]] for i in range(d)])
        result = sobol_indices(func={'f_A': f_a, 'f_B': f_b, 'f_AB': f_ab}, n=n)
        first_order, total_order = np.ravel(result.first_order), np.ravel(result.total_order)
        for name, first, total in zip(factors, first_order, total_order, strict=True):
            lines.append(f'| {family} {direction} | {variant} | {name} | {first:.2f} | {total:.2f} |')
    return lines


def plot_run(run: RunData, title: str, path: Path) -> None:
    """Steering, r vs r_d, beta vs beta_d, M_z and the wheel pressures of one run."""
    fig, ax = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    t = run.time
    ax[0].plot(t, np.degrees(run.truth['steering_wheel_angle']))
    ax[0].set_ylabel('steering wheel [deg]')
    ax[1].plot(t, run.truth['yaw_rate'], label='r')
    ax[2].plot(t, np.degrees(run.truth['beta']), label='beta')
    if run.command is not None:
        tc = t[run.command['step']]
        ax[1].plot(tc, run.command['yaw_rate_desired'], '--', label='r_d')
        ax[2].plot(tc, np.degrees(run.command['beta_desired']), '--', label='beta_d')
        ax[3].plot(tc, run.command['mz'])
        for i, wheel in enumerate(('FL', 'FR', 'RL', 'RR')):
            ax[4].plot(tc, run.brakes['pressure'][:, i] / 1e5, label=wheel)
    ax[1].set_ylabel('yaw rate [rad/s]')
    ax[2].set_ylabel('side slip [deg]')
    ax[3].set_ylabel('M_z [N m]')
    ax[4].set_ylabel('brake target [bar]')
    ax[4].set_xlabel('time [s]')
    for a in ax:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7, loc='upper right')
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _margin(r: dict) -> float:
    """A row's smallest margin (deg of side slip count as they are, yaw ratios x 10,
    metres x 1; criteria that do not apply to it are left out)."""
    scaled = [(r['beta_margin_deg'], 1.0), (r['yaw_ratio_1000_margin'], 10.0),
              (r['yaw_ratio_1750_margin'], 10.0), (r['displacement_margin_m'], 1.0)]
    return min(m * k for m, k in scaled if m is not None)


def _score(r: dict) -> tuple[bool, float]:
    """The order of the worst runs: failing rows first (a spin-out or a moment in normal
    driving fails a row whatever its margins), then by the smallest margin."""
    return bool(r['passed']), _margin(r)


def _worst_table(title: str, rows: list[dict], folder: Path) -> list[str]:
    """Rows re-run with their bags and plots, as a table with the command for each."""
    from esc_evaluation.campaign import rerun
    if not rows:
        return []
    lines = ['', f'## {title}', '',
             '| run id | family | direction | variant | factors | peak abs(beta) deg | worst margin | '
             'class | plot | re-run |', '|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        rerun(r, folder, bag=True)
        factors = ', '.join(f'{k} {v:.3g}' if isinstance(v, float) else f'{k} {v}'
                            for k, v in json.loads(r['inputs'])['factors'].items())
        lines.append(f'| `{r["run_id"]}` | {r["family"]} | {r["direction"]} | {r["variant"]} | '
                     f'{factors} | {r["peak_abs_beta_deg"]:.2f} | {_margin(r):+.2f} | '
                     f'{r["failure_class"] or "-"} | [plot](reruns/{r["run_id"]}/run.png) | '
                     f'`scripts/campaign rerun {r["run_id"]} --campaign-dir {folder} --bag` |')
    return lines


def write_report(folder: Path, worst: int = 10) -> Path:
    """``report.md`` and its figures in ``folder``; the ``worst`` runs re-run with bags."""
    every = RowStore(folder).read().to_pylist()
    if not every:
        raise ValueError(f'{folder}: no rows; run the campaign first')
    # one code version: the one most rows were computed with (a campaign resumed after a
    # code change holds rows of both)
    version = Counter(r['code_version'] for r in every).most_common(1)[0][0]
    rows = [r for r in every if r['code_version'] == version]
    for r in rows:                      # the class from the stored pairings
        if r['no_esc_passed'] is not None:
            r['failure_class'] = failure_class(r['no_esc_passed'], r['oracle_passed'])
    name = rows[0]['campaign']
    ok = [r for r in rows if not r['error']]
    variants = _variants(rows)
    lines = [f'# Campaign {name}', '',
             f'{len(rows)} runs ({len(rows) - len(ok)} with an error), code {version} '
             f'({rows[0]["git_commit"]})'
             + (f'; {len(every) - len(rows)} rows of other code versions left out'
                if len(every) > len(rows) else '')
             + '; offline closed loop. Pass = every criterion of the row '
             '(peak |beta| limit, no spin-out, FMVSS 126 on sine-with-dwell runs, no moment below '
             '0.5 mu g in normal driving). Rates: % (passed/runs; Wilson 95 % interval).', '',
             '## Pass rate per variant', '',
             '| variant | pass rate | worst peak abs(beta) deg | margins: worst / median: '
             + ' | '.join(MARGINS.values()) + ' |', '|---|---|---|' + '---|' * len(MARGINS)]
    for v in variants:
        group = [r for r in ok if r['variant'] == v]
        lines.append(f'| {v} | {_rate(group)} | {_worst(group)} | ' + ' | '.join(_margin_cells(group)) + ' |')
    lines += ['', '## Per family', '', '| family | ' + ' | '.join(variants) + ' |',
              '|---|' + '---|' * len(variants)]
    for family in dict.fromkeys(r['family'] for r in rows):
        cells = [f'{_rate(g)}, worst {_worst(g)} deg' for g in
                 ([r for r in ok if r['family'] == family and r['variant'] == v] for v in variants)]
        lines.append(f'| {family} | ' + ' | '.join(cells) + ' |')
    lines += ['', '## Per factor level', '', '| factor | level | ' + ' | '.join(variants) + ' |',
              '|---|---|' + '---|' * len(variants)]
    for factor in FACTORS:
        for level, group in _levels(ok, factor):
            cells = [f'{_rate(g)}, worst {_worst(g)}' for g in
                     ([r for r in group if r['variant'] == v] for v in variants)]
            lines.append(f'| {factor} | {level} | ' + ' | '.join(cells) + ' |')
    if heat_maps(ok, folder / 'heat_beta.png'):
        lines += ['', '## Peak side slip over (mu, speed)', '', '![heat maps](heat_beta.png)']
    comparison = paired(rows)
    if comparison:
        lines += ['', '## The proposed ESC against the others (same inputs)', '',
                  '| other | pairs | proposed lower peak abs(beta) | higher | same (0.1 deg) | '
                  'median difference deg | only proposed passes | only other passes |',
                  '|---|---|---|---|---|---|---|---|', *comparison]
    ranking = sensitivity(rows)
    if ranking:
        lines += ['', '## Sensitivity of peak |beta| (Spearman rank correlation)', '',
                  '| variant | factor | rho | p | runs |', '|---|---|---|---|---|', *ranking]
    indices = sobol(rows)
    if indices:
        lines += ['', '## Sobol indices of peak |beta| (Saltelli design)', '',
                  '| family | variant | factor | first order | total |', '|---|---|---|---|---|', *indices]
    failing = [r for r in ok if not r['passed'] and r['variant'] != 'none']
    classes = defaultdict(lambda: defaultdict(int))
    for r in failing:
        classes[r['variant']][r['failure_class'] or 'not classified'] += 1
    if failing:
        kinds = sorted({k for c in classes.values() for k in c})
        lines += ['', '## Failure classes', '', 'Each failing run paired with the same run without '
                  'ESC and with the oracle ESC (true state and true mu): out of physical reach '
                  '(the oracle fails too), caused by the ESC (the car without ESC passes), '
                  'not prevented by the ESC (the oracle passes, the car without ESC does not).', '',
                  '| variant | ' + ' | '.join(kinds) + ' |', '|---|' + '---|' * len(kinds)]
        for v, c in classes.items():
            lines.append(f'| {v} | ' + ' | '.join(str(c.get(k, 0)) for k in kinds) + ' |')
    errors = [r for r in rows if r['error']]
    if errors:
        lines += ['', '## Runs with an error', '', '| run id | family | variant | error |',
                  '|---|---|---|---|']
        lines += [f'| {r["run_id"]} | {r["family"]} | {r["variant"]} | {r["error"]} |' for r in errors[:20]]
    esc_runs = [r for r in ok if r['variant'] != 'none']
    lines += _worst_table(f'The {worst} worst runs', sorted(esc_runs, key=_score)[:worst], folder)
    blamed = [r for r in esc_runs if r['failure_class'] in ('caused by the ESC', 'not prevented by the ESC')]
    lines += _worst_table(f'The {worst} worst runs the ESC is to blame for (the oracle passes)',
                          sorted(blamed, key=_score)[:worst], folder)
    wall = [r['wall_time_s'] for r in rows if r['wall_time_s'] is not None]
    lines += ['', f'Worker time per row: median {np.median(wall):.2f} s, total {sum(wall):.0f} s.']
    path = folder / 'report.md'
    path.write_text('\n'.join(lines) + '\n')
    return path

