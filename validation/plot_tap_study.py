#!/usr/bin/env python3
"""The at-rest outcome of a tap study against the tap: z-COM(M)/depth of every bed after each tap
(0 = the bed before the first), the mean over the beds, and the boulders in the upper layer; one
panel per variant (stiffness scale, time-step factor) of dem_tap_study's tap_study.csv, every row of
panels on one y-scale.  A variant is a stiffness scale, a time-step factor, a cloud step factor and
the quench of held taps (the last two where the file has their columns).  The y-axis says how the
taps were taken: at rest (followed to rest), or held (--landed-hold > 0: at the hold's end; with
the quench, brought to rest there; with --quench-settle, then settled freely to rest).

    python3 validation/plot_tap_study.py WORK/tap_study.csv OUT.png [TITLE]

Needs numpy and matplotlib (Debian's python3-numpy, python3-matplotlib).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path) as f:
        head = f.readline().lstrip("# ").strip()
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit("plot_tap_study: error: '%s' holds no taps" % path)
    return head, rows


def main(argv):
    if len(argv) < 3:
        raise SystemExit(__doc__)
    head, rows = read(argv[1])
    def variant(r):
        return (float(r["stiffness_scale"]), float(r["dt_factor"]), float(r.get("cloud_step") or 1),
                int(r.get("quench") or 0))

    variants = sorted({variant(r) for r in rows}, key=lambda v: (-v[0], -v[1], v[2], v[3]))
    held = "--landed-hold" in head and "--landed-hold 0 " not in head + " "
    settled = "--quench-settle" in head  # the quenched taps then followed freely to rest (Quench settle time)
    # One y-scale per row, so that the variants compare by eye.
    fig, axes = plt.subplots(2, len(variants), figsize=(max(8, 4.6 * len(variants)), 7), sharex=True, sharey="row",
                             squeeze=False)
    for k, v in enumerate(variants):
        s, f, cloud, q = v
        mine = [r for r in rows if variant(r) == v]
        seeds = sorted({int(r["bed_seed"]) for r in mine})
        z_ax, n_ax = axes[0][k], axes[1][k]
        series = []
        for seed in seeds:
            bed = sorted((r for r in mine if int(r["bed_seed"]) == seed), key=lambda r: int(r["tap"]))
            taps = [int(r["tap"]) for r in bed]
            z = [float(r["zcom_medium"]) for r in bed]
            series.append(z)
            (line,) = z_ax.plot(taps, z, "o-", lw=1, ms=3, alpha=0.6, label="bed %d" % seed)
            c = line.get_color()
            n_ax.plot(taps, [int(r["medium_upper"]) for r in bed], "s-", color=c, lw=1, ms=3, alpha=0.6)
            n_ax.plot(taps, [int(r["large_upper"]) for r in bed], "^--", color=c, lw=1, ms=4, alpha=0.6)
        n = min(len(z) for z in series)
        mean = np.mean([z[:n] for z in series], axis=0)
        z_ax.plot(range(n), mean, "k-", lw=2.5, label="mean of %d beds" % len(seeds))
        z_ax.set_title("stiffness x %g, dt x %g" % (s, f) + (", cloud step x %g" % cloud if cloud != 1 else "")
                       + ((", quenched, settled" if settled else ", quenched") if q else ""))
        z_ax.set_ylabel("z-COM(M) / depth: " + ("at rest" if not held else
                                                 ("held, quenched, settled to rest" if settled else
                                                  "held, then brought to rest") if q else "held (not at rest)"))
        z_ax.grid(alpha=0.3)
        z_ax.legend(fontsize=7)
        n_ax.set_xlabel("tap (0: before the first)")
        n_ax.set_ylabel("in the upper layer: M (squares), L (triangles)")
        n_ax.grid(alpha=0.3)
        n_ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        n_ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    fig.suptitle(argv[3] if len(argv) > 3 else head, fontsize=9)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    print("wrote %s (%d variants, %d rows)" % (argv[2], len(variants), len(rows)))


if __name__ == "__main__":
    main(sys.argv)
