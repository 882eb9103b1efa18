"""Machine-readable reports of the benchmarks and evaluations."""
import json
import os
from pathlib import Path
import platform
import time
from typing import Any


def machine() -> dict[str, Any]:
    """What the numbers were measured on, and how fast it was then (speed_probe)."""
    return {'cpus': os.cpu_count(), 'processor': platform.processor() or platform.machine(),
            'python': platform.python_version(), 'python_loop_5M_s': speed_probe()}


def speed_probe() -> float:
    """s for a fixed pure-Python workload (5 million additions): this shared machine's
    speed drifts by a factor of 2-3 over a day, so absolute timings are read against it
    (about 0.3 s when it is fast)."""
    started = time.perf_counter()
    total = 0
    for i in range(5_000_000):
        total += i
    return round(time.perf_counter() - started, 3)


def load_average() -> dict[str, float]:
    """The machine's load average (runnable processes over 1, 5, 15 min): what else ran
    beside a benchmark."""
    one, five, fifteen = os.getloadavg()
    return {'1_min': round(one, 2), '5_min': round(five, 2), '15_min': round(fifteen, 2)}


def emit_json(report: dict[str, Any], output: str | Path | None) -> None:
    """Print ``report`` as JSON and, if ``output`` is given, write it there too."""
    text = json.dumps(report, indent=2)
    print(text)
    if output:
        Path(output).parent.mkdir(parents=True, exist_ok=True)
        Path(output).write_text(text + '\n')
