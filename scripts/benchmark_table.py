#!/usr/bin/env python3
"""Prints the check-stage table of docs/BENCHMARKS.md from a Google Benchmark
JSON file: per N_hex, the time per candidate of every implementation and the
speed-up of fleetmap's check stage over the thesis baseline from the same run
(medians of the repetitions)."""
import json
import sys


SLAM_VARIANTS = {  # the counter "variant" of bench/slam_benchmark.cc (since 2026-12-24, late)
    0: "defaults (regularized resampling 0.5, 100 particles per new transmitter, "
       "counting before the first sighting)",
    1: "the first defaults (no regularization, 200 particles, no counting before the first sighting)",
    2: "defaults without counting before the first sighting",
    3: "defaults, 30 particles per m of TOA",
    4: "defaults, 200 particles per new transmitter",
}


def slam_table(data):
    """Per track and options (the counter "variant", since 2026-12-24; older
    JSON has the defaults of its day only), the time per run and the
    real-time factor, and the time of each variant over the defaults' from
    the same run."""
    rows = {}  # track -> {variant: benchmark}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        track = int(b["name"].split("/")[1].split(":")[-1].split("_")[0])
        rows.setdefault(track, {})[int(b.get("variant", 0))] = b
    print("| track | simulated (s) | options | computation per run (ms, median) | "
          "real-time factor | time against the defaults |")
    print("|---:|---:|---|---:|---:|---:|")
    for track in sorted(rows):
        base = rows[track].get(0)
        for variant, b in sorted(rows[track].items()):
            runs = b.get("filter_seeds", 1)  # an iteration runs the filter once per seed
            ratio = "" if variant == 0 or base is None else \
                f"{b['real_time'] / base['real_time']:.2f}"
            print(f"| {track} | {b['simulated_s']:.1f} | {SLAM_VARIANTS[variant]} | "
                  f"{b['real_time'] / runs:,.0f} | {b['realtime_factor']:.1f}x | {ratio} |")


UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}  # Google Benchmark's time_unit


def fleet_tables(merger_path, fleet_path):
    """The merger's cost per update and the fleet's latency and throughput."""
    with open(merger_path) as f:
        merger = json.load(f)
    with open(fleet_path) as f:
        fleet = json.load(f)
    ctx = fleet["context"]
    print(f"Run on {ctx.get('host_name', '?')}, {ctx['num_cpus']} CPUs at {ctx['mhz_per_cpu']} MHz, "
          f"{ctx['date']}")
    print()
    print("| merger benchmark (no DDS) | cells | agents | ms per update |")
    print("|---|---:|---:|---:|")
    for b in merger["benchmarks"]:
        parts = b["name"].split("/")
        unit = UNIT_MS[b["time_unit"]]
        cells = parts[1] if len(parts) > 1 else "-"
        agents = parts[2] if len(parts) > 2 else "-"
        print(f"| {parts[0]} | {int(cells):,} | {agents} | {b['real_time'] * unit:,.1f} |")
    print()
    print("| end to end over DDS | cells | agents | p50 (ms) | p99 (ms) | updates/s processed "
          "| offered/s | merger CPU ms/update |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    conversions = []
    for b in fleet["benchmarks"]:
        parts = b["name"].split("/")
        if parts[0] in ("BM_EncodeAgentMap", "BM_DecodeAgentMap"):
            conversions.append(b)
            continue
        cells, agents = int(parts[1]), int(parts[2])
        if "error_occurred" in b and b["error_occurred"]:
            print(f"| {parts[0]} | {cells:,} | {agents} | error: {b.get('error_message', '')} "
                  "| | | | |")
        elif parts[0] == "BM_Latency":
            print(f"| latency | {cells:,} | {agents} | {b['p50_ms']:.1f} | {b['p99_ms']:.1f} | | | |")
        else:
            # merger_cpu_ms_per_update: since 2026-12-17 (older JSON lacks it).
            cpu = b.get("merger_cpu_ms_per_update")
            cpu_text = f"{cpu:.1f}" if cpu is not None else ""
            print(f"| throughput | {cells:,} | {agents} | | | {b['updates_per_s']:.1f} | "
                  f"{b['published_per_s']:.0f} | {cpu_text} |")
    if conversions:
        print()
        print("| conversion (no DDS traffic) | cells | ms per map |")
        print("|---|---:|---:|")
        for b in conversions:
            parts = b["name"].split("/")
            unit = UNIT_MS[b["time_unit"]]
            what = "agent map to IDL sample" if parts[0] == "BM_EncodeAgentMap" else \
                "IDL sample to validated map"
            print(f"| {what} | {int(parts[1]):,} | {b['real_time'] * unit:,.2f} |")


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
        unit = UNIT_MS[large_map["time_unit"]]
        print()
        print(f"Visibility map of 10^5 cells x 32 transmitters: {large_map['MiB']:.1f} MiB, "
              f"built in {large_map['real_time'] * unit:.0f} ms.")


if __name__ == "__main__":
    if sys.argv[1] == "--slam":
        main(sys.argv[2], slam=True)
    elif sys.argv[1] == "--fleet":
        fleet_tables(sys.argv[2], sys.argv[3])
    else:
        main(sys.argv[1])
