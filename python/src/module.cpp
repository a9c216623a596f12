// _rubblequake — the pybind11 bindings of the Python package `rubblequake` (docs/python.md).
// Each binding converts its numpy inputs into rubblequake's value types, releases the GIL for the
// C++ work and returns numpy arrays (in dicts: python/rubblequake/__init__.py wraps them into
// objects).  Errors: rubblequake::InputError becomes ValueError and RunError RuntimeError, both
// with the one-line message the command line prints after "rubblequake: error: ".
//
// Only public rubblequake headers are used; the parameters are read through
// rubblequake::pipeline's registry exactly as `rubblequake history` and `rubblequake run` read them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/schedule.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_patch_signal.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/diffusion/transfer_table.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/pipeline/loading.h"
#include "rubblequake/pipeline/pipeline.h"
#include "rubblequake/pipeline/run_parameters.h"

#ifndef RQ_VERSION
#define RQ_VERSION "unknown"
#endif

namespace py = pybind11;
using namespace rubblequake;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An (N x 3) array (or one point of 3) as points.
std::vector<Vec3> points_of(const Array& a, const std::string& name) {
  const auto r = a.unchecked();
  std::vector<Vec3> out;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    out.push_back({r.data(0)[0], r.data(0)[1], r.data(0)[2]});
    return out;
  }
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(name, "is not an N x 3 array of points", "an array of shape (N, 3), m");
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back({d[3 * i], d[3 * i + 1], d[3 * i + 2]});
  return out;
}

std::vector<double> values_of(const Array& a, const std::string& name) {
  if (a.ndim() > 1) throw InputError(name, "is not a 1-D array", "a number or a 1-D array");
  const double* d = a.data();
  return std::vector<double>(d, d + a.size());
}

std::vector<double> times_of(const Array& a) {
  std::vector<double> t = values_of(a, "times");
  for (double v : t)
    if (!(v >= 0.0) || std::isinf(v)) throw InputError("times", "got " + format_number(v), ">= 0 s, finite");
  return t;
}

py::array_t<double> array_1d(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
template <class T>
py::array_t<T> array_1d_of(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
py::array_t<double> array_2d(const std::vector<double>& flat, std::size_t rows, std::size_t cols) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
  std::copy(flat.begin(), flat.end(), a.mutable_data());
  return a;
}
py::array_t<double> points_array(const std::vector<Vec3>& p) {
  std::vector<double> flat;
  flat.reserve(3 * p.size());
  for (const Vec3& x : p) flat.insert(flat.end(), {x[0], x[1], x[2]});
  return array_2d(flat, p.size(), 3);
}

/// A shaking schedule as a dict of arrays (one entry per event) and its attributes.
py::dict schedule_dict(const ShakingSchedule& s) {
  std::vector<double> start, duration, frequency, amplitude, gamma, energy;
  std::vector<std::int64_t> bin, index;
  std::vector<bool> background;
  py::dict envelopes;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ShakingEvent& e = s.events[i];
    start.push_back(e.start), duration.push_back(e.duration), frequency.push_back(e.frequency);
    amplitude.push_back(e.amplitude), gamma.push_back(e.gamma), energy.push_back(e.energy);
    bin.push_back(e.bin), index.push_back(e.impact_index), background.push_back(e.background);
    if (!e.envelope.empty()) {
      std::vector<double> flat;
      for (const auto& [t, v] : e.envelope) flat.insert(flat.end(), {t, v});
      envelopes[py::int_(i)] = array_2d(flat, e.envelope.size(), 2);
    }
  }
  py::array_t<bool> bg(static_cast<py::ssize_t>(background.size()));
  for (std::size_t i = 0; i < background.size(); ++i) bg.mutable_data()[i] = background[i];
  py::dict d;
  d["kind"] = s.kind;
  d["gravity"] = s.gravity;
  d["attributes"] = s.attributes;
  d["start"] = array_1d(start);
  d["duration"] = array_1d(duration);
  d["frequency"] = array_1d(frequency);
  d["amplitude"] = array_1d(amplitude);
  d["gamma"] = array_1d(gamma);
  d["energy"] = array_1d(energy);
  d["bin"] = array_1d_of(bin);
  d["impact_index"] = array_1d_of(index);
  d["background"] = bg;
  d["envelopes"] = envelopes;
  return d;
}

/// The history stage's configuration from a .prm file ("" = the built-in defaults), as
/// `rubblequake history --parameters FILE` builds it.
/// `patch` and `loading` ("" = the file's) as --patch and --loading set them.
history::HistoryConfig history_config_of(const std::string& parameters_file, const std::string& patch,
                                         const std::string& loading) {
  const pipeline::RunParameters p = pipeline::read_parameters(parameters_file);
  history::HistoryConfig c = pipeline::history_config(p);
  if (!patch.empty()) c.patch = patch;
  if (!loading.empty()) c.loading = loading;
  if (c.loading == "cuboid") c.loading = "cuboid:" + diffusion::to_string(p.cuboid_choice);
  return c;
}

py::dict run_history_binding(const std::string& parameters_file, std::int64_t seed, const std::string& patch,
                             const std::string& loading) {
  if (seed < 0) throw InputError("seed", "got " + std::to_string(seed), "an integer >= 0");
  history::HistoryResult r;
  history::HistoryConfig c;
  {
    py::gil_scoped_release release;
    c = history_config_of(parameters_file, patch, loading);
    c.seed = static_cast<std::uint64_t>(seed);
    r = history::run_history(c);
  }
  const std::size_t n = r.impacts.size();
  std::vector<double> time(n), diameter(n), site(3 * n);
  std::vector<std::int64_t> bin(n);
  std::vector<double> chord(n), surface_distance(n), peak_eps(n), peak_time(n), gamma(n), amplitude(n),
      fall_off(n), duration(n), integral(n), e_lit(n), e_dis(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& im = r.impacts[i];
    const auto& l = r.loads[i];
    time[i] = im.time, diameter[i] = im.diameter, bin[i] = im.bin;
    for (int k = 0; k < 3; ++k) site[3 * i + k] = im.site[k];
    chord[i] = l.chord, surface_distance[i] = l.surface_distance, peak_eps[i] = l.peak_eps;
    peak_time[i] = l.peak_time, gamma[i] = l.gamma, amplitude[i] = l.amplitude, fall_off[i] = l.fall_off_time;
    duration[i] = l.duration, integral[i] = l.integral, e_lit[i] = l.energy_literal, e_dis[i] = l.energy_dissipated;
  }
  py::dict d;
  d["time"] = array_1d(time);
  d["site"] = array_2d(site, n, 3);
  d["diameter"] = array_1d(diameter);
  d["bin"] = array_1d_of(bin);
  d["distance"] = array_1d(chord);
  d["surface_distance"] = array_1d(surface_distance);
  d["peak_eps"] = array_1d(peak_eps);
  d["peak_time"] = array_1d(peak_time);
  d["gamma"] = array_1d(gamma);
  d["amplitude"] = array_1d(amplitude);
  d["fall_off_time"] = array_1d(fall_off);
  d["duration"] = array_1d(duration);
  d["integral"] = array_1d(integral);
  d["energy_literal"] = array_1d(e_lit);
  d["energy_dissipated"] = array_1d(e_dis);
  d["gamma1"] = r.gamma1;
  d["gamma2"] = r.gamma2;
  d["gamma3"] = r.gamma3;
  d["gamma3_bin2"] = r.gamma3_bin2;
  d["gamma_eq"] = r.gamma_eq;
  d["d_min"] = r.bins.d_min;
  d["d_cut"] = r.bins.d_cut;
  d["d_max"] = r.bins.d_max;
  d["expected_impacts"] = py::make_tuple(r.populations.expected[0], r.populations.expected[1]);
  d["normalisation_factor"] = r.normalisation_factor;
  d["patch"] = array_1d({r.patch[0], r.patch[1], r.patch[2]});
  d["loading"] = r.loading_model;
  d["seed"] = static_cast<std::int64_t>(c.seed);
  d["no_impacts"] = r.no_impacts;
  if (!r.no_impacts) d["schedule"] = schedule_dict(r.schedule);
  return d;
}

/// eps(t) in the closed-form cuboid (eq. 2.4), cuboid frame [0,L]x[0,W]x[0,H]: one row per source.
py::array_t<double> cuboid_signal_binding(const Array& sources, const py::object& receiver_obj, const Array& times_a,
                                          const Array& dims_a, double diffusivity, double frequency, double quality,
                                          double source_width) {
  const std::vector<double> dims = values_of(dims_a, "dims");
  if (dims.size() != 3) throw InputError("dims", "needs three lengths", "L,W,H > 0 in m");
  diffusion::Cuboid box{dims[0], dims[1], dims[2]};
  box.validate();
  Vec3 receiver;
  if (py::isinstance<py::str>(receiver_obj)) {
    receiver = diffusion::parse_point("receiver", receiver_obj.cast<std::string>(), box);
  } else {
    const auto r = points_of(receiver_obj.cast<Array>(), "receiver");
    if (r.size() != 1) throw InputError("receiver", "is not one point", "x,y,z in m, or X1 | X2 | X3");
    receiver = r[0];
  }
  box.require_inside("receiver", receiver);
  const std::vector<Vec3> src = points_of(sources, "sources");
  for (const Vec3& s : src) box.require_inside("sources", s);
  const std::vector<double> t = times_of(times_a);
  diffusion::DiffusionParameters p;
  p.diffusivity = diffusivity;
  p.frequency = frequency;
  p.quality = quality;
  p.source_width = source_width;
  p.validate();
  std::vector<double> out(src.size() * t.size());
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (p.source_width == 0.0 && distance(src[i], receiver) == 0.0)
        throw InputError("receiver", "equals a source with source_width 0 (infinite energy density)",
                         "a receiver distinct from the sources, or source_width > 0 m");
      const diffusion::CuboidSignal s(box, p, src[i], receiver);
      for (std::size_t k = 0; k < t.size(); ++k) out[i * t.size() + k] = s(t[k]);
    }
  }
  return array_2d(out, src.size(), t.size());
}

/// eps(t) at the patch through the loading model of a parameter file (body frame).
py::array_t<double> patch_signal_binding(const Array& sites_a, const Array& times_a, const std::string& parameters_file,
                                         const std::string& patch, const std::string& loading) {
  const std::vector<Vec3> sites = points_of(sites_a, "sites");
  const std::vector<double> t = times_of(times_a);
  std::vector<double> out(sites.size() * t.size());
  {
    py::gil_scoped_release release;
    const history::HistoryConfig c = history_config_of(parameters_file, patch, loading);
    const auto model = history::make_loading(c);
    for (std::size_t i = 0; i < sites.size(); ++i) {
      const auto s = model->at(sites[i]);
      for (std::size_t k = 0; k < t.size(); ++k) out[i * t.size() + k] = s->epsilon(t[k]);
    }
  }
  return array_2d(out, sites.size(), t.size());
}

/// eps(t) at the patch of a transfer table (HDF5, save_transfer_table) for impacts at `sites`.
py::array_t<double> table_signal_binding(const std::string& table_file, const Array& sites_a, const Array& times_a) {
  const std::vector<Vec3> sites = points_of(sites_a, "sites");
  const std::vector<double> t = times_of(times_a);
  std::vector<double> out(sites.size() * t.size());
  {
    py::gil_scoped_release release;
    const diffusion::TransferTable table = diffusion::load_transfer_table(table_file);
    for (std::size_t i = 0; i < sites.size(); ++i) {
      const auto at = table.locate(sites[i]);
      for (std::size_t k = 0; k < t.size(); ++k) out[i * t.size() + k] = table.epsilon_at(at, t[k]);
    }
  }
  return array_2d(out, sites.size(), t.size());
}

/// The homogeneous ellipsoid's attraction (and the spin's centrifugal part) at any points.
py::dict gravity_binding(const Array& points_a, const Array& axes_a, double density, double spin_period,
                         unsigned threads) {
  const std::vector<Vec3> pts = points_of(points_a, "points");
  const std::vector<double> axes = values_of(axes_a, "axes");
  if (axes.size() != 3) throw InputError("axes", "needs three lengths", "full axes a,b,c > 0 in m");
  for (double a : axes) require_positive("axes", a, "m");
  require_positive("density", density, "kg/m^3");
  if (!(spin_period > 0)) throw InputError("spin_period", "got " + format_number(spin_period), "> 0 s, or inf (no spin)");
  if (threads < 1) threads = 1;
  std::vector<gravity::FieldSample> f;
  std::vector<Vec3> gc(pts.size());
  {
    py::gil_scoped_release release;
    const auto field = gravity::make_ellipsoid_field({axes[0] / 2, axes[1] / 2, axes[2] / 2}, density);
    f = field->field(pts, threads);
    for (std::size_t i = 0; i < pts.size(); ++i)
      gc[i] = std::isinf(spin_period) ? Vec3{0, 0, 0} : gravity::centrifugal_acceleration(pts[i], spin_period);
  }
  std::vector<Vec3> g(pts.size()), ge(pts.size());
  std::vector<double> u(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    g[i] = f[i].acceleration;
    u[i] = f[i].potential;
    for (int k = 0; k < 3; ++k) ge[i][k] = g[i][k] + gc[i][k];
  }
  py::dict d;
  d["g"] = points_array(g);
  d["potential"] = array_1d(u);
  d["g_centrifugal"] = points_array(gc);
  d["g_effective"] = points_array(ge);
  return d;
}

py::dict run_binding(const std::string& parameters_file, const std::string& out, const std::string& preset,
                     const std::string& cache, bool resume, bool bed_cache, bool figures) {
  pipeline::RunOptions o;
  o.parameters_file = parameters_file;
  o.out = out;
  o.preset = preset;
  o.cache = cache;
  o.resume = resume;
  o.bed_cache = bed_cache;
  o.figures = figures;
  pipeline::RunOutcome r;
  {
    py::gil_scoped_release release;
    r = pipeline::run(o);
  }
  py::dict d;
  d["output"] = r.output;
  d["result_json"] = r.result_json;
  d["line"] = r.line;
  return d;
}

}  // namespace

PYBIND11_MODULE(_rubblequake, m) {
  m.doc() = "rubblequake's C++ library (rubblequake::history, diffusion, gravity, pipeline); see docs/python.md";
  m.attr("__version__") = RQ_VERSION;
  // The loading models of other libraries, as the command line registers them.
  diffusion::fem::register_fem_patch_signal();
  pipeline::register_fem_table_patch_signal();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const RunError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def("history", &run_history_binding, py::arg("parameters_file"), py::arg("seed"), py::arg("patch") = "",
        py::arg("loading") = "",
        "The collision history of a .prm file ('' = defaults) with this seed: impacts, loads, Gamma_eq, schedule.");
  m.def("read_schedule", [](const std::string& path) {
    ShakingSchedule s;
    {
      py::gil_scoped_release release;
      s = read_schedule(path);
    }
    return schedule_dict(s);
  }, py::arg("path"), "A shaking schedule file (.h5 or .csv) as a dict of arrays.");
  m.def("cuboid_signal", &cuboid_signal_binding, py::arg("sources"), py::arg("receiver"), py::arg("times"),
        py::arg("dims"), py::arg("diffusivity") = diffusion::DiffusionParameters{}.diffusivity,
        py::arg("frequency") = diffusion::DiffusionParameters{}.frequency,
        py::arg("quality") = diffusion::DiffusionParameters{}.quality, py::arg("source_width") = 0.0,
        "eps(t) of eq. 2.4 in the cuboid frame: array (sources, times).");
  m.def("patch_signal", &patch_signal_binding, py::arg("sites"), py::arg("times"), py::arg("parameters_file"),
        py::arg("patch") = "", py::arg("loading") = "",
        "eps(t) at the patch through the loading model (body frame): array (sites, times).");
  m.def("table_signal", &table_signal_binding, py::arg("table_file"), py::arg("sites"), py::arg("times"),
        "eps(t) at the patch of a transfer table for impacts at sites: array (sites, times).");
  m.def("gravity", &gravity_binding, py::arg("points"), py::arg("axes"), py::arg("density"),
        py::arg("spin_period") = std::numeric_limits<double>::infinity(), py::arg("threads") = 1,
        "The homogeneous ellipsoid's g, U and the spin's centrifugal part at N x 3 points.");
  m.def("run", &run_binding, py::arg("parameters_file"), py::arg("out"), py::arg("preset"), py::arg("cache"),
        py::arg("resume"), py::arg("bed_cache"), py::arg("figures"), "rubblequake::pipeline::run.");
}
