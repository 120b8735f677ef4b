"""The benchmark table: rows, targets, printing and the JSON record."""

import json
import operator
import platform
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OPERATORS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


class BenchmarkError(Exception):
    """A benchmark could not measure what it should (not a missed target)."""


@dataclass(frozen=True)
class Row:
    """One measured figure against its target.

    Attributes
    ----------
    figure : str
        What is measured.
    value : float
    unit : str
        Unit of ``value`` and ``limit``; ``"x"`` for a ratio.
    op, limit : str, float
        The target is ``value op limit``, e.g. ``"<=", 1.5``; ``op = ""``
        marks a row given for information only (no target, always met).
    note : str
        How it was measured (optional).
    """

    figure: str
    value: float
    unit: str
    op: str = ""
    limit: float | None = None
    note: str = ""

    @property
    def target(self):
        return f"{self.op} {self.limit:g}" if self.op else "(info)"

    @property
    def met(self):
        return True if not self.op else bool(OPERATORS[self.op](self.value, self.limit))

    def to_dict(self):
        return {**asdict(self), "target": self.target, "met": self.met}


def progress(message):
    print(f"  {message}", flush=True)


def best_of(function, repeats):
    """Wall times [s] of ``repeats`` calls of ``function()``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return times


def format_table(rows):
    header = ("figure", "measured", "unit", "target", "status")
    lines = [(r.figure, f"{r.value:.4g}", r.unit, r.target, "" if not r.op else "met" if r.met else "MISSED")
             for r in rows]
    widths = [max(len(str(c)) for c in column) for column in zip(header, *lines)]
    fmt = "  ".join(f"{{:{'<' if k in (0, 2, 3, 4) else '>'}{w}}}" for k, w in enumerate(widths))
    rule = "  ".join("-" * w for w in widths)
    return "\n".join([fmt.format(*header), rule] + [fmt.format(*line) for line in lines])


def record(rows, failures):
    """The JSON document of one run."""
    import numba
    import numpy
    return {
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "machine": platform.machine(),
        "platform": platform.platform(),
        "rows": [row.to_dict() for row in rows],
        "all_met": all(row.met for row in rows),
        "failures": failures,
    }


def write_json(path, document):
    from railsim.output import atomic_write
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: handle.write((json.dumps(document, indent=2) + "\n").encode()))
