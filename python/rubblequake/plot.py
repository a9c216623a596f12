"""Figures of finished runs with matplotlib (docs/python.md).

    import rubblequake
    run = rubblequake.load_run("runs/default")
    rubblequake.plot.zcom(run).figure.savefig("zcom.png")

Each helper draws into `ax` (a new figure when None) and returns it.  Without a display (no
DISPLAY and no MPLBACKEND) matplotlib's Agg backend is used, so that the helpers work in scripts
and tests.
"""
import os

import matplotlib

if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["zcom", "upper_layer"]


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 5))
    return ax


def _runs(run_or_runs):
    """The runs whose series are drawn: an ensemble's members, a list of runs (each expanded),
    or one run."""
    runs = list(run_or_runs) if isinstance(run_or_runs, (list, tuple)) else [run_or_runs]
    out = []
    for r in runs:
        if isinstance(r, (str, os.PathLike)):
            from . import load_run

            r = load_run(r)
        out.extend(r.members if r.members else [r])
    return out


def _label(r):
    return os.path.basename(os.path.normpath(r.path))


def _series(r, name):
    key = "series/" + name
    if key not in r.metrics:
        raise ValueError("run '%s' has no %s in metrics.h5" % (r.path, key))
    return r.metrics["series/time"], r.metrics[key]


def zcom(run_or_runs, ax=None):
    """z-COM of the M boulders over the bed depth against the schedule time shaken: one line per
    run, or per member of an ensemble (metrics.h5: series/time, series/zcom_medium_normalized)."""
    ax = _axes(ax)
    for r in _runs(run_or_runs):
        t, z = _series(r, "zcom_medium_normalized")
        ax.plot(t, z, label=_label(r))
    ax.set_xlabel("schedule time shaken (s)")
    ax.set_ylabel("z-COM(M) / bed depth")
    ax.set_title("Rise of the medium boulders")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def upper_layer(run, ax=None):
    """The boulders in the upper layer against the schedule time shaken (metrics.h5:
    series/medium_upper, and series/large_upper where the bed has L boulders); an ensemble: the M
    count of each member."""
    ax = _axes(ax)
    for r in _runs(run):
        t, m = _series(r, "medium_upper")
        ax.step(t, m, where="post", label="M, " + _label(r))
        total_l = r.result.get("boulders_total", r.result.get("grains", {})).get("L", 0) if isinstance(r.result, dict) else 0
        if total_l:
            t, l_upper = _series(r, "large_upper")
            ax.step(t, l_upper, where="post", label="L, " + _label(r))
    ax.set_xlabel("schedule time shaken (s)")
    ax.set_ylabel("boulders in the upper layer")
    ax.set_title("Boulders in the upper layer")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax
