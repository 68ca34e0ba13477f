"""``make bench``: run every benchmark afresh and write bench/results.json.

Each module in BENCHES exposes ``run() -> {name: entry}`` with entries
``{"median_s": .., "ratio": .., "baseline": "..", "n": ..}`` where every ratio
is baseline time / our time (so larger is better), measured in the same run.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from pathlib import Path

# Every benchmark is one core against one core: idle OpenBLAS threads would spin on the other core
# and the NumPy/SciPy baselines gain nothing from threads on these small matrices. This must be
# set before NumPy is first imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# JAX/XLA on one thread as well, and the whole process on one core, so every peer gets what we get.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

BENCHES = (
    "bench.bench_core",
    "bench.bench_zhang",
    "bench.bench_ngamsom",
    "bench.bench_design",
    "bench.bench_digital",
    "bench.bench_batch",
    "bench.bench_sweeps",
    "bench.bench_export",
    "bench.bench_cli",
    "bench.bench_peers",
    "bench.bench_runtime",
    "bench.bench_custom",
)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="bench/results.json")
    ap.add_argument("--only", nargs="*", help="benchmark modules to run (default: all)")
    args = ap.parse_args()
    results = {}
    for mod in BENCHES:
        if args.only and mod.rsplit(".", 1)[-1] not in args.only and mod not in args.only:
            continue
        results.update(importlib.import_module(mod).run())
    Path(args.out).write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
    width = max(len(k) for k in results)
    for k, v in results.items():
        ratio = "" if v.get("ratio") is None else f"ratio {v['ratio']:.4g}"
        print(
            f"{k:<{width}}  median {v['median_s']:.4g} s  {ratio}  (baseline: {v.get('baseline', '')}; n={v.get('n')})"
        )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
