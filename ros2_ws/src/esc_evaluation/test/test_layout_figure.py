"""The layout rendered from a bag (esc_ros layout_figure): every plotted path of the
committed layout gives one finite value per message of its topic in an offline
closed-loop bag (the bus's topics and bytes), and the figure is written."""
import numpy as np

from esc_evaluation.runs import write_offline_bag
from esc_ros.bag_io import topic_counts
from esc_ros.layout_figure import BagView, default_layout, main, render
from esc_ros.layout_paths import layout_paths, load_layout, split_path


def test_every_plotted_path_has_a_value_per_message_and_the_figure_is_written(tmp_path):
    bag = write_offline_bag('paper_high_mu_turn_brake', 'proposed', {}, tmp_path / 'bag')
    layout = load_layout(default_layout())
    counts = topic_counts(bag)
    numeric = [p.path for p in layout_paths(layout) if p.numeric]
    view = BagView(bag, sorted({split_path(p)[0] for p in numeric}))
    for path in numeric:
        t, v = view.series(path)
        assert len(v) == counts[split_path(path)[0]] > 0 and np.all(np.isfinite(v)), path
    out = render(bag, default_layout(), tmp_path / 'view.png')
    assert out.stat().st_size > 50_000


def test_a_missing_bag_is_one_line_and_exit_2(tmp_path, capsys):
    assert main([str(tmp_path / 'nothing')]) == 2
    assert capsys.readouterr().err.strip().startswith('[layout_figure] error: bag ')
