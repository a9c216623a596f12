// HDF5 saving and loading of the transfer table (through rq_hdf5io; no hdf5.h here).
#include "rubblequake/diffusion/transfer_table.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"

namespace rubblequake::diffusion {

void save_transfer_table(const TransferTable& t, const std::string& path) {
  const std::size_t n = t.sites.size(), m = t.triangles.size(), k = t.times.size();
  if (t.values.size() != n || t.rates.size() != n) throw RunError("transfer table: values/rates do not match the sites");
  std::vector<double> sites, tris, values, rates;
  for (const Vec3& s : t.sites) sites.insert(sites.end(), s.begin(), s.end());
  for (const auto& tr : t.triangles)
    for (std::size_t v : tr) tris.push_back(static_cast<double>(v));
  if (!t.edge_sites.empty() && t.edge_sites.size() != m) throw RunError("transfer table: edge_sites do not match the triangles");
  std::vector<double> edges;
  for (const auto& tr : t.edge_sites)
    for (std::size_t v : tr) edges.push_back(static_cast<double>(v));
  for (std::size_t i = 0; i < n; ++i) {
    if (t.values[i].size() != k || t.rates[i].size() != k) throw RunError("transfer table: a site has the wrong sample count");
    values.insert(values.end(), t.values[i].begin(), t.values[i].end());
    rates.insert(rates.end(), t.rates[i].begin(), t.rates[i].end());
  }
  const std::string tmp = path + ".tmp";
  {
    Hdf5File f(tmp);
    f.attribute("/", "description", "rubblequake reciprocity transfer table: eps at the patch for an impact at each site");
    // The table's numbers as datasets with their units (files written before kept them as root
    // attributes patch_x, ..., n_dofs without units; load_transfer_table reads both).
    f.dataset("/patch", {t.patch[0], t.patch[1], t.patch[2]}, "m", "the patch X, body frame");
    f.scalar("/source_width", t.source_width, "m", "width sigma of the Gaussian source");
    f.scalar("/diffusivity", t.diffusivity, "m^2/s", "seismic diffusivity K_s");
    f.scalar("/damping_rate", t.damping_rate, "1/s", "damping rate 2 pi f / Q");
    f.scalar("/volume", t.volume, "m^3", "volume of the meshed body");
    f.scalar("/n_dofs", static_cast<double>(t.stats.n_dofs), "1", "degrees of freedom of the solve");
    f.dataset("/sites", n, 3, sites, "m", "surface sites (impact points)");
    f.dataset("/triangles", m, 3, tris, "1", "surface triangles, indices into /sites");
    if (!edges.empty())
      f.dataset("/edge_sites", m, 3, edges, "1",
                "quadratic table: the sites of the midpoint nodes of each triangle's edges (t0,t1), (t1,t2), (t2,t0)");
    f.dataset("/times", t.times, "s", "sample times");
    f.dataset("/values", n, k, values, "1", "eps at the patch, mean-normalised, [site][sample]");
    f.dataset("/rates", n, k, rates, "1/s", "d eps / dt, [site][sample]");
    f.close();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw RunError("cannot write transfer table '" + path + "'");
  }
}

TransferTable load_transfer_table(const std::string& path) {
  const Hdf5Reader r(path, "transfer table");
  auto bad = [&](const std::string& what) {
    throw InputError("transfer table", "'" + path + "': " + what, "a file written by save_transfer_table");
  };
  TransferTable t;
  // A number as a scalar dataset, or as the root attribute of the same name in earlier files.
  auto number = [&](const std::string& name) {
    return r.has("/" + name) ? r.scalar("/" + name) : r.attribute_double("/", name);
  };
  if (r.has("/patch")) {
    std::vector<std::size_t> dp;
    const auto x = r.dataset("/patch", dp);
    if (x.size() != 3) bad("/patch is not 3 numbers");
    t.patch = {x[0], x[1], x[2]};
  } else {
    t.patch = {r.attribute_double("/", "patch_x"), r.attribute_double("/", "patch_y"), r.attribute_double("/", "patch_z")};
  }
  t.source_width = number("source_width");
  t.diffusivity = number("diffusivity");
  t.damping_rate = number("damping_rate");
  try {  // absent from files written before it was recorded
    t.volume = number("volume");
  } catch (const InputError&) {
    t.volume = 0.0;
  }
  if (!(t.volume >= 0.0) || !std::isfinite(t.volume)) bad("the volume attribute is not a finite number >= 0");
  t.stats.n_dofs = static_cast<std::size_t>(number("n_dofs"));
  std::vector<std::size_t> ds, dt, dtime, dv, dr;
  const auto sites = r.dataset("/sites", ds), tris = r.dataset("/triangles", dt), times = r.dataset("/times", dtime);
  const auto values = r.dataset("/values", dv), rates = r.dataset("/rates", dr);
  if (ds.size() != 2 || ds[1] != 3) bad("/sites is not n x 3");
  if (dt.size() != 2 || dt[1] != 3) bad("/triangles is not m x 3");
  const std::size_t n = ds[0], k = times.size();
  if (dv.size() != 2 || dv[0] != n || dv[1] != k || dr != dv) bad("/values or /rates do not match /sites and /times");
  for (std::size_t i = 1; i < k; ++i)
    if (!(times[i] > times[i - 1])) bad("/times do not increase");
  for (std::size_t i = 0; i < n; ++i) t.sites.push_back({sites[3 * i], sites[3 * i + 1], sites[3 * i + 2]});
  auto read_triples = [&](const std::vector<double>& flat, std::size_t rows, const std::string& what) {
    std::vector<std::array<std::size_t, 3>> out;
    for (std::size_t i = 0; i < rows; ++i) {
      std::array<std::size_t, 3> tr{};
      for (int c = 0; c < 3; ++c) {
        const double v = flat[3 * i + c];
        if (!(v >= 0 && v < static_cast<double>(n)) || v != std::floor(v)) bad(what + " names a site that does not exist");
        tr[c] = static_cast<std::size_t>(v);
      }
      out.push_back(tr);
    }
    return out;
  };
  t.triangles = read_triples(tris, dt[0], "a triangle");
  if (r.has("/edge_sites")) {  // quadratic table; older and linear tables have none
    std::vector<std::size_t> de;
    const auto edges = r.dataset("/edge_sites", de);
    if (de.size() != 2 || de[1] != 3 || de[0] != dt[0]) bad("/edge_sites is not m x 3 with one row per triangle");
    t.edge_sites = read_triples(edges, de[0], "an edge midpoint");
  }
  t.times = times;
  t.values.assign(n, {});
  t.rates.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    t.values[i].assign(values.begin() + static_cast<long>(i * k), values.begin() + static_cast<long>((i + 1) * k));
    t.rates[i].assign(rates.begin() + static_cast<long>(i * k), rates.begin() + static_cast<long>((i + 1) * k));
  }
  return t;
}

}  // namespace rubblequake::diffusion
