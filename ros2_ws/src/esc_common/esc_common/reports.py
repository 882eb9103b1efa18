"""Machine-readable reports of the benchmarks and evaluations."""
import json
import os
from pathlib import Path
import platform
from typing import Any


def machine() -> dict[str, Any]:
    """What the numbers were measured on."""
    return {'cpus': os.cpu_count(), 'processor': platform.processor() or platform.machine(),
            'python': platform.python_version()}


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
