"""layout_figure: draws a bag the way a Foxglove layout shows it, one matplotlib panel
per layout panel (the same message paths, the same titles and labels), as a PNG.

    ros2 run esc_ros layout_figure bags/my_run                 # -> bags/my_run/layout.png
    ros2 run esc_ros layout_figure bags/my_run --layout my.json -o /tmp/view.png

For where no browser runs (CI, a report). Plot panels are drawn against the header
stamp (or their custom x path), State Transitions as one step line per path, the 3D
panel as the car's poses seen from above, the diagnostics as the worst level each
status reached and its last message, Raw Messages as the last message's fields.
"""
import argparse
from collections.abc import Iterator
from pathlib import Path
import sys
from typing import Any

import matplotlib
from mcap.exceptions import McapError

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from esc_common.config import package_share_dir  # noqa: E402
from esc_ros.bag_io import counts_and_messages  # noqa: E402
from esc_ros.layout_paths import layout_paths, load_layout, panel_kind, split_path, value  # noqa: E402

LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}
COLUMNS = 4


def default_layout() -> Path:
    return package_share_dir('esc_ros', 'foxglove') / 'esc.json'


def panel_order(node: Any) -> Iterator[str]:
    """The panel ids of a mosaic layout tree, left to right, top to bottom."""
    if isinstance(node, str):
        yield node
    else:
        yield from panel_order(node['first'])
        yield from panel_order(node['second'])


class BagView:
    """The decoded messages of a bag per topic, in log-time order."""

    def __init__(self, bag: Path, topics: list[str]) -> None:
        _, messages = counts_and_messages(bag, topics)
        self.messages: dict[str, list[tuple[int, Any]]] = {t: [] for t in topics}
        for topic, stamp, msg in messages:
            self.messages[topic].append((stamp, msg))
        stamps = [s for series in self.messages.values() for s, _ in series]
        self.t0 = min(stamps) if stamps else 0

    def series(self, path: str) -> tuple[np.ndarray, np.ndarray]:
        """(time s from the bag's first message, value) of a message path."""
        topic, steps = split_path(path)
        rows = self.messages.get(topic, [])
        t = np.array([(s - self.t0) * 1e-9 for s, _ in rows])
        v = np.array([float(value(m, steps)) for _, m in rows])
        return t, v


def draw_plot(ax, config: dict, view: BagView) -> None:
    custom = config.get('xAxisVal') == 'custom'
    for entry in config['paths']:
        t, v = view.series(entry['value'])
        x = view.series(config['xAxisPath']['value'])[1] if custom else t
        ax.plot(x[:len(v)], v[:len(x)], label=entry.get('label', entry['value']), lw=1.0)
    ax.set_xlabel(config['xAxisPath']['value'].rsplit('.', 1)[-1] + ' (m)' if custom else 't (s)')
    if custom:
        ax.set_aspect('equal', adjustable='datalim')
    ax.legend(fontsize=6, loc='best')


def draw_transitions(ax, config: dict, view: BagView) -> None:
    labels = []
    for row, entry in enumerate(config['paths']):
        t, v = view.series(entry['value'])
        span = max(1.0, float(np.ptp(v))) if len(v) else 1.0
        ax.step(t, row + 0.8 * (v - (v.min() if len(v) else 0)) / span, where='post', lw=1.0)
        if len(v):
            for k in np.flatnonzero(np.diff(v, prepend=np.nan) != 0)[:12]:
                ax.annotate(f'{v[k]:g}', (t[k], row + 0.82), fontsize=5)
        labels.append(entry.get('label', entry['value']))
    ax.set_yticks(range(len(labels)), labels, fontsize=6)
    ax.set_xlabel('t (s)')


def draw_diagnostics(ax, config: dict, view: BagView) -> None:
    worst: dict[str, tuple[int, str]] = {}
    for _, msg in view.messages.get(config['topicToRender'], []):
        for status in msg.status:
            level = int.from_bytes(status.level, 'little') if isinstance(status.level, bytes) \
                else int(status.level)
            before = worst.get(status.name, (0, ''))[0]
            worst[status.name] = (max(before, level), status.message)
    lines = [f'{LEVELS.get(level, level):5s} {name}: {message}'[:90]
             for name, (level, message) in sorted(worst.items())]
    ax.text(0.0, 1.0, '\n'.join(lines) or '(no diagnostics)', va='top', family='monospace',
            fontsize=5.5, transform=ax.transAxes)
    ax.set_title(f'diagnostics: worst level per status ({config["topicToRender"]})', fontsize=8)
    ax.axis('off')


def draw_poses(ax, config: dict, view: BagView) -> None:
    for topic in config.get('topics', {}):
        rows = view.messages.get(topic, [])
        if not rows:
            continue
        x = np.array([m.pose.position.x for _, m in rows])
        y = np.array([m.pose.position.y for _, m in rows])
        qz = np.array([m.pose.orientation.z for _, m in rows])
        qw = np.array([m.pose.orientation.w for _, m in rows])
        yaw = 2.0 * np.arctan2(qz, qw)
        ax.plot(x, y, lw=0.8, color='0.5')
        every = max(1, len(x) // 12)
        ax.quiver(x[::every], y[::every], np.cos(yaw[::every]), np.sin(yaw[::every]),
                  color='#e8452c', scale=25, width=0.006, label=f'{topic} (heading)')
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x in map (m)')
    ax.legend(fontsize=6)


def draw_raw(ax, config: dict, view: BagView) -> None:
    topic, steps = split_path(config['topicPath'])
    rows = view.messages.get(topic, [])
    if rows:
        msg = value(rows[-1][1], steps)
        names = [n for n in dir(msg) if not n.startswith('_') and not callable(getattr(msg, n))]
        text = '\n'.join(f'{n}: {getattr(msg, n)!s}'[:60] for n in names[:20])
    else:
        text = '(no message)'
    ax.text(0.0, 1.0, text, va='top', family='monospace', fontsize=5.5, transform=ax.transAxes)
    ax.set_title(f'last message on {config["topicPath"]}', fontsize=8)
    ax.axis('off')


DRAW = {'Plot': draw_plot, 'StateTransitions': draw_transitions, '3D': draw_poses,
        'DiagnosticSummary': draw_diagnostics, 'DiagnosticStatusPanel': draw_diagnostics,
        'RawMessages': draw_raw}


def render(bag: Path, layout_file: Path, out: Path) -> Path:
    """Draw ``bag`` with the panels of ``layout_file`` into ``out``."""
    layout = load_layout(layout_file)
    topics = sorted({split_path(p.path)[0] for p in layout_paths(layout)})
    view = BagView(bag, topics)
    panels = [p for p in panel_order(layout['layout']) if panel_kind(p) in DRAW]
    rows = -(-len(panels) // COLUMNS)
    fig, axes = plt.subplots(rows, COLUMNS, figsize=(4.2 * COLUMNS, 3.0 * rows), squeeze=False)
    for ax, panel in zip(axes.flat, panels, strict=False):
        config = layout['configById'][panel]
        DRAW[panel_kind(panel)](ax, config, view)
        if 'title' in config:
            ax.set_title(config['title'], fontsize=8)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis('off')
    fig.suptitle(f'{bag.name}: the panels of {layout_file.name}', fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag', type=Path, help='bag directory (a recorder or offline bag)')
    parser.add_argument('--layout', type=Path, default=None,
                        help='Foxglove layout JSON (default: the shipped foxglove/esc.json)')
    parser.add_argument('-o', '--output', type=Path, default=None,
                        help='PNG to write (default: <bag>/layout.png)')
    args = parser.parse_args(argv)
    layout = args.layout or default_layout()
    for what, path in (('bag', args.bag), ('layout', layout)):
        if not path.exists():
            print(f'[layout_figure] error: {what} {path} not found; give an existing one',
                  file=sys.stderr)
            return 2
    try:
        out = render(args.bag, layout, args.output or args.bag / 'layout.png')
    except (ValueError, LookupError, OSError, McapError) as err:   # JSON, paths, bag, disk
        print(f'[layout_figure] error: {err}; give a recorder bag and a Foxglove layout JSON',
              file=sys.stderr)
        return 2
    print(f'[layout_figure] wrote {out}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
