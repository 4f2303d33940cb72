#!/usr/bin/env python3
"""Prints the check-stage table of docs/BENCHMARKS.md from a Google Benchmark
JSON file: per N_hex, the time per candidate of every implementation and the
speed-up of fleetmap's check stage over the thesis baseline from the same run
(medians of the repetitions)."""
import json
import sys


def slam_table(data):
    print("| track | simulated (s) | computation (ms, median) | real-time factor |")
    print("|---:|---:|---:|---:|")
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        track = b["name"].split("/")[1].split("_")[0]
        print(f"| {track} | {b['simulated_s']:.1f} | {b['real_time']:,.0f} | "
              f"{b['realtime_factor']:.1f}x |")


def main(path, slam=False):
    with open(path) as f:
        data = json.load(f)
    if slam:
        ctx = data["context"]
        print(f"Run on {ctx.get('host_name', '?')}, {ctx['num_cpus']} CPUs at "
              f"{ctx['mhz_per_cpu']} MHz, {ctx['date']}")
        print()
        slam_table(data)
        return
    times = {}  # (name, n) -> microseconds
    large_map = None
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b["name"].startswith("BM_BuildLargeVisibilityMap"):
            large_map = b
            continue
        name, n = b["name"].split("/")[:2]
        n = n.split("_")[0]
        unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
        times[(name, int(n))] = b["real_time"] * unit
    ctx = data["context"]
    print(f"Run on {ctx.get('host_name', '?')}, {ctx['num_cpus']} CPUs at {ctx['mhz_per_cpu']} MHz, "
          f"{ctx['date']}")
    print()
    print("| N_hex | fleetmap check stage (us/candidate) | setup once per match (us) | "
          "transform then compare (us) | thesis nested loops (us) | speed-up vs thesis |")
    print("|---:|---:|---:|---:|---:|---:|")
    for n in sorted({n for (_, n) in times}):
        fast = times.get(("BM_CheckStageFleetmap", n))
        setup = times.get(("BM_EvaluatorSetup", n))
        plain = times.get(("BM_CheckStageTransformThenCompare", n))
        thesis = times.get(("BM_CheckStageThesisBaseline", n))
        fmt = lambda v: "-" if v is None else f"{v:,.1f}"
        ratio = f"{thesis / fast:,.0f}x" if thesis and fast else "-"
        print(f"| {n:,} | {fmt(fast)} | {fmt(setup)} | {fmt(plain)} | {fmt(thesis)} | {ratio} |")
    if large_map:
        unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[large_map["time_unit"]]
        print()
        print(f"Visibility map of 10^5 cells x 32 transmitters: {large_map['MiB']:.1f} MiB, "
              f"built in {large_map['real_time'] * unit:.0f} ms.")


if __name__ == "__main__":
    if sys.argv[1] == "--slam":
        main(sys.argv[2], slam=True)
    else:
        main(sys.argv[1])
