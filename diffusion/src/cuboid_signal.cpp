#include "rubblequake/diffusion/cuboid_signal.h"


#include <algorithm>
#include <cmath>
#include <limits>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::diffusion {

bool Cuboid::contains(const Vec3& p) const {
  for (int i = 0; i < 3; ++i)
    if (!(p[i] >= 0.0 && p[i] <= extent(i))) return false;
  return true;
}

void Cuboid::require_inside(const std::string& parameter, const Vec3& p) const {
  if (contains(p)) return;
  throw InputError(parameter,
                   "point (" + format_number(p[0]) + ", " + format_number(p[1]) + ", " +
                       format_number(p[2]) + ") m lies outside the cuboid",
                   "x in [0, " + format_number(length) + "], y in [0, " + format_number(width) +
                       "], z in [0, " + format_number(height) + "] m");
}

void Cuboid::validate() const {
  physical::require("dims", length, physical::domain_length);
  physical::require("dims", width, physical::domain_length);
  physical::require("dims", height, physical::domain_length);
}

double DiffusionParameters::damping_rate() const {
  if (std::isinf(quality)) return 0.0;
  return constants::two_pi * frequency / quality;
}

void DiffusionParameters::validate() const {
  physical::require("diffusivity", diffusivity, physical::diffusivity);
  physical::require("frequency", frequency, physical::frequency);
  if (!(quality > 0.0)) throw InputError("quality", "got " + format_number(quality), "> 0, or inf for no damping");
  physical::require("source-width", source_width, physical::source_width);
}

namespace {
// Checks every input before the kernels are built, so that errors name the user's parameter.
const Cuboid& validated(const Cuboid& box, const DiffusionParameters& params, const Vec3& source,
                        const Vec3& receiver) {
  box.validate();
  params.validate();
  box.require_inside("source", source);
  box.require_inside("receiver", receiver);
  return box;
}
}  // namespace

CuboidSignal::CuboidSignal(const Cuboid& box, const DiffusionParameters& params,
                           const Vec3& source, const Vec3& receiver, KernelMethod method,
                           int fixed_mode_terms)
    : kx_(validated(box, params, source, receiver).length, params.diffusivity, receiver[0],
          source[0]),
      ky_(box.width, params.diffusivity, receiver[1], source[1]),
      kz_(box.height, params.diffusivity, receiver[2], source[2]),
      method_(method),
      damping_(params.damping_rate()),
      t_sigma_(params.source_time()),
      diffusivity_(params.diffusivity),
      distance_(rubblequake::distance(source, receiver)) {
  if (params.source_width == 0.0 && distance_ == 0.0)
    throw InputError("receiver",
                     "equals the source with source-width 0: a delta source has infinite energy "
                     "density at its own position",
                     "a receiver distinct from the source, or source-width > 0 m");
  t_eq_ = std::max({kx_.equilibration_time(), ky_.equilibration_time(), kz_.equilibration_time()});
  if (method_ == KernelMethod::FixedModes) {
    fixed_terms_ = fixed_mode_terms;
    if (fixed_terms_ <= 0) {
      const double lmax = std::max({box.length, box.width, box.height});
      const double t0 = std::max(t_sigma_, 0.04 * distance_ * distance_ / (6.0 * diffusivity_));
      fixed_terms_ = NeumannKernel1D::modes_needed(diffusivity_ * t0 / (lmax * lmax), 1e-12);
    }
  }
}

void CuboidSignal::log_value_and_rate_at_tau(double tau, double log_tau, double& log_eps, double& rate) const {
  if (method_ != KernelMethod::Automatic) {
    log_value_and_rate(tau - t_sigma_, log_eps, rate);
    return;
  }
  // One logarithm for the product of the three kernels: this is the hot path of the metrics.
  const auto a = kx_.factored(tau), b = ky_.factored(tau), c = kz_.factored(tau);
  const int n_img = a.images + b.images + c.images;
  log_eps = -damping_ * (tau - t_sigma_) + a.log_scale + b.log_scale + c.log_scale +
            std::log(a.factor * b.factor * c.factor) - 0.5 * n_img * log_tau;
  rate = -damping_ + a.rate + b.rate + c.rate;
}

void CuboidSignal::value_and_rate_at_tau(double tau, double log_tau, double& eps, double& rate) const {
  if (method_ != KernelMethod::Automatic) {
    double l;
    log_value_and_rate(tau - t_sigma_, l, rate);
    eps = std::exp(l);
    return;
  }
  const auto a = kx_.factored(tau), b = ky_.factored(tau), c = kz_.factored(tau);
  const int n_img = a.images + b.images + c.images;
  eps = std::exp(-damping_ * (tau - t_sigma_) + a.log_scale + b.log_scale + c.log_scale - 0.5 * n_img * log_tau) *
        (a.factor * b.factor * c.factor);
  rate = -damping_ + a.rate + b.rate + c.rate;
}

void CuboidSignal::log_value_and_rate(double t, double& log_eps, double& rate) const {
  const double tau = t + t_sigma_;
  if (method_ == KernelMethod::Automatic) {
    log_value_and_rate_at_tau(tau, std::log(tau), log_eps, rate);
    return;
  }
  double lx, rx, ly, ry, lz, rz;
  kx_.log_value_and_rate(tau, lx, rx, method_, fixed_terms_);
  ky_.log_value_and_rate(tau, ly, ry, method_, fixed_terms_);
  kz_.log_value_and_rate(tau, lz, rz, method_, fixed_terms_);
  log_eps = -damping_ * t + lx + ly + lz;
  rate = -damping_ + rx + ry + rz;
}

double CuboidSignal::operator()(double t) const {
  if (t + t_sigma_ <= 0.0) return 0.0;
  double l, r;
  log_value_and_rate(t, l, r);
  return std::exp(l);
}

double CuboidSignal::truncated_mode_sum(double t, int n_terms) const {
  const double tau = t + t_sigma_;
  return std::exp(-damping_ * t) * kx_.value_truncated_modes(tau, n_terms) *
         ky_.value_truncated_modes(tau, n_terms) * kz_.value_truncated_modes(tau, n_terms);
}

double cuboid_epsilon(const Cuboid& box, const DiffusionParameters& params, const Vec3& source,
                      const Vec3& point, double t) {
  const double tau = t + params.source_time();
  if (tau <= 0.0) return 0.0;
  const NeumannKernel1D kx(box.length, params.diffusivity, point[0], source[0]);
  const NeumannKernel1D ky(box.width, params.diffusivity, point[1], source[1]);
  const NeumannKernel1D kz(box.height, params.diffusivity, point[2], source[2]);
  return std::exp(-params.damping_rate() * t) * kx.value(tau) * ky.value(tau) * kz.value(tau);
}

}  // namespace rubblequake::diffusion
