"""A robustness campaign's spec (YAML, schema ``esc_campaign/1``) and its expansion into
runs. Pure Python: no ROS, no Ray.

    schema: esc_campaign/1
    name: ci
    seed: 7
    design: {kind: sobol, samples: 8}     # grid | sobol | halton | lhs | saltelli
                                          # (a family may set its own samples)
    variants: [proposed, conventional, rule_based]
    criteria: {peak_abs_beta_deg: 10.0}
    factors:                              # every family's, unless it sets its own
      mu: {range: [0.2, 1.0]}
      vehicle: {values: [d_class_sedan, mid_size_suv]}
    families:
      - scenario: paper_low_mu_slalom_brake
        directions: [left, right]
      - scenario: fmvss126_sine_with_dwell
        factors: {amplitude_A: {values: [1.5, 3.0, 5.0]}}

A factor is ``{values: [...]}`` (levels, numbers or names) or ``{range: [low, high]}``
(continuous; a grid needs ``levels: n`` as well). A grid crosses every level of every
factor; the sampling designs draw ``samples`` points of the factors' unit cube
(``scipy.stats.qmc``, seeded per family) and map each coordinate onto a range or onto a
level, in the order the factors are written (reordering them draws other points).
``saltelli`` draws the A, B and AB_i matrices of Saltelli's scheme, so that the
report can give Sobol indices. Every point runs in each of the family's directions and
with each variant, with identical inputs otherwise (paired comparisons).
"""
from dataclasses import dataclass, field
import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from esc_common.config import shipped_file
from esc_common.validation import ConfigError, Fields, load_yaml
from esc_common.vehicle import ESC_CALIBRATION, PLANT_PHYSICS, vehicle_path
from esc_plant_sim.scenario import load_scenario, scenario_path
from esc_supervisor.supervisor import VARIANTS

SCHEMA = 'esc_campaign/1'
DESIGNS = ('grid', 'sobol', 'halton', 'lhs', 'saltelli')
NOISE_PROFILES = ('ideal', 'production_plus', 'production_minus')
SWD = 'fmvss126_sine_with_dwell'


@dataclass(frozen=True)
class FactorKind:
    """What a factor means and where a run applies it."""

    description: str
    low: float = -math.inf       # numeric factors: allowed range
    high: float = math.inf
    names: tuple[str, ...] | None = None    # categorical factors: allowed names (None: any)
    pairs: bool = False          # levels are [left, right] pairs


FACTORS: dict[str, FactorKind] = {
    'mu': FactorKind('road friction (scenario road.mu)', 0.05, 1.5),
    'split_mu': FactorKind('split-mu pair [left, right] (road.split_mu)', 0.05, 1.5, pairs=True),
    'mu_after': FactorKind('friction after the step (road.mu_steps)', 0.05, 1.5),
    'speed_kmh': FactorKind('entry speed, km/h (initial_speed_kmh)', 10.0, 250.0),
    'amplitude_A': FactorKind('sine-with-dwell amplitude in multiples of A', 0.5, 10.0),
    'vehicle': FactorKind('car folder name, for the ESC and the plant', names=None),
    'mass': FactorKind('plant-side mass and sprung mass factor (ESC keeps the nominal file)', 0.5, 1.5),
    'yaw_inertia': FactorKind('plant-side yaw inertia factor', 0.5, 1.5),
    'cg': FactorKind('plant-side C.G. position factor (l_f)', 0.8, 1.2),
    'c_prior': FactorKind("factor on the ESC's cornering-stiffness priors (tire-prior mismatch)", 0.3, 3.0),
    'mu_prior': FactorKind("the ESC's mu prior (tire_priors.mu_prior)", 0.05, 1.5),
    'noise': FactorKind('sensor set: ideal, or production noise with +/- offsets', names=NOISE_PROFILES),
    'noise_seed': FactorKind('seed of the sensor noise', 0.0, 2.0 ** 31),
}


@dataclass(frozen=True)
class Factor:
    name: str
    values: tuple | None = None          # levels
    low: float | None = None             # continuous range
    high: float | None = None
    levels: int | None = None            # grid points of a range

    @property
    def continuous(self) -> bool:
        return self.values is None

    def grid(self) -> list:
        if self.values is not None:
            return list(self.values)
        return [float(x) for x in np.linspace(self.low, self.high, self.levels)]

    def at(self, u: float):
        """The factor's value at the unit-cube coordinate ``u``."""
        if self.values is None:
            return float(self.low + u * (self.high - self.low))
        return self.values[min(int(u * len(self.values)), len(self.values) - 1)]


@dataclass(frozen=True)
class Family:
    name: str
    scenario: str
    directions: tuple[str, ...]
    factors: tuple[Factor, ...]
    normal_driving: bool
    samples: int | None = None          # a sampling design's points (None: the spec's)


@dataclass(frozen=True)
class Criteria:
    """What a run must meet; each row stores its margin to each (negative: missed)."""

    peak_abs_beta_deg: float = 10.0
    fmvss: bool = True                  # FMVSS 126 yaw-rate ratios and displacement (SWD runs)


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    description: str
    seed: int
    design: str
    samples: int
    variants: tuple[str, ...]
    criteria: Criteria
    families: tuple[Family, ...]
    classify_failures: bool
    path: Path | None = field(default=None, compare=False)


def _factor(name: str, fields: Fields, design: str) -> Factor:
    kind = FACTORS.get(name)
    if kind is None:
        raise ConfigError(f'{fields.where}: unknown factor {name!r}; known: {sorted(FACTORS)}')
    if fields.has('values') == fields.has('range'):
        raise ConfigError(f'{fields.where}: give either values: [...] or range: [low, high]')
    if fields.has('range'):
        if kind.names is not None or kind.pairs:
            raise ConfigError(f'{fields.where}.range: {name} has levels, not a range; use values')
        low, high = fields.numbers('range', length=2, low=kind.low, high=kind.high)
        if not low < high:
            raise ConfigError(f'{fields.where}.range: low {low} must be below high {high}')
        levels = None
        if design == 'grid':
            levels = int(fields.number('levels', 2, 1000))
        elif fields.has('levels'):
            raise ConfigError(f'{fields.where}.levels: only a grid design takes levels')
        fields.finish()
        return Factor(name, low=low, high=high, levels=levels)
    raw = fields.raw('values')
    if not isinstance(raw, list) or not raw:
        raise ConfigError(f'{fields.where}.values: must be a non-empty list, got {raw!r}')
    values: list = []
    for i, item in enumerate(raw):
        where = f'{fields.where}.values[{i}]'
        if kind.pairs:
            pair = Fields({'pair': item}, where).numbers('pair', length=2, low=kind.low, high=kind.high)
            values.append(tuple(pair))
        elif kind.names is not None or name == 'vehicle':
            if not isinstance(item, str) or (kind.names and item not in kind.names):
                raise ConfigError(f'{where}: {item!r} is not one of {list(kind.names or ["a car name"])}')
            if name == 'vehicle':
                for description in (ESC_CALIBRATION, PLANT_PHYSICS):
                    try:
                        vehicle_path(item, description)
                    except ConfigError as err:
                        raise ConfigError(f'{where}: {err}') from err
            values.append(item)
        else:
            number = Fields({'v': item}, where).number('v', kind.low, kind.high)
            values.append(int(number) if name == 'noise_seed' else number)
    fields.finish()
    return Factor(name, values=tuple(values))


def _factors(fields: Fields | None, design: str) -> dict[str, Factor | None]:
    """The factors of a ``factors:`` mapping; a factor given as null is None (a family
    drops a campaign-wide factor that does not apply to it)."""
    if fields is None:
        return {}
    return {name: None if fields.raw(name) is None else _factor(name, fields.sub(name), design)
            for name in fields.keys()}


def _family(fields: Fields, common: dict[str, Factor | None], design: str) -> Family:
    scenario = fields.text('scenario')
    try:
        scenario_path(scenario)
    except ConfigError as err:
        raise ConfigError(f'{fields.where}.scenario: {err}') from err
    name = fields.text('name', default=scenario)
    directions = fields.raw('directions', default=['left'])
    names = [str(d) for d in directions] if isinstance(directions, list) else []
    if not names or len(set(names)) != len(names) or not set(names) <= {'left', 'right'} \
            or names != directions:
        raise ConfigError(f'{fields.where}.directions: {directions!r} must be a non-empty list of '
                          'left and/or right, each once')
    directions = tuple(directions)
    own = _factors(fields.sub('factors') if fields.has('factors') else None, design)
    normal = fields.flag('normal_driving', default=False)
    samples = None
    if fields.has('samples'):
        if design == 'grid':
            raise ConfigError(f'{fields.where}.samples: a grid design has no samples')
        samples = int(fields.number('samples', 1, 1e6))
        _check_samples(samples, design, f'{fields.where}.samples')
    fields.finish()
    factors = {k: v for k, v in {**common, **own}.items() if v is not None}
    if 'amplitude_A' in factors and scenario != SWD:
        raise ConfigError(f'{fields.where}: factor amplitude_A applies to {SWD} only')
    family = Family(name, scenario, directions, tuple(factors.values()), normal, samples)
    for direction in directions:
        try:
            scenario_overrides(family, {}, direction)
        except ConfigError as err:
            raise ConfigError(f'{fields.where}.directions: {err}') from err
    for factor in family.factors:                   # every level must make a valid run
        for value in (factor.grid() if not factor.continuous or factor.levels else
                      [factor.low, factor.high]):
            try:
                scenario_overrides(family, {factor.name: value}, directions[-1])
            except ConfigError as err:
                raise ConfigError(f'{fields.where}: factor {factor.name} = {value!r}: {err}') from err
    return family


def _check_samples(samples: int, design: str, where: str) -> None:
    if design in ('sobol', 'saltelli') and samples & (samples - 1):
        raise ConfigError(f"{where}: {samples} must be a power of 2 for {design} (Sobol' points)")


def parse_spec(data: dict[str, Any], path: Path | None = None) -> CampaignSpec:
    where = f'{path.name if path else "campaign"}:'
    top = Fields(data, where)
    top.text('schema', (SCHEMA,))
    name = top.text('name')
    if not name.replace('_', '').replace('-', '').isalnum():
        raise ConfigError(f'{where} name: {name!r} must be letters, digits, _ or - (a folder name)')
    design_fields = top.sub('design', default={'kind': 'grid'})
    design = design_fields.text('kind', DESIGNS)
    samples = int(design_fields.number('samples', 1, 1e6)) if design != 'grid' else 0
    design_fields.finish()
    if design != 'grid':
        _check_samples(samples, design, f'{where} design.samples')
    variants = top.raw('variants', default=['proposed'])
    if not isinstance(variants, list) or not variants or len(set(map(str, variants))) != len(variants):
        raise ConfigError(f'{where} variants: {variants!r} must be a non-empty list, each variant once')
    variants = tuple(variants)
    for v in variants:
        if v not in (*VARIANTS, 'none'):
            raise ConfigError(f"{where} variants: {v!r} is not one of {[*VARIANTS, 'none']}")
    crit = top.sub('criteria', default={})
    criteria = Criteria(crit.number('peak_abs_beta_deg', 0.1, 90.0, default=Criteria.peak_abs_beta_deg),
                        crit.flag('fmvss', default=True))
    crit.finish()
    common = _factors(top.sub('factors') if top.has('factors') else None, design)
    raw_families = top.raw('families')
    if not isinstance(raw_families, list) or not raw_families:
        raise ConfigError(f'{where} families: must be a non-empty list')
    families = tuple(_family(Fields(f, f'{where} families[{i}]'), common, design)
                     for i, f in enumerate(raw_families))
    names = [f.name for f in families]
    if len(set(names)) != len(names):
        raise ConfigError(f'{where} families: names {names} repeat; give each a name')
    spec = CampaignSpec(name, top.text('description', default=''),
                        int(top.number('seed', 0, 2 ** 31, default=0)), design, samples,
                        variants, criteria, families,
                        top.flag('classify_failures', default=True), path)
    top.finish()
    return spec


def load_spec(path: str | Path) -> CampaignSpec:
    """A campaign spec from its file (a shipped name like ``ci`` or a path)."""
    path = spec_path(path)
    return parse_spec(load_yaml(path), path)


def spec_path(name_or_path: str | Path) -> Path:
    return shipped_file('esc_evaluation', 'campaigns', name_or_path, 'campaign spec')


# ---- from a design point to a run's inputs -------------------------------------------
def _mirror(data: dict, direction: str) -> dict[str, Any]:
    """Overrides that drive ``data``'s manoeuvre in ``direction`` (left: as written)."""
    if direction == 'left':
        return {}
    steer, road = data['driver']['steering'], data.get('road', {})
    out: dict[str, Any] = {}
    if steer['type'] in ('sine', 'sine_with_dwell', 'ramp', 'sweep'):
        out['driver.steering.direction'] = 'right'
    elif steer['type'] == 'table':
        out['driver.steering.angle_deg'] = [-a for a in steer['angle_deg']]
    elif steer['path']['kind'] == 'circle':
        out['driver.steering.path.direction'] = 'right'
    elif steer['path']['kind'] == 'lane_change':
        out['driver.steering.path.offset'] = -steer['path']['offset']
    else:
        raise ConfigError(f"directions: scenario {data['name']} ({steer['path']['kind']} path) "
                          'cannot be mirrored; list only left')
    if 'split_mu' in road:
        out['road.split_mu'] = {'left': road['split_mu']['right'], 'right': road['split_mu']['left']}
    return out


def scenario_overrides(family: Family, values: dict[str, Any], direction: str) -> dict[str, Any]:
    """The scenario overrides of one run (checked by loading the scenario with them)."""
    data = load_yaml(scenario_path(family.scenario))
    road = data.get('road', {})
    out: dict[str, Any] = {}
    if 'mu' in values:
        if 'mu' not in road:
            raise ConfigError(f'scenario {family.scenario} has no road.mu (split mu?)')
        out['road.mu'] = values['mu']
    if 'split_mu' in values:
        if 'split_mu' not in road:
            raise ConfigError(f'scenario {family.scenario} has no road.split_mu')
        left, right = values['split_mu']
        out['road.split_mu'] = {'left': left, 'right': right}
    if 'mu_after' in values:
        if len(road.get('mu_steps', [])) != 1:
            raise ConfigError(f'scenario {family.scenario}: mu_after needs exactly one road.mu_steps '
                              f'entry, it has {len(road.get("mu_steps", []))}')
        out['road.mu_steps'] = [{**road['mu_steps'][0], 'mu': values['mu_after']}]
    if 'speed_kmh' in values:
        out['initial_speed_kmh'] = values['speed_kmh']
    if 'road.split_mu' in out:                      # the mirror swaps the pair given here
        data['road']['split_mu'] = out['road.split_mu']
    out.update(_mirror(data, direction))
    load_scenario(family.scenario, out)
    return out


def design_points(spec: CampaignSpec, index: int, family: Family) -> list[tuple[dict, dict]]:
    """The family's design points: (factor values, design coordinates for the report)."""
    factors = family.factors
    if not factors:
        return [({}, {})]
    if spec.design == 'grid':
        return [(dict(zip([f.name for f in factors], combo, strict=True)), {})
                for combo in itertools.product(*(f.grid() for f in factors))]
    d = len(factors)
    seed = spec.seed + 1000 * index
    samples = family.samples or spec.samples
    if spec.design == 'saltelli':
        base = qmc.Sobol(2 * d, scramble=True, seed=seed).random(samples)
        a, b = base[:, :d], base[:, d:]
        blocks = [('A', -1, a), ('B', -1, b)]
        for i in range(d):
            ab = a.copy()
            ab[:, i] = b[:, i]
            blocks.append(('AB', i, ab))
        names = [f.name for f in factors]
        return [({f.name: f.at(u) for f, u in zip(factors, row, strict=True)},
                 {'saltelli_matrix': m, 'saltelli_column': i, 'saltelli_row': j,
                  'saltelli_factors': names})
                for m, i, block in blocks for j, row in enumerate(block)]
    engine = {'sobol': lambda: qmc.Sobol(d, scramble=True, seed=seed),
              'halton': lambda: qmc.Halton(d, scramble=True, seed=seed),
              'lhs': lambda: qmc.LatinHypercube(d, seed=seed)}[spec.design]()
    units = engine.random(samples)
    return [({f.name: f.at(u) for f, u in zip(factors, row, strict=True)}, {'sample': j})
            for j, row in enumerate(units)]


def expand(spec: CampaignSpec) -> list[dict[str, Any]]:
    """Every run of ``spec``: family, scenario, direction, variant, factor values and the
    scenario overrides they make (JSON-ready; vehicles and configs are resolved later)."""
    runs = []
    for index, family in enumerate(spec.families):
        for point, (values, coords) in enumerate(design_points(spec, index, family)):
            for direction in family.directions:
                overrides = scenario_overrides(family, values, direction)
                for variant in spec.variants:
                    runs.append({'family': family.name, 'scenario': family.scenario,
                                 'direction': direction, 'variant': variant, 'point': point,
                                 'factors': {k: list(v) if isinstance(v, tuple) else v
                                             for k, v in values.items()},
                                 'design': coords, 'normal_driving': family.normal_driving,
                                 'scenario_overrides': overrides})
    return runs
