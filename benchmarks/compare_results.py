"""Compare two benchmark result CSVs (``skyhaul bench`` gap or sim) row by row.

Rows are matched by (instance, method); every column both files have is compared, numbers to
a relative 1e-9 (the verifier's LPs differ in the last digits between HiGHS builds). Prints,
per method, how many rows are identical and each differing row with its columns, and how many
rows only one file has.

    python benchmarks/compare_results.py benchmarks/results/small/gap.csv /tmp/gap/gap.csv
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import Counter, defaultdict
from pathlib import Path

RELATIVE = 1e-9


def _rows(path: Path) -> dict[tuple[str, str], dict[str, str]]:
    with path.open(newline="") as handle:
        return {(r["instance"], r["method"]): r for r in csv.DictReader(handle)}


def _equal(a: str, b: str) -> bool:
    if a == b:
        return True
    try:
        return math.isclose(float(a), float(b), rel_tol=RELATIVE, abs_tol=1e-12)
    except ValueError:
        return False


def main(argv: list[str] | None = None) -> int:
    """Compare and print; exit 0 when every shared row is identical, 1 otherwise."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("committed", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--shown", type=int, default=8, help="differing rows shown per method")
    args = parser.parse_args(argv)
    old, new = _rows(args.committed), _rows(args.new)
    shared = sorted(set(old) & set(new))
    same: Counter[str] = Counter()
    differ: dict[str, list] = defaultdict(list)
    for key in shared:
        columns = [c for c in old[key] if c in new[key] and not _equal(old[key][c], new[key][c])]
        if columns:
            differ[key[1]].append((key[0], [(c, old[key][c], new[key][c]) for c in columns]))
        else:
            same[key[1]] += 1
    print(
        f"{len(shared)} rows compared; only in {args.committed}: {len(set(old) - set(new))};"
        f" only in {args.new}: {len(set(new) - set(old))}"
    )
    for method in sorted(set(same) | set(differ)):
        print(f"  {method}: {same[method]} identical, {len(differ[method])} differ")
        for instance, columns in differ[method][: args.shown]:
            shown = ", ".join(f"{c} {a} -> {b}" for c, a, b in columns)
            print(f"    {instance}: {shown}")
    return 0 if not differ else 1


if __name__ == "__main__":
    sys.exit(main())
