#!/usr/bin/python3
"""The Python module's speed targets (docs/benchmarks.md, "## python"), CPU time (user + sys) throughout:

  - a call's overhead: wncs.freq.step_info on 100 samples and wncs.tds.rightmost_roots of DDE (16), each minus the
    same C++ call's CPU time from bench/python_bench (Google Benchmark, run first, as the baseline) <= 5 us;
  - the rightmost roots from Python within 1.5x of the C++ call;
  - a Monte Carlo of 1000 runs of fig12 from Python within 1.1x of the CLI's (`wncs simulate --scenario fig12
    --runs 1000`, the same threads), the CLI's CPU time from its rusage.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_timing.py build/bench/python_bench build/cli/wncs
"""
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

import wncs


def cpu_per_call(f, min_seconds=0.5, repetitions=5):
    """CPU seconds per call of f (process_time: user + sys of every thread of this process), the least of
    `repetitions` timings of at least min_seconds each (the machine is shared: the least is the least disturbed)."""
    f()
    n = 1
    while True:
        t0 = time.process_time()
        for _ in range(n):
            f()
        if time.process_time() - t0 >= min_seconds:
            break
        n *= 2
    best = float("inf")
    for _ in range(repetitions):
        t0 = time.process_time()
        for _ in range(n):
            f()
        best = min(best, (time.process_time() - t0) / n)
    return best


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(bench, cli, runs=1000, threads=2):
    out = subprocess.run([bench, "--benchmark_format=json", "--benchmark_min_time=0.5", "--benchmark_repetitions=5"],
                         capture_output=True, text=True, check=True).stdout
    cpp = {}  # the least of the repetitions, as for the Python calls
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            t = b["cpu_time"] * {"us": 1e-6, "ns": 1e-9, "ms": 1e-3}[b["time_unit"]]
            cpp[b["run_name"]] = min(cpp.get(b["run_name"], float("inf")), t)

    t = 0.05 * np.arange(100)
    y = 2.0 * (1 - np.exp(-t / 0.5))
    py_step = cpu_per_call(lambda: wncs.freq.step_info(t, y, y_final=2.0))

    p = wncs.System.paper()
    ki_c = p.ki / p.T  # the PI the boards run (tds_bench's DDE, analyze roots' default)
    A0 = [[0.0, 1.0], [0.0, -p.den[1]]]
    A1 = [[0.0, 0.0], [-ki_c * p.num[0], -p.kp * p.num[0]]]
    dde = wncs.tds.Dde(A0, [A1], [0.3])
    r = wncs.tds.rightmost_roots(dde, count=4)
    py_roots = cpu_per_call(lambda: wncs.tds.rightmost_roots(dde, count=4))

    cli_mc = py_mc = float("inf")
    for _ in range(3):  # alternately, the least of three each
        c0 = children_cpu()
        subprocess.run([cli, "simulate", "--scenario", "fig12", "--runs", str(runs), "--threads", str(threads),
                        "--format", "json"], capture_output=True, check=True)
        cli_mc = min(cli_mc, children_cpu() - c0)
        t0 = time.process_time()
        mc = wncs.sim.monte_carlo(p, runs, "fig12", threads=threads)
        py_mc = min(py_mc, time.process_time() - t0)

    rows = [
        ("step_info, 100 samples", cpp["BM_StepInfo100"], py_step, "overhead <= 5 us"),
        ("rightmost_roots, DDE (16), 4 roots", cpp["BM_Dde16Roots4"], py_roots, "<= 1.5x"),
        (f"Monte Carlo, {runs} runs fig12 (CLI)", cli_mc, py_mc, "<= 1.1x"),
    ]
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average {os.getloadavg()[0]:.1f}, CPU time "
          f"(least of 5 timings; Monte Carlo: least of 3, threads {threads})")
    print("| call | C++ / CLI | Python | overhead | ratio | target |")
    print("|---|---|---|---|---|---|")
    for name, a, b, target in rows:
        unit, scale = ("s", 1) if a > 0.1 else ("us", 1e6)
        print(f"| {name} | {a * scale:.4g} {unit} | {b * scale:.4g} {unit} | {(b - a) * 1e6:.3g} us | {b / a:.3f} | "
              f"{target} |")
    print(f"(roots: {r.roots[0].s}, residual {r.roots[0].residual:.1e}; Monte Carlo IAE median {mc.iae['median']:.6g})")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
