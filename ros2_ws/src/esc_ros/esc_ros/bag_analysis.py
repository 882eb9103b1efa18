"""Analysis of recorded runs: time series of a topic, a run's metrics and the delivery
accounting (what each node said it published against what the bag holds)."""
from collections import Counter
from pathlib import Path

import numpy as np

from esc_common import metrics, topics
from esc_ros.bag_io import counts_and_messages
from esc_ros.conversions import stamp_ns

#: the plant's DiagnosticStatus name (its summary, not a shutdown status, reports its count)
PLANT_DIAGNOSTICS = 'esc_plant_sim: plant_sim'
#: the messages of an ESC node's last status of a run, which carries its published counts
#: (at process exit; at the end of a run of a series, esc_ros.esc_node)
FINAL_REPORTS = ('shutdown', 'run end')

def bag_tables(bag: Path, wanted: dict[str, tuple[str, ...]]) -> dict[str, dict[str, np.ndarray]]:
    """Per topic of ``wanted`` (topic: fields), the fields of every message on it (plus
    'step' and 'stamp' in ns) as arrays, in log order; read in one pass over the bag
    (``bag_io.counts_and_messages``)."""
    names = {topics.absolute(topic): topic for topic in wanted}
    out: dict[str, dict[str, list]] = {
        topic: {f: [] for f in (*fields, 'step', 'stamp')} for topic, fields in wanted.items()}
    for name, _, msg in counts_and_messages(bag, list(names))[1]:
        topic = names[name]
        table = out[topic]
        for f in wanted[topic]:
            table[f].append(np.array(getattr(msg, f)))
        table['step'].append(msg.step)
        table['stamp'].append(stamp_ns(msg.header.stamp))
    return {topic: {k: np.array(v) for k, v in table.items()} for topic, table in out.items()}


def bag_series(bag: Path, topic: str, fields: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Fields of every message on ``topic`` (plus 'step' and 'stamp' in ns) as arrays, in
    log order."""
    return bag_tables(bag, {topic: fields})[topic]


def bag_summary(bag: Path) -> dict:
    """Metrics of the run, from the recorded messages (not from memory), rounded for
    printing."""
    tables = bag_tables(bag, {topics.PLANT_TRUTH: ('vx', 'vy', 'beta', 'yaw_rate'),
                              topics.YAW_MOMENT: ('mz', 'yaw_rate_desired')})
    t, cmd = tables[topics.PLANT_TRUTH], tables[topics.YAW_MOMENT]
    if not len(t['vx']):
        return {'truth_messages': 0}
    steps = cmd['step'].astype(int)          # empty when no ESC ran
    summary = metrics.run_summary(t['stamp'] * 1e-9, t['beta'], t['vx'], t['vy'],
                                  t['yaw_rate'][steps], cmd['mz'], cmd['yaw_rate_desired'])
    return {'truth_messages': len(t['vx']),
            **{k: round(v, 4) if isinstance(v, float) else v for k, v in summary.items()}}


def delivery_counts(bag: Path, plant_summary: dict) -> tuple[dict[str, int], dict[str, int]]:
    """(sent, recorded) per topic, over the publishers that said what they sent: the
    plant's summary and each ESC node's final diagnostics of the run ('shutdown' or
    'run end', with published[<topic>] values). /diagnostics is shared by every node, so its recorded
    count is that of the reporting nodes' statuses only: a publisher that could not report
    (interrupted before its summary, killed, another stack in the domain) is left out on
    both sides instead of looking like messages the recorder received too many of."""
    sent: Counter = Counter()
    reporters: set[str] = set()
    if plant_summary.get('published'):
        reporters.add(PLANT_DIAGNOSTICS)
        for topic, n in plant_summary['published'].items():
            sent[topics.absolute(topic)] += n
    per_node: Counter = Counter()
    counts, diagnostics = counts_and_messages(bag, [topics.DIAGNOSTICS])
    for _, _, msg in diagnostics:
        per_node.update({status.name for status in msg.status})
        for status in msg.status:
            if status.message in FINAL_REPORTS:
                reporters.add(status.name)
                sent.update({topics.absolute(kv.key[len('published['):-1]): int(kv.value)
                             for kv in status.values if kv.key.startswith('published[')})
    recorded = {t: n for t, n in counts.items() if t in sent}
    if topics.DIAGNOSTICS in sent:
        recorded[topics.DIAGNOSTICS] = sum(per_node[name] for name in reporters)
    return dict(sent), recorded
