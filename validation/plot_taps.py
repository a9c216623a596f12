#!/usr/bin/env python3
"""The outcome after each tap of one or more finished `shake` or `run` directories (their
result.json's taps): z-COM(M)/depth and the M boulders in the upper layer against the tap
(0 = the bed before the first), one line per directory, labelled LABEL where given as DIR=LABEL.

    python3 validation/plot_taps.py OUT.png DIR[=LABEL] [DIR[=LABEL] ...] [--title TITLE]

Needs numpy and matplotlib (Debian's python3-numpy, python3-matplotlib).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from run_result import read_result  # noqa: E402  (validation/, the script's own directory)


def read(directory):
    result = read_result(directory, "plot_taps")
    taps = result.get("taps")
    if not taps:
        raise SystemExit("plot_taps: error: '%s' records no taps" % directory)
    metrics = os.path.join(directory, "metrics.csv")
    zcom0, m0 = None, None
    with open(metrics) as f:  # the bed before the first event: the first sample of metrics.csv
        rows = [line for line in f if not line.startswith("#")]
    head = rows[0].strip().split(",")
    first = rows[1].strip().split(",")
    zcom0 = float(first[head.index("zcom_medium_normalized")])
    m0 = int(float(first[head.index("medium_upper")]))
    z = [zcom0] + [t["zcom_medium"] for t in taps]
    m = [m0] + [t["upper_layer"]["M"] for t in taps]
    gamma = [t["gamma"] for t in taps]
    return z, m, gamma, result


def main(argv):
    title = None
    if "--title" in argv:
        i = argv.index("--title")
        title = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if len(argv) < 2:
        raise SystemExit(__doc__)
    out, runs = argv[0], argv[1:]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for spec in runs:
        directory, _, label = spec.partition("=")
        z, m, gamma, result = read(directory)
        label = label or "%s (Gamma %.3g)" % (directory, max(gamma))
        taps = range(len(z))
        a.plot(taps, z, "o-", label=label)
        b.plot(taps, m, "s-", label=label)
    a.set_xlabel("tap (0: the bed before the first)")
    a.set_ylabel("z-COM(M) / bed depth, after the tap")
    b.set_xlabel("tap (0: the bed before the first)")
    b.set_ylabel("M boulders in the upper layer")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("plot_taps: wrote %s" % out)


if __name__ == "__main__":
    main(sys.argv[1:])
