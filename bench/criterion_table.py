#!/usr/bin/env python3
"""Prints the criterion results under target/criterion as a markdown table: median time
per benchmark and time per pose (or frame), to read linear scaling off at a glance.

    cargo bench -p motion-core -p motion-io && python3 bench/criterion_table.py
"""

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "target" / "criterion"


def size(label):
    m = re.fullmatch(r"1e(\d+)", label)
    return 10 ** int(m.group(1)) if m else None


def fmt(seconds):
    for unit, scale in (("s", 1), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds * 1e12:.3g} ps"


def main():
    rows = []
    for estimates in sorted(ROOT.glob("**/new/estimates.json")):
        parts = estimates.relative_to(ROOT).parts[:-2]
        if parts[0] == "report" or len(parts) < 2:
            continue
        benchmark = json.loads((estimates.parent / "benchmark.json").read_text())
        median = json.loads(estimates.read_text())["median"]["point_estimate"] * 1e-9
        throughput = benchmark.get("throughput") or {}
        rows.append((benchmark["full_id"], median, throughput))
    if not rows:
        sys.exit("no criterion results: run `cargo bench -p motion-core -p motion-io` first")
    print("| benchmark | median | per pose or frame, or throughput |")
    print("|---|---:|---:|")
    for name, median, throughput in rows:
        if "Bytes" in throughput:
            per = f"{throughput['Bytes'] / median / 1e6:.0f} MB/s"
        elif "Elements" in throughput:
            per = fmt(median / throughput["Elements"])
        else:
            n = size(name.rsplit("/", 1)[-1])
            per = fmt(median / n) if n else ""
        print(f"| `{name}` | {fmt(median)} | {per} |")


if __name__ == "__main__":
    main()
