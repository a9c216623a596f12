#!/usr/bin/env python3
"""The outcome of complete schedules against their loudest played impact: for every member of
each `rubblequake run` directory given (result.json: one run, or an ensemble's members; directories
with the same LABEL are one group), the
change of z-COM(M)/depth from the bed at rest to the end of the schedule against the largest Γ
at the wall among the played events (its taps), one marker style per RUN_DIR=LABEL, filled where the
L boulder ends in the upper layer.

    python3 validation/plot_rise_vs_loudest.py OUT.png RUN_DIR=LABEL [RUN_DIR=LABEL ...]

Needs matplotlib (Debian's python3-matplotlib).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from run_result import read_result  # noqa: E402  (validation/, the script's own directory)


def members(run_dir):
    result = read_result(run_dir, "plot_rise_vs_loudest")
    ms = result.get("members") or [result]
    out = []
    for m in ms:
        taps = m.get("taps") or []
        if not taps:
            continue  # no played event: nothing to place on the Γ axis
        loudest = max(t["gamma"] for t in taps)
        rise = m["zcom_medium_final"] - m["zcom_medium_initial"]
        l_up = m["boulders_in_upper_layer"]["L"] > 0
        out.append((loudest, rise, l_up))
    if not out:
        raise SystemExit("plot_rise_vs_loudest: error: '%s' has no member with a played event" % run_dir)
    return out


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        raise SystemExit(__doc__.strip())
    out_png = argv[1]
    markers = ["o", "s", "^", "D", "v", "P"]
    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    groups = {}  # label -> its points; directories with the same label share a marker
    for arg in argv[2:]:
        run_dir, label = arg.split("=", 1)  # the label may hold "=", a path does not
        groups.setdefault(label, []).extend(members(run_dir))
    for i, (label, pts) in enumerate(groups.items()):
        color = "C%d" % i
        for loudest, rise, l_up in pts:
            ax.scatter(loudest, rise, marker=markers[i % len(markers)], s=46, edgecolors=color,
                       facecolors=color if l_up else "none", linewidths=1.4)
        ax.scatter([], [], marker=markers[i % len(markers)], edgecolors=color, facecolors="none",
                   label="%s (%d)" % (label, len(pts)))
    ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("largest Γ at the wall among the played events")
    ax.set_ylabel("change of z-COM(M) / bed depth over the schedule")
    ax.set_title("Complete schedules: the loudest impact sets the rise (filled: L in the upper layer)",
                 fontsize=9.5)
    ax.legend(fontsize=8.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    print("wrote %s" % out_png)


if __name__ == "__main__":
    main(sys.argv)
