"""Render ``src/scarapid/bench/recorded.json`` from the README's benchmark tables.

``scarapid bench --quick`` prints each ratio it measures beside the figure the README records. Those
figures are read from the README, never typed twice: every table row ``| `entry` | ... **figure** ...``
of an entry the quick run knows gives its first bold figure, and the nearest ``Machine [KEY]: ...``
line above the row says where it was measured. ``tests/test_bench_quick.py`` renders this again and
fails when the shipped file differs from the README.

    .venv/bin/python bench/recorded.py          # rewrite the file after the README's tables change
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
OUT = ROOT / "src" / "scarapid" / "bench" / "recorded.json"

MACHINE = re.compile(r"^Machine \[(\w+)\]: (.+)$")
ROW = re.compile(r"^\| `(\w+)` \|")
BOLD = re.compile(r"\*\*([0-9][0-9.,]*)(×?)\*\*")


def render(readme: str, names: list[str]) -> dict:
    """The README's figure and machine of each entry of ``names`` that has a row, and the machines' lines."""
    machines: dict[str, str] = {}
    entries: dict[str, dict] = {}
    key = None
    for line in readme.splitlines():
        m = MACHINE.match(line)
        if m:
            key = m.group(1)
            machines[key] = m.group(2).strip()
            continue
        row = ROW.match(line)
        if row is None or row.group(1) not in names or row.group(1) in entries:
            continue
        cells = line.split(" | ")
        fig = next((BOLD.search(c) for c in cells[2:] if BOLD.search(c)), None)
        if fig is None or key is None:
            raise ValueError(f"README row {row.group(1)!r}: no bold figure, or no Machine line above its table")
        entries[row.group(1)] = {"figure": fig.group(1) + fig.group(2), "ratio": float(fig.group(1).replace(",", "")),
                                 "machine": key}
    used = {e["machine"] for e in entries.values()}
    return {"source": "README.md, section Benchmarks (bench/recorded.py)",
            "machines": {k: v for k, v in machines.items() if k in used}, "entries": entries}


def names() -> list[str]:
    from scarapid.bench.quick import NAMES, NEEDS_MAKE_BENCH

    return [*NAMES, *NEEDS_MAKE_BENCH]


def text(readme: str | None = None) -> str:
    return json.dumps(render(README.read_text(encoding="utf-8") if readme is None else readme, names()),
                      indent=2, ensure_ascii=False) + "\n"


if __name__ == "__main__":  # the source tree's package, so that a checkout renders without an install
    sys.path.insert(0, str(ROOT / "src"))
    OUT.write_text(text(), encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}")
