"""rubblequake from Python: impact-induced seismic shaking on rubble-pile asteroids.

The C++ library through the compiled module ``_rubblequake`` (pybind11; the calls release the
GIL and take and return numpy arrays), and pure-Python helpers that read a finished run
directory (``load_run``) and plot it (``rubblequake.plot``).  SI units throughout, as on the
command line.  docs/python.md describes every function.

    import rubblequake
    run = rubblequake.load_run("runs/default")
    rubblequake.plot.zcom(run).figure.savefig("zcom.png")
"""
import contextlib
import json
import os
import pkgutil
import re
import tempfile

import numpy as np

# The package may span two folders of sys.path: the pure-Python sources and the folder the
# compiled module was built into (the tests run that way; an installed package has both in one).
__path__ = pkgutil.extend_path(__path__, __name__)

from . import _rubblequake  # noqa: E402

__version__ = _rubblequake.__version__

__all__ = [
    "__version__", "History", "Schedule", "Run", "history", "read_schedule", "cuboid_signal", "signal",
    "table_signal", "gravity", "run", "load_run", "read_parameters", "plot",
]


class _Record:
    """Named arrays and numbers: attributes, and also a mapping (``keys()``, ``r["name"]``)."""

    def __init__(self, fields):
        self.__dict__.update(fields)

    def keys(self):
        return [k for k in self.__dict__ if not k.startswith("_")]

    def __getitem__(self, key):
        return self.__dict__[key]

    def __repr__(self):
        return "%s(%s)" % (type(self).__name__, ", ".join(self.keys()))


class Schedule(_Record):
    """A shaking schedule (docs/schedule-format.md): one array entry per event.

    ``start``, ``duration`` (s), ``frequency`` (Hz), ``amplitude`` (m), ``gamma`` (1), ``energy``
    (J/kg, the schedule's energy reading), ``bin`` (1, 2; 0 = equivalent event), ``impact_index``
    (-1 = equivalent event), ``background`` (bool); ``kind`` ("ee", "see", "li", "manual"),
    ``gravity`` (m/s^2), ``attributes`` (dict of strings) and ``envelopes`` (event index ->
    (n, 2) array of time since the event's start in s and relative amplitude).
    """

    def __len__(self):
        return len(self.start)


class History(_Record):
    """A collision history at a patch (``history()``): history 0 of the ensemble, one array entry
    per impact, sorted by time, the columns of ``rubblequake history --impacts-csv``."""

    def __len__(self):
        return len(self.time)


class Run(_Record):
    """A finished run directory (``load_run``)."""


@contextlib.contextmanager
def _parameters_file(parameters):
    """A .prm path for `parameters`: None (the built-in defaults), a path, or the text itself."""
    if parameters is None:
        yield ""
        return
    if isinstance(parameters, os.PathLike):
        yield os.fspath(parameters)
        return
    if not isinstance(parameters, str):
        raise TypeError("parameters: a .prm path or its text, or None; got %s" % type(parameters).__name__)
    is_text = "\n" in parameters or re.match(r"\s*(subsection|set|#)\s", parameters) is not None
    if not is_text:
        yield parameters  # a path (the library reports one it cannot read: ValueError)
        return
    fd, path = tempfile.mkstemp(prefix="rubblequake-", suffix=".prm")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(parameters)
        yield path
    finally:
        os.remove(path)


def _points(x):
    a = np.ascontiguousarray(np.asarray(x, dtype=float))
    if a.ndim == 1 and a.shape == (3,):
        return a, True
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError("points: an array of shape (N, 3) or (3,), m; got shape %s" % (a.shape,))
    return a, False


def _times(t):
    a = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)))
    if a.ndim != 1:
        raise ValueError("times: a number or a 1-D array, s; got shape %s" % (a.shape,))
    return a


def _schedule(d):
    return Schedule(d)


def history(parameters=None, seed=1, patch=None, loading=None):
    """The collision history of `parameters` (a .prm path, its text, or None for the paper's
    Itokawa case) with this seed (``--seed``: it replaces History/Seed), as ``rubblequake history
    --parameters FILE --seed SEED`` computes it.  `patch` ("X1" | "X2" | "X3" | "x,y,z") and
    `loading` ("cuboid", "cuboid:equal-volume", "table:FILE", "fem-table:...") as ``--patch`` and
    ``--loading``.

    Returns a History: arrays ``time`` (s), ``site`` (N x 3, body frame, m), ``diameter`` (m),
    ``bin`` (1, 2), ``distance`` (chord to the patch, m), ``surface_distance`` (m), ``peak_eps``,
    ``peak_time`` (s), ``gamma``, ``amplitude`` (m), ``fall_off_time`` (s), ``duration`` (s),
    ``integral`` (s), ``energy_literal`` (J s/kg), ``energy_dissipated`` (J/kg); numbers
    ``gamma1``, ``gamma2``, ``gamma3``, ``gamma3_bin2``, ``gamma_eq``, ``d_min``, ``d_cut``,
    ``d_max`` (m), ``expected_impacts``, ``normalisation_factor``, ``patch`` (m), ``loading``,
    ``seed``, ``no_impacts``; and ``schedule``, its shaking schedule (a Schedule; None when the
    limits leave no impactor sizes).
    """
    if isinstance(seed, bool) or int(seed) != seed:
        raise ValueError("seed: got %r (allowed: an integer >= 0)" % (seed,))
    with _parameters_file(parameters) as f:
        d = _rubblequake.history(f, int(seed), patch or "", loading or "")
    d["schedule"] = _schedule(d["schedule"]) if "schedule" in d else None
    return History(d)


def read_schedule(path):
    """A shaking schedule file (.h5 or .csv, docs/schedule-format.md) read by the C++ reader, as a
    Schedule (CSV files carry no envelopes)."""
    return _schedule(_rubblequake.read_schedule(os.fspath(path)))


def cuboid_signal(sources, times, receiver="X2", dims=(535.0, 294.0, 209.0), diffusivity=None,
                  frequency=None, quality=None, source_width=0.0):
    """eps(t), the mean-normalised seismic energy density at `receiver`, of the closed-form
    cuboid (eq. 2.4) for impacts at `sources`, as ``rubblequake signal`` computes it.

    Cuboid frame [0, L] x [0, W] x [0, H] (``dims``, m); `sources` (N x 3, or one point of 3)
    and `receiver` (3 numbers, or "X1" | "X2" | "X3", the centres of the faces x = L, y = W,
    z = H) in m; `times` in s (>= 0); `diffusivity` K in m^2/s, `frequency` f in Hz, `quality` Q
    (inf: no damping), None for the seismic properties' defaults (2000 m^2/s, 0.0197 Hz, 1500);
    `source_width`, the Gaussian source's sigma in m (0: a point source).  Returns an array (N, len(times)), or (len(times),)
    for one source.
    """
    s, one = _points(sources)
    if not isinstance(receiver, str):
        receiver, _ = _points(receiver)
    given = {"diffusivity": diffusivity, "frequency": frequency, "quality": quality}
    kw = {k: float(v) for k, v in given.items() if v is not None}
    out = _rubblequake.cuboid_signal(s, receiver, _times(times), np.asarray(dims, dtype=float),
                                     source_width=float(source_width), **kw)
    return out[0] if one else out


def signal(sites, times, parameters=None, patch=None, loading=None):
    """eps(t) at the patch through the loading model of `parameters` (History/Patch and
    History/Loading, or `patch` and `loading`): "cuboid" (the closed form with the
    ellipsoid-to-cuboid map), "table:FILE" (a transfer table), "fem-table:...".  Body frame
    (centred, principal axes); `sites` are impact sites on the surface (N x 3, or one of 3), m;
    `times` in s.  Returns an array (N, len(times)), or (len(times),) for one site.
    """
    s, one = _points(sites)
    with _parameters_file(parameters) as f:
        out = _rubblequake.patch_signal(s, _times(times), f, patch or "", loading or "")
    return out[0] if one else out


def table_signal(table, sites, times):
    """eps(t) at the patch of a transfer table (an HDF5 file of ``rubblequake transfer-table``)
    for impacts at `sites` (the table's frame, m; each within the table's surface tolerance),
    linear or quadratic on the surface triangles and cubic Hermite in time.  `times` in s within
    the table's samples.  Returns an array (N, len(times)), or (len(times),) for one site."""
    s, one = _points(sites)
    out = _rubblequake.table_signal(os.fspath(table), s, _times(times))
    return out[0] if one else out


def gravity(points, axes=(535.0, 294.0, 209.0), density=1900.0, spin_period=float("inf"), threads=1):
    """The gravity of the homogeneous ellipsoid of full `axes` (m) and `density` (kg/m^3) at any
    points (N x 3, or one of 3; body frame, m; inside or outside), with the centrifugal part of
    a spin of `spin_period` s about z (inf: none; Itokawa 12.132 h = 43675.2 s).

    Returns a record of ``g`` (N x 3, m/s^2, the attraction, grad U), ``potential`` (U, m^2/s^2,
    positive), ``g_centrifugal`` and ``g_effective`` (N x 3, m/s^2); (3,) and scalar entries for
    one point.
    """
    p, one = _points(points)
    d = _rubblequake.gravity(p, np.asarray(axes, dtype=float), float(density), float(spin_period), int(threads))
    if one:
        d = {k: v[0] for k, v in d.items()}
    return _Record(d)


def run(parameters, out, preset="laptop", cache="runs/cache", resume=False, bed_cache=True, figures=True):
    """Runs the whole pipeline (rubblequake::pipeline, as ``rubblequake run``) into `out` and
    returns the finished run (``load_run(out)``).  `parameters`: a .prm path, its text, or None
    (the built-in defaults); `preset` "ci" | "laptop" | "paper"; `cache` the folder of cached
    beds, meshes and tables; `resume` continues out.partial; `bed_cache` False prepares the bed
    afresh; `figures` False draws no PNG.  Bad input: ValueError (nothing written); a run
    failure: RuntimeError (out.partial kept for resume).
    """
    with _parameters_file(parameters) as f:
        r = _rubblequake.run(f, os.fspath(out), preset, os.fspath(cache), bool(resume), bool(bed_cache),
                             bool(figures))
    return load_run(r["output"])


# ---- reading a finished run ---------------------------------------------------------------

def _number(text):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return None


def _value(text):
    """A .prm value: a number, a list of numbers ("535, 294, 209"), or the string."""
    v = _number(text)
    if v is not None:
        return v
    if "," in text:
        items = [_number(x.strip()) for x in text.split(",")]
        if items and all(x is not None for x in items):
            return items
    return text


def read_parameters(path):
    """A parameter file (.prm, deal.II ParameterHandler syntax) as a nested dict: one dict per
    subsection, each entry's value a number, a list of numbers or a string."""
    with open(path) as f:
        text = f.read()
    text = re.sub(r"\\\n", " ", text)  # continuation lines
    root = {}
    stack = [root]
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith("subsection "):
            name = line[len("subsection "):].strip()
            stack.append(stack[-1].setdefault(name, {}))
        elif line == "end":
            if len(stack) == 1:
                raise ValueError("%s:%d: 'end' without a subsection" % (path, lineno))
            stack.pop()
        elif line.startswith("set "):
            key, sep, value = line[len("set "):].partition("=")
            if not sep:
                raise ValueError("%s:%d: 'set' without '='" % (path, lineno))
            stack[-1][key.strip()] = _value(value.strip())
        else:
            raise ValueError("%s:%d: not a .prm line: %r" % (path, lineno, raw))
    return root


def _metrics(path):
    """metrics.h5 as a flat dict of numpy arrays keyed by the dataset's path ("series/time"),
    and their units."""
    import h5py

    data, units = {}, {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                data[name] = np.asarray(obj[()])
                u = obj.attrs.get("units")
                if u is not None:
                    units[name] = u.decode() if isinstance(u, bytes) else str(u)
        f.visititems(visit)
        for k, v in f.attrs.items():
            data.setdefault(k, np.asarray(v.decode() if isinstance(v, bytes) else v))
    return data, units


def _schedule_h5(path):
    """A schedule.h5 (docs/schedule-format.md) read with h5py into a Schedule."""
    import h5py

    def text(v):
        return v.decode() if isinstance(v, bytes) else (v.item() if hasattr(v, "item") else v)

    with h5py.File(path, "r") as f:
        ev = f["events"]
        d = {k: np.asarray(ev[k][()]) for k in ("start", "duration", "frequency", "amplitude", "gamma", "energy")}
        d["bin"] = np.asarray(ev["bin"][()]).astype(np.int64)
        d["impact_index"] = np.asarray(ev["impact_index"][()]).astype(np.int64)
        d["background"] = np.asarray(ev["background"][()]).astype(bool)
        attrs = {k: text(v) for k, v in f.attrs.items()}
        attrs.pop("format", None)
        d["kind"] = str(attrs.pop("kind", "manual"))
        d["gravity"] = float(f["gravity"][()]) if "gravity" in f else float(attrs.get("gravity_m_per_s2", "nan"))
        d["attributes"] = {k: str(v) for k, v in attrs.items()}
        d["envelopes"] = {int(k): np.asarray(v[()]) for k, v in f["envelopes"].items()} if "envelopes" in f else {}
    return Schedule(d)


def _taps(result):
    """result.json's "taps" (one object per played event) as a dict of arrays per key; nested
    objects ("upper_layer": {"M", "L"}) as keys joined with "_" ("upper_layer_M").  None when the
    run records no taps."""
    if "taps" not in result:
        return None
    rows = []
    for tap in result["taps"]:
        flat = {}
        for k, v in tap.items():
            if isinstance(v, dict):
                for kk, vv in v.items():
                    flat["%s_%s" % (k, kk)] = vv
            else:
                flat[k] = v
        rows.append(flat)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    return {k: np.asarray([r.get(k, np.nan) for r in rows]) for k in keys}


def _load_dir(path, result_file):
    result_path = os.path.join(path, result_file)
    if not os.path.isfile(result_path):
        partial = " (an unfinished run is in %s.partial)" % path if os.path.isdir(path + ".partial") else ""
        raise FileNotFoundError("no %s in the run directory '%s'%s" % (result_file, path, partial))
    with open(result_path) as f:
        result = json.load(f)
    metrics, units = ({}, {})
    if os.path.isfile(os.path.join(path, "metrics.h5")):
        metrics, units = _metrics(os.path.join(path, "metrics.h5"))
    schedule = None
    if os.path.isfile(os.path.join(path, "schedule.h5")):
        schedule = _schedule_h5(os.path.join(path, "schedule.h5"))
    elif os.path.isfile(os.path.join(path, "schedule.csv")):
        schedule = read_schedule(os.path.join(path, "schedule.csv"))
    return {"path": path, "result": result, "metrics": metrics, "metrics_units": units, "taps": _taps(result),
            "schedule": schedule}


def load_run(path):
    """Reads the finished run directory `path` (of ``rubblequake run`` or ``run()``).

    Returns a Run: ``path``; ``result`` (result.json as a dict); ``metrics`` (metrics.h5 as a dict
    of numpy arrays keyed by dataset path, e.g. "series/time", "series/zcom_medium_normalized",
    "series/medium_upper", "bed_depth"; empty for an ensemble, whose members hold theirs) and
    ``metrics_units``; ``taps`` (result.json's taps as a dict of arrays, None where the bin records
    none); ``schedule`` (schedule.h5 as a Schedule); ``parameters`` (parameters.prm as a nested
    dict); ``members`` (an ensemble's member-NN/ folders, each a Run with member.json as its
    ``result``; [] for a single run).  FileNotFoundError naming the path if `path` or its
    result.json is missing.
    """
    path = os.fspath(path)
    if not os.path.isdir(path):
        partial = " (an unfinished run is in %s.partial)" % path if os.path.isdir(path + ".partial") else ""
        raise FileNotFoundError("no run directory '%s'%s" % (path, partial))
    d = _load_dir(path, "result.json")
    prm = os.path.join(path, "parameters.prm")
    d["parameters"] = read_parameters(prm) if os.path.isfile(prm) else {}
    members = []
    for name in sorted(os.listdir(path)):
        m = os.path.join(path, name)
        if re.fullmatch(r"member-\d+", name) and os.path.isdir(m):
            md = _load_dir(m, "member.json")
            md["parameters"] = d["parameters"]
            md["members"] = []
            members.append(Run(md))
    d["members"] = members
    return Run(d)


def __getattr__(name):
    # rubblequake.plot is imported on first use (matplotlib is slow to import).
    if name == "plot":
        import importlib

        return importlib.import_module(".plot", __name__)
    raise AttributeError("module 'rubblequake' has no attribute %r" % name)
