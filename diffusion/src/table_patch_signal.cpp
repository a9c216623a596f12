// The "table" loading model: a finite-element reciprocity transfer table read from HDF5
// (patch_signal.h, transfer_table.h).  No deal.II here.
#include <algorithm>
#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/diffusion/transfer_table.h"

namespace rubblequake::diffusion {
namespace {

std::string point_text(const Vec3& p) {
  return "(" + format_number(p[0]) + ", " + format_number(p[1]) + ", " + format_number(p[2]) + ") m";
}

bool same(double a, double b, double rel) { return a == b || std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)); }

class TableImpactSignal final : public ImpactSignal {
 public:
  TableImpactSignal(std::shared_ptr<const TransferTable> t, const TransferTable::SurfacePoint& sp)
      : t_(std::move(t)), sp_(sp) {}
  double epsilon(double t) const override {
    const double end = t_->times.back();
    if (t <= end) return t_->epsilon_at(sp_, t);
    // The last sample, then the equilibrated decay exp(-lambda t).
    const double last = t_->sample_at(sp_, t_->times.size() - 1);
    return last * std::exp(-t_->damping_rate * (t - end));
  }
  double rate(double t) const override {
    if (t <= t_->times.back()) return t_->rate_at(sp_, t);
    return -t_->damping_rate * epsilon(t);
  }
  SignalMetrics metrics(const MetricOptions& o) const override {
    return metrics_from_samples(t_->times, t_->signal_at(sp_), o.fall_off_fraction, t_->damping_rate);
  }

 private:
  std::shared_ptr<const TransferTable> t_;
  TransferTable::SurfacePoint sp_;
};

class TablePatchSignal final : public PatchSignal {
 public:
  TablePatchSignal(const LoadingSpec& spec, TransferTable table)
      : spec_(spec), t_(std::make_shared<const TransferTable>(std::move(table))) {
    spec.body.validate();
    spec.diffusion.validate();
    const std::string file = "'" + spec.table_file + "'";
    const TransferTable& t = *t_;
    const double size = std::max({spec.body.axes[0], spec.body.axes[1], spec.body.axes[2]});
    if (!(distance(t.patch, spec.patch) <= 1e-6 * size))
      throw InputError("loading", "table " + file + " was made for the patch " + point_text(t.patch) + ", not " +
                                      point_text(spec.patch),
                       "a table made with --patch at the run's patch (body frame)");
    if (!same(t.diffusivity, spec.diffusion.diffusivity, 1e-9))
      throw InputError("loading", "table " + file + " was made with diffusivity " + format_number(t.diffusivity) +
                                      " m^2/s, not " + format_number(spec.diffusion.diffusivity),
                       "a table made with the run's diffusivity");
    if (!same(t.damping_rate, spec.diffusion.damping_rate(), 1e-9))
      throw InputError("loading", "table " + file + " was made with damping rate 2 pi f/Q = " +
                                      format_number(t.damping_rate) + " 1/s, not " +
                                      format_number(spec.diffusion.damping_rate()),
                       "a table made with the run's frequency and quality factor");
    if (t.times.size() < 3 || t.sites.empty())
      throw InputError("loading", "table " + file + " has fewer than 3 samples or no sites", "a complete table");
    // Frame and body: the sites of a centred mesh of this body span [-a/2, a/2] on each axis.
    Vec3 lo{t.sites[0]}, hi{t.sites[0]};
    for (const Vec3& s : t.sites)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], s[d]);
        hi[d] = std::max(hi[d], s[d]);
      }
    for (int d = 0; d < 3; ++d) {
      const double half = 0.5 * spec.body.axes[d];
      if (!(std::fabs(hi[d] - half) <= 0.1 * half && std::fabs(lo[d] + half) <= 0.1 * half))
        throw InputError("loading",
                         "table " + file + ": its sites span [" + format_number(lo[d]) + ", " + format_number(hi[d]) +
                             "] m on axis " + std::to_string(d) + ", the body [" + format_number(-half) + ", " +
                             format_number(half) + "] m",
                         "a table on a mesh of the run's body, centred at its centre (within 10 % of each semi-axis)");
    }
    volume_ = t.volume > 0.0 ? t.volume : spec.body.ellipsoid_volume();
  }
  std::string model_name() const override { return "table:" + spec_.table_file; }
  Vec3 patch() const override { return t_->patch; }
  double volume() const override { return volume_; }
  double damping_rate() const override { return t_->damping_rate; }
  std::unique_ptr<ImpactSignal> at(const Vec3& site) const override {
    return std::make_unique<TableImpactSignal>(t_, t_->locate(site));
  }
  SignalMetrics metrics(const Vec3& site, const MetricOptions& o) const override {
    return t_->metrics(site, o.fall_off_fraction);
  }

 private:
  LoadingSpec spec_;
  std::shared_ptr<const TransferTable> t_;
  double volume_ = 0.0;
};

}  // namespace

std::unique_ptr<PatchSignal> make_table_patch_signal(const LoadingSpec& spec) {
  if (spec.table_file.empty())
    throw InputError("loading", "the table model needs a file", "table:FILE.h5 (from `rubblequake transfer-table`)");
  return std::make_unique<TablePatchSignal>(spec, load_transfer_table(spec.table_file));
}

}  // namespace rubblequake::diffusion
