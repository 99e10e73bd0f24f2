"""Check episode stores for damage: metadata, chunk files and every file's CRC-32.

    python -m mtpi.data.verify data/quickstart/lift_robot [data/quickstart/lift_human ...]

Prints one line per store (and one per damaged episode); exit 0 if every store is intact, 1 if
any episode is damaged (delete it and collect again: ``mtpi.collect`` refills the gap), 2 if a
path is not a store or an array declares a codec mtpi's writer never uses (numcodecs' pickle:
refused, never decoded). Opening a store for training already checks chunk files and sizes; this
also reads every byte.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from mtpi.data.store import EpisodeStore, StoreError


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mtpi.data.verify", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("paths", nargs="+", help="episode store directories")
    args = parser.parse_args(argv)
    damaged = False
    for path in args.paths:
        try:
            store = EpisodeStore.open(path, verify=False)
            problems = store.verify()  # raises on an array it must not decode (ForeignCodecError)
        except StoreError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        n = len(store)
        if problems:
            damaged = True
            print(f"{path}: {len(problems)} of {n} episodes damaged")
            for line in problems:
                print(f"  {line}")
        else:
            print(f"{path}: {n} episodes intact ({store.task}, {store.embodiment})")
    return 1 if damaged else 0


if __name__ == "__main__":
    sys.exit(main())
