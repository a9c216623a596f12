"""The closed-form cuboid signal and the transfer-table signal against independent checks."""
import json

import h5py
import numpy as np
import pytest

import rubblequake


def test_cuboid_signal_equals_the_command_line(cli):
    times = [0.1, 1.0, 10.0, 300.0]
    r = cli("signal", "--receiver", "X3", "--source", "100,20,209", "--times", ",".join(map(str, times)), "--json")
    assert r.returncode == 0, r.stderr
    expected = json.loads(r.stdout)["values"]
    eps = rubblequake.cuboid_signal([100.0, 20.0, 209.0], times, receiver="X3")
    assert eps.shape == (4,)
    np.testing.assert_allclose(eps, expected, rtol=1e-15, atol=0)


def test_cuboid_signal_is_reciprocal_and_equilibrates_to_the_damped_mean():
    a, b = np.array([100.0, 20.0, 209.0]), np.array([400.0, 294.0, 50.0])
    t = np.logspace(-1, 5, 40)
    ab = rubblequake.cuboid_signal(np.array([a]), t, receiver=b)
    ba = rubblequake.cuboid_signal(np.array([b]), t, receiver=a)
    assert ab.shape == (1, 40)
    np.testing.assert_allclose(ab, ba, rtol=1e-10, atol=1e-300)  # the Neumann Green's function is symmetric
    # long after the impact eps is its volume mean exp(-2 pi f t / Q) (eq. 2.4 is mean-normalised)
    f, q = 0.0197, 1500.0
    np.testing.assert_allclose(ab[0, -1], np.exp(-2 * np.pi * f * 1e5 / q), rtol=1e-9)
    # no damping: the mean is 1
    late = rubblequake.cuboid_signal(a, [2e5], receiver=b, quality=np.inf)
    np.testing.assert_allclose(late, [1.0], rtol=1e-9)


def test_cuboid_signal_rows_are_sources():
    sources = np.array([[300.0, 294.0, 104.5], [317.5, 294.0, 104.5], [500.0, 10.0, 10.0]])
    t = [1.0, 50.0, 500.0]
    all_at_once = rubblequake.cuboid_signal(sources, t, source_width=5.0)
    for i, s in enumerate(sources):
        np.testing.assert_array_equal(all_at_once[i], rubblequake.cuboid_signal(s, t, source_width=5.0))
    # a nearer source peaks earlier and higher at the receiver
    assert all_at_once[1, 0] > all_at_once[2, 0]


def test_patch_signal_peaks_at_the_historys_peak():
    h = rubblequake.history("subsection History\n  set Lifetime = 2e5\nend\n", seed=3)
    idx = np.argsort(h.distance)[[0, len(h) // 2, -1]]
    t = np.logspace(-6, 5, 20000)  # the nearest impact peaks within milliseconds
    eps = rubblequake.signal(h.site[idx], t)  # the loading model of the same parameters: the cuboid
    assert eps.shape == (3, t.size)
    np.testing.assert_allclose(eps.max(axis=1), h.peak_eps[idx], rtol=2e-3)


def test_signal_errors():
    with pytest.raises(ValueError, match="sources"):
        rubblequake.cuboid_signal([1000.0, 0.0, 0.0], [1.0])  # outside the cuboid
    with pytest.raises(ValueError, match="times"):
        rubblequake.cuboid_signal([100.0, 20.0, 209.0], [-1.0])
    with pytest.raises(ValueError, match="impact site"):
        rubblequake.signal([0.0, 0.0, 0.0], [1.0])  # the body's centre is not on its surface


@pytest.fixture(scope="module")
def table(work):
    """A synthetic transfer table in the documented layout (diffusion/transfer_table.h): the
    square [0, 2] x [0, 2] at z = 0 in two triangles, eps(x, t) = (1 + x + 2 y) p(t) with the
    cubic p = 1 + t + t^2 / 4 - t^3 / 50, which the linear-in-space, cubic-Hermite-in-time
    interpolation reproduces exactly."""
    sites = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]])
    times = np.array([0.0, 1.0, 3.0, 7.0])
    p = lambda t: 1 + t + t**2 / 4 - t**3 / 50  # noqa: E731
    dp = lambda t: 1 + t / 2 - 3 * t**2 / 50  # noqa: E731
    lin = 1 + sites[:, 0] + 2 * sites[:, 1]
    path = work / "table.h5"
    with h5py.File(path, "w") as f:
        f["patch"] = [1.0, 1.0, 0.0]
        for k, v in {"source_width": 1.0, "diffusivity": 2000.0, "damping_rate": 1e-4, "volume": 8.0,
                     "n_dofs": 4.0}.items():
            f[k] = v
        f["sites"] = sites
        f["triangles"] = np.array([[0, 1, 2], [0, 2, 3]], dtype=float)
        f["times"] = times
        f["values"] = np.outer(lin, p(times))
        f["rates"] = np.outer(lin, dp(times))
    return path, p


def test_table_signal_interpolates_the_table(table):
    path, p = table
    q = np.array([[0.5, 0.25, 0.0], [1.5, 1.0, 0.0], [0.3, 1.9, 0.0]])
    t = np.array([0.0, 0.5, 2.2, 6.9])
    eps = rubblequake.table_signal(path, q, t)
    expected = np.outer(1 + q[:, 0] + 2 * q[:, 1], p(t))
    np.testing.assert_allclose(eps, expected, rtol=1e-12)
    with pytest.raises(ValueError, match="impact site"):
        rubblequake.table_signal(path, [1.0, 1.0, 5.0], [1.0])  # far off the table's surface
