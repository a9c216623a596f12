#!/usr/bin/env python3
"""The README's main job from Python: reads the finished run (runs/default, what
`bash scripts/bootstrap.sh run` writes) and draws z-COM(M)/depth and the boulders in the upper
layer against the time shaken into one PNG.

    python3 examples/plot_main_job.py [RUN_DIR [OUT.png]]     # defaults: runs/default, runs/default-python.png

Needs the Python package on the path (docs/python.md: PYTHONPATH after `cmake --install`, or
PYTHONPATH=python:build/python in the source tree).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rubblequake  # noqa: E402
import rubblequake.plot  # noqa: E402


def main(argv):
    run_dir = argv[1] if len(argv) > 1 else "runs/default"
    out = argv[2] if len(argv) > 2 else run_dir.rstrip("/") + "-python.png"
    run = rubblequake.load_run(run_dir)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8), sharex=True)
    rubblequake.plot.zcom(run, ax=top)
    rubblequake.plot.upper_layer(run, ax=bottom)
    r = run.result
    fig.suptitle("%s: %s grains, %s" % (run_dir, sum(r["grains"].values()), r["stop_reason"]))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote %s (z-COM(M)/depth %.4g -> %.4g)" % (out, r["zcom_medium_initial"], r["zcom_medium_final"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
