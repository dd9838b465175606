#!/usr/bin/env python3
"""Markdown tables of bench/gpu/run.sh's results: the benchmarks on each device, CDM's iteration
ratio, and the training runs' rates with a 500k-step run's time extrapolated from them.

usage: summarize.py OUT_DIR DEVICE
"""
import csv
import json
import os
import sys

UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
PAPER_HOURS = {"pendulum": 1.6, "half_cheetah": 10.8}  # Table 3, RTX 3090


def load_bench(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration" or "error_occurred" in b:
            continue
        out[b["name"].split("/min_time")[0]] = b["real_time"] * UNIT_MS[b.get("time_unit", "ns")]
    return out


def fmt_ms(v):
    return "—" if v is None else (f"{v:.3g} ms" if v < 1000 else f"{v / 1000:.3g} s")


def bench_tables(out, device):
    dev = load_bench(os.path.join(out, f"bench-{device}.json"))
    cpu = load_bench(os.path.join(out, "bench-cpu.json")) if device != "cpu" else {}
    if not dev:
        return ["No benchmark results (see run.log)."]
    lines = [f"| benchmark | {device} | one CPU thread, same machine | CPU / {device} |", "|---|---|---|---|"]
    for name, t in dev.items():
        c = cpu.get(name)
        ratio = f"{c / t:.2f}" if c else "—"
        lines.append(f"| {name} | {fmt_ms(t)} | {fmt_ms(c)} | {ratio} |")
    lines += ["", "CDM iteration over the same parts without the metric and the contraction term (paper Table 3:"
              " 1.23 against MBPO on an RTX 3090; CPU floor ≈ 1.40):", ""]
    lines += ["| env | " + " | ".join([device] + (["CPU"] if cpu else [])) + " |",
              "|---|" + "---|" * (2 if cpu else 1)]
    for env in ("pendulum", "half_cheetah"):
        row = []
        for table in [dev] + ([cpu] if cpu else []):
            a, b = table.get(f"BM_CdmIteration/{env}"), table.get(f"BM_CdmNoMetricIteration/{env}")
            row.append(f"{a / b:.2f}" if a and b else "—")
        lines.append(f"| {env} | " + " | ".join(row) + " |")
    return lines


def train_rows(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r.get("env_steps") and r.get("wall_s")]
    return [(int(r["env_steps"]), float(r["wall_s"])) for r in rows]


def train_table(out, device):
    lines = [f"| env (`--preset paper`, {device}) | env steps run | wall s | s per 1,000 steps after the first"
             " iteration | 500k steps, extrapolated | paper (RTX 3090) |", "|---|---|---|---|---|---|"]
    for env in ("pendulum", "half_cheetah"):
        path = os.path.join(out, f"train-{env}", "metrics.csv")
        if not os.path.exists(path):
            lines.append(f"| {env} | no metrics.csv | | | | {PAPER_HOURS[env]} h |")
            continue
        rows = train_rows(path)
        if len(rows) < 2:
            lines.append(f"| {env} | {rows[-1][0] if rows else 0} | {rows[-1][1] if rows else 0:.1f} |"
                         f" fewer than 2 iterations | | {PAPER_HOURS[env]} h |")
            continue
        (s0, w0), (s1, w1) = rows[0], rows[-1]
        per_step = (w1 - w0) / (s1 - s0)
        total = w0 + (500000 - s0) * per_step
        lines.append(f"| {env} | {s1} | {w1:.1f} | {per_step * 1000:.3f} | {total / 3600:.2f} h ({total:.0f} s) |"
                     f" {PAPER_HOURS[env]} h |")
    return lines


def main():
    out, device = sys.argv[1], sys.argv[2]
    print("## Benchmarks\n")
    print("\n".join(bench_tables(out, device)))
    print("\n## Training\n")
    print("\n".join(train_table(out, device)))
    print("\nThe 500k-step times are the first iteration's wall time plus the later iterations' rate (evaluation"
          " included) times the remaining steps: an extrapolation from the rows above, not a 500k-step run.")


if __name__ == "__main__":
    main()
