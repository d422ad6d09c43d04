#!/usr/bin/env python3
"""Fig. 9 and a Monte Carlo band of Fig. 12 from Python, with matplotlib (headless: the Agg backend).

Left: the real parts of the four rightmost characteristic roots of the loop without predictor (DDE (16) as the
paper prints it, by default: --model as-built for the PI the boards run) against the network delay, by rank, with the critical delay marked (wncs.tds.sweep,
wncs.tds.critical_delay). Right: the speed of the fig12 scenario (RTT uniform on 0.370-0.636 s, adaptive Smith
predictor with DFR) over many seeds, its median and 5-95 % band, and one run (wncs.sim.simulate).

    /usr/bin/python3 examples/python/fig9_fig12.py [--quick] [--config FILE] [OUT.png]

Needs the wncs module (cmake --install, or PYTHONPATH=build/python). --quick: fewer delays and runs (CI).
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wncs  # noqa: E402


def ranked_real_parts(sweep, ranks):
    """Per delay, the real parts of the `ranks` rightmost roots in the upper half plane (a pair counts once)."""
    out = np.full((len(sweep.points), ranks), np.nan)
    for i, p in enumerate(sweep.points):
        re = sorted((x.re for x in p.roots if x.im >= 0 for _ in range(x.multiplicity)), reverse=True)[:ranks]
        out[i, : len(re)] = re
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="fig9_fig12.png")
    ap.add_argument("--config", help="a system file (default: the paper's motor)")
    ap.add_argument("--quick", action="store_true", help="fewer delays and runs (CI)")
    ap.add_argument("--model", default="dde16-as-printed", choices=["dde16-as-printed", "as-built"],
                    help="how the loop reads Ki: DDE (16) as the paper prints it (Fig. 9, the default here) or the "
                    "PI the boards run, Kp + (Ki/T)/s")
    a = ap.parse_args()
    system = wncs.System.from_file(a.config) if a.config else wncs.System.paper()

    taus = np.linspace(0.0, 1.0, 51 if a.quick else 501)
    sweep = wncs.tds.sweep(system, taus, count=8, model=a.model)
    re = ranked_real_parts(sweep, 4)
    tc = wncs.tds.critical_delay(system, max_tau=1.0, model=a.model)

    runs = 8 if a.quick else 100
    traces = [wncs.sim.simulate(system, "fig12", seed=seed) for seed in range(1, runs + 1)]
    t = traces[0].t
    y = np.array([r.y for r in traces])
    lo, med, hi = np.percentile(y, [5, 50, 95], axis=0)

    fig, (ax9, ax12) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    for k in range(4):
        ax9.plot(taus, re[:, k], label="rank 1 (rightmost root)" if k == 0 else f"rank {k + 1}")
    ax9.axhline(0, color="k", lw=0.6)
    if tc.tau_crit is not None:
        ax9.axvline(tc.tau_crit, color="r", ls="--", lw=1, label=f"t_crit = {tc.tau_crit:.4f} s")
    lo1 = np.nanmin(re[:, 0])
    ax9.set_ylim(max(3 * lo1 - 0.5, -20), np.nanmax(re) + 0.5)
    ax9.set(xlabel="network delay t_d [s]", ylabel="Re s [1/s]",
            title="Fig. 9: real parts of the 4 rightmost roots, by rank")
    ax9.legend(fontsize=8)

    ax12.fill_between(t, lo, hi, color="C0", alpha=0.25, label=f"5-95 % of {runs} runs")
    ax12.plot(t, med, color="C0", label="median")
    ax12.plot(t, traces[0].y, color="C1", lw=0.8, label="seed 1")
    ax12.plot(t, traces[0].r, color="k", lw=0.8, ls=":", label="set-point")
    ax12.set(xlabel="t [s]", ylabel="speed", title="Fig. 12: RTT 0.370-0.636 s, ASP with DFR (Monte Carlo)")
    ax12.legend(fontsize=8, loc="lower right")
    fig.savefig(a.out, dpi=110)

    # What the picture shows, checked: the rank-1 line crosses zero at t_crit, and the band holds the median.
    if tc.tau_crit is not None:
        i = int(np.searchsorted(taus, tc.tau_crit))
        assert 0 < i < len(taus) and re[i - 1, 0] <= 1e-6 and re[i, 0] >= -1e-6, "rank 1 does not cross at t_crit"
    assert np.all(lo <= med) and np.all(med <= hi)
    print(f"{a.out}: t_crit = {tc.tau_crit} s; {runs} runs, final median speed {med[-1]:.3f}")


if __name__ == "__main__":
    main()
