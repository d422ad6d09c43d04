#!/usr/bin/env python3
"""Every CSV the tools write parses with Python's csv module with typed columns:
a column is numeric (every field a number, or empty for a missing value), boolean (true/false, or
empty), or text (no field of it a number: labels, rule names); never a mix such as "-" or "0 of 990"
in a numeric column. Comment lines (#) before the header are allowed.

usage: check_csv.py WNCS_EXE SOURCE_DIR WORK_DIR
"""
import csv
import io
import os
import subprocess
import sys

exe, src, work = (os.path.abspath(a) for a in sys.argv[1:4])
os.makedirs(work, exist_ok=True)
ex = lambda f: os.path.join(src, "examples", f)
w = lambda f: os.path.join(work, f)

# (name, args, file the CSV is in: None = stdout)
CASES = [
    ("analyze roots", ["analyze", "roots", "--format", "csv"], None),
    ("analyze roots --sweep", ["analyze", "roots", "--sweep", "0.1:0.5:0.1", "--format", "csv"], None),
    ("analyze tcrit", ["analyze", "tcrit", "--format", "csv"], None),
    ("analyze loop", ["analyze", "loop", "--format", "csv"], None),
    ("approx compare", ["approx", "compare", "--tau", "0.5", "--format", "csv"], None),
    ("approx compare ise2", ["approx", "compare", "--series", "dfr,marshall,ise2", "--tau", "1", "--format", "csv"], None),
    ("approx fit", ["approx", "fit", "--tau", "0.24,1", "--format", "csv"], None),
    ("discretize plant", ["discretize", "plant", "--method", "all", "--format", "csv"], None),
    ("discretize predictor", ["discretize", "predictor", "--format", "csv"], None),
    ("discretize predictor --tau", ["discretize", "predictor", "--tau", "0.1", "--format", "csv"], None),
    ("discretize plant (tustin --prewarp)", ["discretize", "plant", "--method", "tustin", "--prewarp", "5", "--format", "csv"], None),
    ("simulate", ["simulate", "--scenario", "fig12", "--format", "csv"], None),
    ("simulate --duplicate", ["simulate", "--scenario", "fig12", "--duplicate", "0.1", "--format", "csv"], None),
    ("simulate --runs", ["simulate", "--scenario", "fig12", "--runs", "8", "--format", "csv"], None),
    ("simulate --csv", ["simulate", "--scenario", "fig12", "--csv", w("sim.csv")], w("sim.csv")),
    ("simulate --events", ["simulate", "--scenario", "fig12", "--events", w("ev.csv")], w("ev.csv")),
    ("estimate", ["estimate", ex("table1-trace.csv"), "--format", "csv"], None),
    ("sysid fit", ["sysid", "fit", ex("motor-step.csv"), "--format", "csv"], None),
]


def is_num(s):
    try:
        float(s)
        return s.strip().lower() not in ("nan", "inf", "-inf", "+inf", "infinity")
    except ValueError:
        return False


# Columns that hold a yes/no answer: true/false (or empty), not 1/0 or yes/no.
BOOL_COLUMNS = {"stable", "converged", "destabilizing", "saturated", "stable_at_zero", "unstable", "oscillating",
                "settled", "fractional"}


def check(name, text):
    lines = [l for l in text.splitlines() if not l.startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    if len(rows) < 2:
        return [f"{name}: no data rows"]
    head, data = rows[0], rows[1:]
    errs = []
    if len(set(head)) != len(head):
        errs.append(f"{name}: duplicate column names {head}")
    for r, row in enumerate(data, 2):
        if len(row) != len(head):
            errs.append(f"{name}: row {r} has {len(row)} fields, header {len(head)}")
            return errs
    for c, col in enumerate(head):
        vals = [row[c] for row in data]
        filled = [v for v in vals if v != ""]
        nums = [v for v in filled if is_num(v)]
        if col in BOOL_COLUMNS and set(filled) - {"true", "false"}:
            errs.append(f"{name}: boolean column '{col}' must be true/false/empty, has {sorted(set(filled))[:3]}")
        elif nums and len(nums) != len(filled):
            bad = sorted({v for v in filled if not is_num(v)})[:3]
            errs.append(f"{name}: column '{col}' is numeric but has {bad}")
        elif not nums and filled and set(filled) - {"true", "false"} and set(filled) & {"yes", "no", "True", "False", "-"}:
            errs.append(f"{name}: column '{col}' booleans/missing must be true/false/empty, has {sorted(set(filled))[:3]}")
    return errs


# Writers that still break the convention, with whose code they are. Their errors are
# printed but do not fail the test; remove an entry when its writer is fixed (the test says so).
KNOWN = {
}

failed = []
for name, args, path in CASES:
    p = subprocess.run([exe] + args, capture_output=True, text=True, cwd=work)
    if p.returncode != 0:
        failed.append(f"{name}: exit {p.returncode}: {p.stderr.strip()}")
        continue
    text = p.stdout if path is None else open(path, encoding="utf-8").read()
    e = check(name, text)
    if name in KNOWN:
        print(f"{'known' if e else 'FIXED'} {name}: {KNOWN[name]}" + ("" if e else " -- now passes: remove it from KNOWN"))
        for x in e:
            print("      " + x)
        continue
    print(f"{'FAIL' if e else 'ok  '} {name}")
    failed += e
for f in failed:
    print(f)
sys.exit(1 if failed else 0)
