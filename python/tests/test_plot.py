"""The plotting helpers: PNG files of a non-trivial size whose lines are the metrics arrays, and
the example script of the README."""
import os
import subprocess
import sys

import numpy as np

import rubblequake
import rubblequake.plot

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def saved(ax, path):
    ax.figure.savefig(path)
    assert os.path.getsize(path) > 5000
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_zcom_of_one_run(small_run, work):
    ax = rubblequake.plot.zcom(small_run)
    assert len(ax.lines) == 1
    xy = ax.lines[0].get_xydata()
    np.testing.assert_array_equal(xy[:, 0], small_run.metrics["series/time"])
    np.testing.assert_array_equal(xy[:, 1], small_run.metrics["series/zcom_medium_normalized"])
    saved(ax, work / "zcom.png")


def test_zcom_of_an_ensemble_draws_every_member(ensemble_run, small_run, work):
    ax = rubblequake.plot.zcom(ensemble_run)
    assert len(ax.lines) == 2
    for line, m in zip(ax.lines, ensemble_run.members):
        np.testing.assert_array_equal(line.get_ydata(), m.metrics["series/zcom_medium_normalized"])
    saved(ax, work / "zcom-ensemble.png")
    assert len(rubblequake.plot.zcom([small_run, ensemble_run]).lines) == 3


def test_upper_layer(small_run, work):
    ax = rubblequake.plot.upper_layer(small_run)
    assert len(ax.lines) == 1  # no L boulders in this bed
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), small_run.metrics["series/medium_upper"])
    saved(ax, work / "upper.png")


def test_example_script_writes_its_figure(small_run, work):
    out = work / "example.png"
    script = os.path.join(REPO, "examples", "plot_main_job.py")
    r = subprocess.run([sys.executable, script, small_run.path, str(out)], capture_output=True, text=True,
                       env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    assert os.path.getsize(out) > 5000
