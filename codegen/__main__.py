"""``python -m codegen`` writes generated/; ``--check`` only compares."""

from __future__ import annotations

import argparse
import sys

from .emit import GENERATED, render, stale, write_if_changed


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m codegen", description=__doc__)
    ap.add_argument("--check", action="store_true", help="fail if generated/ is stale")
    args = ap.parse_args(argv)
    files = render()
    if args.check:
        bad = stale(files)
        if bad:
            print("generated/ is stale; run `make generate`. Differing files:", file=sys.stderr)
            for name in bad:
                print(f"  generated/{name}", file=sys.stderr)
            return 1
        print(f"generated/ is current ({len(files)} files)")
        return 0
    GENERATED.mkdir(exist_ok=True)
    written = [n for n, t in sorted(files.items()) if write_if_changed(GENERATED / n, t)]
    for extra in stale(files):
        (GENERATED / extra).unlink()
        written.append(f"{extra} (removed)")
    print(f"generated/: {len(files)} files, {len(written)} changed" + "".join(f"\n  {w}" for w in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
