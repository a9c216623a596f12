"""history(): the arrays equal `rubblequake history --impacts-csv` for the same inputs, the
schedule equals the one `--out` writes, and bad input is a ValueError with the CLI's message."""
import os

import numpy as np
import pytest

import rubblequake

# A shorter history than the default (lifetime 2 Myr instead of 10 Myr): about 12,000 impacts.
PRM = "subsection History\n  set Lifetime = 2e6\nend\n"


def read_impacts_csv(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


@pytest.fixture(scope="module")
def both(work, cli):
    prm = work / "history.prm"
    prm.write_text(PRM)
    csv, h5 = work / "impacts.csv", work / "history-schedule.h5"
    r = cli("history", "--parameters", prm, "--seed", 7, "--impacts-csv", csv, "--out", h5)
    assert r.returncode == 0, r.stderr
    return rubblequake.history(PRM, seed=7), read_impacts_csv(csv), h5


def test_version():
    assert rubblequake.__version__ == os.environ.get("RQ_VERSION", "0.1.0")


def test_version_is_the_command_lines(cli):
    assert cli("--version").stdout.split() == ["rubblequake", rubblequake.__version__]


def test_history_equals_the_impacts_csv(both):
    h, c, _ = both
    assert len(h) == len(c["index"]) > 1000
    assert h.site.shape == (len(h), 3)
    # the CSV prints 10 significant digits (%.10g)
    close = dict(rtol=1e-9, atol=0)
    np.testing.assert_allclose(h.time, c["time_s"], **close)
    for k, axis in enumerate("xyz"):
        np.testing.assert_allclose(h.site[:, k], c["site_%s_m" % axis], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(h.diameter, c["diameter_m"], **close)
    np.testing.assert_array_equal(h.bin, c["bin"].astype(int))
    np.testing.assert_allclose(h.gamma, c["gamma"], **close)
    np.testing.assert_allclose(h.distance, c["distance_m"], **close)
    np.testing.assert_allclose(h.peak_eps, c["peak_eps"], **close)
    np.testing.assert_allclose(h.duration, c["duration_s"], **close)
    np.testing.assert_allclose(h.energy_dissipated, c["energy_dissipated_J_per_kg"], **close)
    assert np.all(np.diff(h.time) >= 0)
    assert set(np.unique(h.bin)) == {1, 2}


def test_the_seed_changes_the_history(both):
    h, _, _ = both
    other = rubblequake.history(PRM, seed=8)
    assert len(other) != len(h) or not np.array_equal(other.time, h.time)


def test_parameters_as_a_path_equal_the_text(both, work):
    h, _, _ = both
    again = rubblequake.history(work / "history.prm", seed=7)
    np.testing.assert_array_equal(again.time, h.time)
    np.testing.assert_array_equal(again.site, h.site)


def test_schedule_of_the_history_equals_the_written_one(both):
    h, _, h5 = both
    s = rubblequake.read_schedule(h5)  # the C++ reader on `history --out`
    assert h.schedule.kind == s.kind == "all"  # the default: every impact its own event
    assert h.schedule.gravity == s.gravity
    assert len(h.schedule) == len(s) > 10
    for k in ("start", "duration", "frequency", "amplitude", "gamma", "energy", "bin", "impact_index", "background"):
        np.testing.assert_array_equal(getattr(h.schedule, k), getattr(s, k), err_msg=k)
    assert h.schedule.envelopes.keys() == s.envelopes.keys()
    i = next(iter(s.envelopes))
    np.testing.assert_array_equal(h.schedule.envelopes[i], s.envelopes[i])
    # the events are the history's impacts (both bins), Gamma at the schedule's gravity
    ev = h.schedule.impact_index >= 0
    np.testing.assert_array_equal(h.bin[h.schedule.impact_index[ev]], h.schedule.bin[ev])
    assert h.schedule.attributes["seed"] == "7"


def test_bad_input_is_a_value_error_with_the_command_lines_message(cli, work):
    bad = "subsection History\n  set Histories = 0\nend\n"
    prm = work / "bad.prm"
    prm.write_text(bad)
    r = cli("history", "--parameters", prm)
    assert r.returncode == 2
    message = r.stderr.strip().splitlines()[-1]
    assert message.startswith("rubblequake: error: ")
    with pytest.raises(ValueError) as e:
        rubblequake.history(prm)
    assert str(e.value) == message[len("rubblequake: error: "):]
    with pytest.raises(ValueError, match="History/Histories: got 0"):
        rubblequake.history(bad)  # the text (read from a temporary file)
    with pytest.raises(ValueError, match="seed"):
        rubblequake.history(PRM, seed=-1)
    with pytest.raises(ValueError, match="cannot read"):
        rubblequake.history(str(work / "no-such-file.prm"))
