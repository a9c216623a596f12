"""run() and load_run() on the small run of the C++ pipeline tests, made once per session."""
import json
import os
import shutil

import numpy as np
import pytest

import rubblequake


def test_run_returns_the_finished_run(small_run, work):
    assert os.path.isdir(small_run.path) and not os.path.exists(small_run.path + ".partial")
    with open(os.path.join(small_run.path, "result.json")) as f:
        assert small_run.result == json.load(f)
    assert small_run.result["preset"] == "ci"
    assert small_run.result["grains"] == {"S": 150, "M": 2, "L": 0}
    assert small_run.result["stop_reason"] == "budget time"
    assert small_run.members == []


def test_metrics_are_the_metrics_h5_and_csv(small_run):
    m = small_run.metrics
    with open(os.path.join(small_run.path, "metrics.csv")) as f:
        lines = [line for line in f if not line.startswith("#")]
    names = lines[0].strip().split(",")
    rows = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    csv = {n: rows[:, i] for i, n in enumerate(names)}
    for name in ("time", "medium_upper", "zcom_medium_normalized", "depth"):
        key = "series/" + name
        assert isinstance(m[key], np.ndarray)
        csv_name = {"time": "time_s", "depth": "depth_m"}.get(name, name)
        np.testing.assert_allclose(m[key], csv[csv_name], rtol=1e-9)
    assert m["series/zcom_medium_normalized"][0] == pytest.approx(small_run.result["zcom_medium_initial"], rel=1e-12)
    assert m["series/zcom_medium_normalized"][-1] == pytest.approx(small_run.result["zcom_medium_final"], rel=1e-12)
    assert float(m["bed_depth"]) == pytest.approx(small_run.result["bed_depth_m"], rel=1e-12)
    assert small_run.metrics_units["series/time"] == "s"


def test_schedule_and_parameters(small_run):
    s = small_run.schedule
    assert s.kind == small_run.result["schedule_kind"] == "see"
    assert len(s) == small_run.result["schedule_events"]
    c = rubblequake.read_schedule(os.path.join(small_run.path, "schedule.h5"))  # the C++ reader
    for k in ("start", "duration", "frequency", "amplitude", "gamma", "energy", "bin", "impact_index", "background"):
        np.testing.assert_array_equal(getattr(s, k), getattr(c, k), err_msg=k)
    assert s.gravity == c.gravity
    assert s.attributes == c.attributes
    assert sorted(s.envelopes) == sorted(c.envelopes)
    p = small_run.parameters
    assert p["Body"]["Axes"] == [535, 294, 209]
    assert p["Regolith bin"]["Bed"]["Fines S count"] == 150
    assert p["Regolith bin"]["Shaking"]["Budget time"] == 2
    assert p["History"]["Patch"] == "X2"


def test_taps_as_arrays(small_run, work):
    assert small_run.taps == {}  # 2 s of shaking play no event: no taps
    # a copy of the run whose result.json records two taps in the bin's format (docs/dem.md)
    d = work / "with-taps"
    shutil.copytree(small_run.path, d, ignore=shutil.ignore_patterns("*.dump", "bed*", "*.restart"))
    result = dict(small_run.result)
    result["taps"] = [
        {"event": 3, "gamma": 3.0, "time_s": 10.5, "at_rest": True, "settle_limit_s": 400.0, "up_speed_m_per_s": 0.01,
         "zcom_medium": 0.44, "depth_m": 1.0, "upper_layer": {"M": 0, "L": 0}, "escaped": {"S": 0, "M": 0, "L": 0}},
        {"event": 4, "gamma": 3.5, "time_s": 30.0, "at_rest": False, "settle_limit_s": 500.0, "up_speed_m_per_s": 0.02,
         "zcom_medium": 0.67, "depth_m": 1.1, "upper_layer": {"M": 1, "L": 0}, "escaped": {"S": 2, "M": 0, "L": 0}}]
    (d / "result.json").write_text(json.dumps(result))
    taps = rubblequake.load_run(d).taps
    np.testing.assert_array_equal(taps["event"], [3, 4])
    np.testing.assert_array_equal(taps["zcom_medium"], [0.44, 0.67])
    np.testing.assert_array_equal(taps["at_rest"], [True, False])
    np.testing.assert_array_equal(taps["upper_layer_M"], [0, 1])
    np.testing.assert_array_equal(taps["escaped_S"], [2 * 0, 2])
    del result["taps"]
    (d / "result.json").write_text(json.dumps(result))
    assert rubblequake.load_run(d).taps is None


def test_load_run_of_a_missing_directory_names_it(work):
    missing = work / "no-such-run"
    with pytest.raises(FileNotFoundError, match="no-such-run"):
        rubblequake.load_run(missing)
    empty = work / "empty-run"
    empty.mkdir()
    with pytest.raises(FileNotFoundError, match=r"result\.json.*empty-run"):
        rubblequake.load_run(empty)


def test_run_bad_input_is_a_value_error_and_leaves_nothing(work):
    with pytest.raises(ValueError, match="preset"):
        rubblequake.run(None, work / "bad", preset="huge", cache=work / "cache")
    assert not os.path.exists(work / "bad") and not os.path.exists(work / "bad.partial")


def test_ensemble_members(ensemble_run):
    assert len(ensemble_run.members) == 2
    assert ensemble_run.metrics == {}
    for k, m in enumerate(ensemble_run.members):
        assert m.result["member"] == k
        assert m.result["history"] == k
        assert len(m.metrics["series/time"]) >= 2
        assert len(m.schedule) == m.result["schedule_events"]
    assert ensemble_run.members[0].result["history_seed"] != ensemble_run.members[1].result["history_seed"]
