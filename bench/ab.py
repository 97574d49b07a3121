#!/usr/bin/env python3
"""A/B timing of texfilter binaries: `texfilter bench` runs of each, alternated, side by side.

On a shared machine a single run's time moves with the host's load by more than most
changes are worth; runs of two builds taken in turns see the same load, so the ratio of
their medians is what to trust. Each round runs every binary once (the order rotating from
round to round, so that neither always runs first), each run printing its median and
fastest frame time per filter (`--json`); the table gives, per filter and binary, the
median of the rounds' medians and the fastest frame of all rounds, each with its ratio to
the first binary's. While the host is busy the medians swing; the fastest frames, which
only a quiet moment gives, swing less.

    cargo build --release && cp target/release/texfilter /tmp/texfilter-old
    # ... change, rebuild ...
    bench/ab.py --rounds 7 /tmp/texfilter-old target/release/texfilter -- \
        --size 1024x1024 --color linear --filters nearest,trilinear

Everything after `--` goes to `texfilter bench` as is (`--json` is added).
"""

import argparse
import json
import statistics
import subprocess
import sys


def bench_once(binary, bench_args):
    """One `bench --json` run: {filter: (median ms, fastest frame ms)}."""
    cmd = [binary, "bench", "--json", *bench_args]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"ab.py: cannot run {binary}: {e}")
    if done.returncode != 0:
        sys.exit(f"ab.py: {' '.join(cmd)} exited {done.returncode}:\n{done.stderr}")
    try:
        rows = json.loads(done.stdout)
    except json.JSONDecodeError as e:
        sys.exit(f"ab.py: {binary} printed no JSON ({e}):\n{done.stdout[:500]}")
    return {f"{r['filter']} ({r['threads']}t)": (r["median_ms"], r["min_ms"]) for r in rows}


def rotated(items, by):
    by %= len(items)
    return items[by:] + items[:by]


def main():
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        usage="%(prog)s [--rounds N] BINARY BINARY... -- BENCH_ARGS...",
    )
    parser.add_argument("--rounds", type=int, default=5, help="rounds of runs (default 5)")
    parser.add_argument("binaries", nargs="+", help="texfilter binaries, the first the baseline")
    argv = sys.argv[1:]
    bench_args = []
    if "--" in argv:
        cut = argv.index("--")
        argv, bench_args = argv[:cut], argv[cut + 1 :]
    args = parser.parse_args(argv)
    if len(args.binaries) < 2:
        parser.error("give at least two binaries to compare")
    if args.rounds < 1:
        parser.error("--rounds must be at least 1")

    # Keyed by place, not path: the same binary given twice (an A/A run, which shows the
    # noise floor) keeps two sets of runs.
    builds = list(enumerate(args.binaries))
    times = {i: {} for i, _ in builds}
    for r in range(args.rounds):
        for i, b in rotated(builds, r):
            for filt, ms in bench_once(b, bench_args).items():
                times[i].setdefault(filt, []).append(ms)
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)

    base = 0
    print(
        f"{args.rounds} rounds. median: the median of the runs' median frame times; "
        "fastest: the fastest frame of all runs (ms); ratios to the first binary's"
    )
    print(
        f"{'filter':<26} {'binary':<32} {'median':>9} {'ratio':>7} {'fastest':>9} {'ratio':>7}"
    )
    for filt in times[base]:
        base_median = statistics.median(m for m, _ in times[base][filt])
        base_fastest = min(f for _, f in times[base][filt])
        for i, b in builds:
            runs = times[i].get(filt)
            if not runs:
                continue
            median = statistics.median(m for m, _ in runs)
            fastest = min(f for _, f in runs)
            label = f"{i + 1}:{b[-30:]}"
            print(
                f"{filt:<26} {label:<32} {median:9.3f} {median / base_median:7.3f} "
                f"{fastest:9.3f} {fastest / base_fastest:7.3f}"
            )


if __name__ == "__main__":
    main()
