#include "rubblequake/history/sampling.h"

#include <algorithm>
#include <cmath>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::history {

SizeDistribution parse_size_distribution(const std::string& n) {
  if (n == "exponential") return SizeDistribution::TruncatedExponential;
  if (n == "power-law") return SizeDistribution::TruncatedPowerLaw;
  throw InputError("size distribution", "unknown value '" + n + "'", "exponential | power-law");
}
std::string to_string(SizeDistribution d) {
  return d == SizeDistribution::TruncatedExponential ? "exponential" : "power-law";
}
SiteDistribution parse_site_distribution(const std::string& n) {
  if (n == "uniform-area") return SiteDistribution::UniformArea;
  if (n == "grid-vertices") return SiteDistribution::GridVertices;
  throw InputError("site distribution", "unknown value '" + n + "'", "uniform-area | grid-vertices");
}
std::string to_string(SiteDistribution d) {
  return d == SiteDistribution::UniformArea ? "uniform-area" : "grid-vertices";
}

double Rng::uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }

long Rng::poisson(double mu) {
  if (!(mu >= 0.0) || !std::isfinite(mu)) throw InputError("expected impacts", "got " + format_number(mu), ">= 0, finite");
  if (mu == 0.0) return 0;
  if (mu < 10.0) {  // inversion by sequential search
    double p = std::exp(-mu), s = p;
    const double u = uniform();
    long k = 0;
    while (u > s && k < 1000) {
      ++k;
      p *= mu / k;
      s += p;
    }
    return k;
  }
  // PTRS: transformed rejection with squeeze (Hoermann 1993, "The transformed rejection method
  // for generating Poisson random variables").
  const double slam = std::sqrt(mu), loglam = std::log(mu);
  const double b = 0.931 + 2.53 * slam;
  const double a = -0.059 + 0.02483 * b;
  const double invalpha = 1.1239 + 1.1328 / (b - 3.4);
  const double vr = 0.9277 - 3.6224 / (b - 2.0);
  for (;;) {
    const double u = uniform() - 0.5;
    const double v = uniform();
    const double us = 0.5 - std::fabs(u);
    const double k = std::floor((2.0 * a / us + b) * u + mu + 0.43);
    if (us >= 0.07 && v <= vr) return static_cast<long>(k);
    if (k < 0.0 || (us < 0.013 && v > us)) continue;
    if (std::log(v) + std::log(invalpha) - std::log(a / (us * us) + b) <= -mu + k * loglam - std::lgamma(k + 1.0))
      return static_cast<long>(k);
  }
}

std::uint64_t ensemble_seed(std::uint64_t seed, std::uint64_t k) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ (k * 0xd1b54a32d192ed03ULL + 1));
}

namespace {
double exp_mean(double k, double w) {  // mean of exp(-k x) on [0, w]
  if (k * w < 1e-6) return 0.5 * w;
  return 1.0 / k - w / std::expm1(k * w);
}
double power_mean(double lo, double hi, double s) {  // mean of D^-(s+1) on [lo, hi]
  const double num = (std::pow(lo, 1 - s) - std::pow(hi, 1 - s)) / (s - 1);
  const double den = (std::pow(lo, -s) - std::pow(hi, -s)) / s;
  return num / den;
}
}  // namespace

double SizeModel::rate(double lo, double hi) const {
  if (exponential_rate > 0.0) return exponential_rate;
  const double w = hi - lo;
  const double target = power_mean(lo, hi, slope) - lo;  // the mean excess over lo to match
  double klo = 1e-12 / w, khi = 1e6 / w;  // exp_mean decreases with k
  for (int i = 0; i < 200; ++i) {
    const double k = std::sqrt(klo * khi);
    if (exp_mean(k, w) > target) klo = k; else khi = k;
  }
  return std::sqrt(klo * khi);
}

double SizeModel::sample(Rng& rng, double lo, double hi) const {
  return sample(rng, lo, hi, distribution == SizeDistribution::TruncatedExponential ? rate(lo, hi) : 0.0);
}

double SizeModel::sample(Rng& rng, double lo, double hi, double k) const {
  const double u = rng.uniform();
  if (distribution == SizeDistribution::TruncatedPowerLaw) {
    const double a = std::pow(lo, -slope), b = std::pow(hi, -slope);
    return std::min(hi, std::pow(a - u * (a - b), -1.0 / slope));
  }
  const double w = hi - lo;
  // inverse CDF of the truncated exponential: x = -ln(1 - u (1 - e^{-k w})) / k
  return std::min(hi, lo - std::log1p(-u * (-std::expm1(-k * w))) / k);
}

double SizeModel::moment(double lo, double hi, int n) const {
  const double k = rate(lo, hi);
  auto pdf = [&](double d) {
    return distribution == SizeDistribution::TruncatedPowerLaw ? std::pow(d, -(slope + 1)) : std::exp(-k * (d - lo));
  };
  // composite Simpson on a log grid in D (the power law spans decades)
  const int n_int = 4000;
  double num = 0, den = 0;
  const double l0 = std::log(lo), l1 = std::log(hi), h = (l1 - l0) / n_int;
  for (int i = 0; i <= n_int; ++i) {
    const double d = std::exp(l0 + i * h);
    const double w = (i == 0 || i == n_int) ? 1 : (i % 2 ? 4 : 2);
    num += w * pdf(d) * std::pow(d, n) * d;
    den += w * pdf(d) * d;
  }
  return num / den;
}

Vec3 SiteModel::sample(Rng& rng, const Ellipsoid& e) const {
  const double a = e.semi_axes[0], b = e.semi_axes[1], c = e.semi_axes[2];
  if (distribution == SiteDistribution::GridVertices) {
    // n rings of 2n vertices at the parametric angles theta = pi (i + 1/2)/n, phi = pi (j + 1/2)/n
    // (equally spaced in angle, so denser per area towards the poles; X1, X2, X3 are not vertices)
    const long n = grid_latitudes;
    const long v = std::min(2 * n * n - 1, static_cast<long>(rng.uniform() * (2 * n * n)));
    const long ring = v / (2 * n), j = v % (2 * n);
    const double th = constants::pi * (ring + 0.5) / n, ph = constants::pi * (j + 0.5) / n;
    return {a * std::sin(th) * std::cos(ph), b * std::sin(th) * std::sin(ph), c * std::cos(th)};
  }
  // Uniform by area: u uniform on the unit sphere, x = (a ux, b uy, c uz) has the area element
  // dA = sqrt(b^2c^2 ux^2 + a^2c^2 uy^2 + a^2b^2 uz^2) dOmega; accept with that over its maximum.
  const double bc = b * c, ac = a * c, ab = a * b;
  const double gmax = std::max(bc, std::max(ac, ab));
  for (;;) {
    const double z = 2.0 * rng.uniform() - 1.0;
    const double ph = constants::two_pi * rng.uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double ux = r * std::cos(ph), uy = r * std::sin(ph);
    const double g = std::sqrt(bc * bc * ux * ux + ac * ac * uy * uy + ab * ab * z * z);
    if (rng.uniform() * gmax <= g) return {a * ux, b * uy, c * z};
  }
}

void HistorySpec::validate() const {
  bins.validate();
  require_positive("lifetime", lifetime, "s");
  // The expected counts are P_i R^2 t N(D_lo..D_hi) (eq. 3.15): an overflow, or a history too
  // large to hold in memory, is an input error of those entries, not an empty history (a Poisson
  // draw of 1e288 used to return 0 impacts and the run then failed with "no event").
  for (int i = 0; i < 2; ++i)
    if (!(expected[i] >= 0.0) || !std::isfinite(expected[i]) || expected[i] > kMaxImpactsPerHistory)
      throw InputError("History/Lifetime, Collision radius, Population C_d, Intrinsic collision probability",
                       "they give " + format_number(expected[i]) + " expected impacts in bin " + std::to_string(i + 1),
                       "at most " + format_number(kMaxImpactsPerHistory) +
                           " impacts per history (about 150 bytes each with its load): lower one of them, or raise "
                           "the bin's lower diameter");
  if (sites.distribution == SiteDistribution::GridVertices && sites.grid_latitudes < 2)
    throw InputError("grid latitudes", "got " + std::to_string(sites.grid_latitudes), ">= 2");
  if (sizes.exponential_rate < 0.0)
    throw InputError("exponential rate", "got " + format_number(sizes.exponential_rate), ">= 0 1/m (0 = matched mean)");
}

std::vector<Impact> sample_history(const HistorySpec& spec, std::uint64_t seed) {
  spec.validate();
  Rng rng(seed);
  long count[2];
  for (int i = 0; i < 2; ++i)
    count[i] = spec.fixed_counts ? std::lround(spec.expected[i]) : rng.poisson(spec.expected[i]);
  std::vector<Impact> out;
  out.reserve(count[0] + count[1]);
  for (int bin = 1; bin <= 2; ++bin) {
    const double lo = spec.bins.lo(bin), hi = spec.bins.hi(bin);
    const double k = spec.sizes.distribution == SizeDistribution::TruncatedExponential ? spec.sizes.rate(lo, hi) : 0.0;
    for (long i = 0; i < count[bin - 1]; ++i) {
      Impact im;
      im.bin = bin;
      im.diameter = spec.sizes.sample(rng, lo, hi, k);
      im.site = spec.sites.sample(rng, spec.body);
      im.time = rng.uniform() * spec.lifetime;
      out.push_back(im);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Impact& x, const Impact& y) { return x.time < y.time; });
  return out;
}

}  // namespace rubblequake::history
