#!/usr/bin/env python3
"""Turns Google Benchmark JSON (rime-engine-bench --benchmark_out=...) into a
Markdown table: benchmark, device, size, time, throughput, GPU/CPU speed-up.

Benchmark names are split on '/': the part 'cpu' or 'cuda' is the device, a
size part is '1M'/'16M', a plain number or 'n:1048576', and Google
Benchmark's own suffixes (manual_time, real_time, ...) are dropped; what
remains is the benchmark's name. So BM_SortByKey/cuda/16M/manual_time and
BM_HashGridBuild/cuda/n:16777216/manual_time both fit, and new benchmarks in
rime-engine-bench need no change here.

Usage: bench_table.py [--title TEXT] [--note TEXT]... [--merged-out FILE] BENCH.json...

Several files (one per benchmark process, as tools/gpu-check.sh writes them)
are merged: the first file's context, every file's runs, in order.
"""
import argparse
import json
import re
import sys

DEVICES = ("cpu", "cuda")
GB_SUFFIXES = {"manual_time", "real_time", "process_time", "threads", "iterations", "repeats",
               "min_time", "min_warmup_time"}
SIZE_RE = re.compile(r"^(?:(?:n|size|elements|points):)?(\d+)([KMG]?)$")
UNIT_SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
MULTIPLIER = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30}


def parse_name(full):
    """Returns (benchmark, device, size label, size value) for a run name."""
    parts = full.split("/")
    name, device, size_label, size_value = [parts[0]], "", "", 0
    for p in parts[1:]:
        m = SIZE_RE.match(p)
        if p in DEVICES and not device:
            device = p
        elif m and not size_label:
            size_value = int(m.group(1)) * MULTIPLIER[m.group(2)]
            size_label = p.split(":")[-1] if m.group(2) else size_text(size_value)
        elif p.split(":")[0] in GB_SUFFIXES:
            continue
        else:
            name.append(p)
    return "/".join(name), device, size_label, size_value


def size_text(n):
    for unit, scale in (("G", 1 << 30), ("M", 1 << 20), ("K", 1 << 10)):
        if n >= scale and n % scale == 0:
            return f"{n // scale}{unit}"
    return str(n)


def time_text(seconds):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


def rate_text(per_second, unit):
    for prefix, scale in (("T", 1e12), ("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if per_second >= scale:
            return f"{per_second / scale:.3g} {prefix}{unit}/s"
    return f"{per_second:.3g} {unit}/s"


def pick_runs(benchmarks):
    """One entry per run name: the median aggregate when repetitions were
    asked for, else the single iteration run."""
    chosen = {}
    for b in benchmarks:
        key = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                chosen[key] = b
        elif key not in chosen:
            chosen[key] = b
    return chosen


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json_files", nargs="*")
    ap.add_argument("--title", default="")
    ap.add_argument("--note", action="append", default=[], help="a line under the table")
    ap.add_argument("--merged-out", help="also write the merged JSON here")
    args = ap.parse_args()
    data = {"context": {}, "benchmarks": []}
    for path in args.json_files:
        with open(path, encoding="utf-8") as f:
            part = json.load(f)
        data["context"] = data["context"] or part.get("context", {})
        data["benchmarks"] += part.get("benchmarks", [])
    if args.merged_out:
        with open(args.merged_out, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=1)

    ctx = data.get("context", {})
    rows = {}  # (benchmark, size value, size label) -> {device: run}
    order = []
    for run_name, b in pick_runs(data.get("benchmarks", [])).items():
        name, device, size_label, size_value = parse_name(run_name)
        key = (name, size_value, size_label)
        if key not in rows:
            rows[key] = {}
            order.append(key)
        rows[key][device or "?"] = b

    out = []
    if args.title:
        out += [f"### {args.title}", ""]
    for label, value in (
        ("date", ctx.get("date", "?")),
        ("host", f"{ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs"),
        ("cpu", ctx.get("rime.cpu", "?")),
        ("cuda", ctx.get("rime.cuda", "none")),
        ("benchmark library build", ctx.get("library_build_type", "?")),
    ):
        out.append(f"- {label}: {value}")
    out += [
        "",
        "| benchmark | device | size | time | throughput | GPU/CPU speed-up |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    for key in order:
        name, _, size_label = key
        by_device = rows[key]
        cpu_seconds = None
        for device in sorted(by_device, key=lambda d: DEVICES.index(d) if d in DEVICES else 9):
            b = by_device[device]
            if b.get("error_occurred"):
                out.append(f"| {name} | {device} | {size_label} | "
                           f"skipped: {b.get('error_message', 'error')} | | |")
                continue
            seconds = b["real_time"] * UNIT_SCALE[b.get("time_unit", "ns")]
            rates = []
            if "items_per_second" in b:
                rates.append(rate_text(b["items_per_second"], "items"))
            if "bytes_per_second" in b:
                rates.append(rate_text(b["bytes_per_second"], "B"))
            speedup = ""
            if device == "cpu":
                cpu_seconds = seconds
            elif device == "cuda" and cpu_seconds:
                speedup = f"{cpu_seconds / seconds:.3g}×"
            out.append(f"| {name} | {device} | {size_label} | {time_text(seconds)} | "
                       f"{', '.join(rates)} | {speedup} |")
    if args.note:
        out.append("")
        out += [f"- {n}" for n in args.note]
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
