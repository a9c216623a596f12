#pragma once
// Seeded stochastic collision histories (paper, "Stochastic collisional history").
//
// A history is fully determined by its seed: one std::mt19937_64 (whose output sequence the C++
// standard fixes) drives every draw, and the distributions are implemented here (the standard
// library's distributions differ between implementations), so the same seed gives the same
// history on every platform and thread count.  The draws, in order: the count of bin 1, the
// count of bin 2, then per impact (bin 1 first) its diameter, site and time; times are sorted
// at the end (impact indices follow time order).
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "rubblequake/core/vec3.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/population.h"

namespace rubblequake::history {

enum class SizeDistribution {
  TruncatedExponential,  ///< the paper's (fig:exptdist): p(D) ~ exp(-k (D - D_lo)) on the bin
  TruncatedPowerLaw      ///< what eq. 3.14 implies: p(D) ~ D^-(s+1) on the bin
};
SizeDistribution parse_size_distribution(const std::string& name);  ///< "exponential" | "power-law"
std::string to_string(SizeDistribution d);

enum class SiteDistribution {
  UniformArea,  ///< uniform by area on the ellipsoid (exact, by rejection on the area element)
  GridVertices  ///< the paper's: random vertices of a latitude-longitude grid on the surface
};
SiteDistribution parse_site_distribution(const std::string& name);  ///< "uniform-area" | "grid-vertices"
std::string to_string(SiteDistribution d);

/// The random source: mt19937_64 with explicit samplers.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform();  ///< [0, 1), 53 random bits
  long poisson(double mean);  ///< inversion below 10, Hoermann's PTRS (1993) above
 private:
  std::mt19937_64 gen_;
};

/// Seed of history k of an ensemble started from `seed` (SplitMix64 of seed and k).
std::uint64_t ensemble_seed(std::uint64_t seed, std::uint64_t k);

struct SizeModel {
  SizeDistribution distribution = SizeDistribution::TruncatedExponential;
  /// Rate k of the truncated exponential in 1/m for each bin; 0 = "matched": the rate whose
  /// truncated exponential has the same mean diameter as the truncated power law on that bin.
  double exponential_rate = 0.0;
  double slope = 2.2;  ///< s of eq. 3.14, for the power law (and the matched rate)

  /// The exponential rate actually used on [lo, hi], 1/m.
  double rate(double lo, double hi) const;
  double sample(Rng& rng, double lo, double hi) const;  ///< computes rate(lo, hi) first
  double sample(Rng& rng, double lo, double hi, double rate) const;
  /// <D^n> of the distribution on [lo, hi] (quadrature), m^n.
  double moment(double lo, double hi, int n) const;
};

struct SiteModel {
  SiteDistribution distribution = SiteDistribution::UniformArea;
  int grid_latitudes = 64;  ///< grid-vertices: n rings of 2n vertices in the parametric angles
  Vec3 sample(Rng& rng, const Ellipsoid& e) const;
};

struct Impact {
  double time = 0.0;      ///< s since the start of the history
  Vec3 site{};            ///< body frame, on the surface
  double diameter = 0.0;  ///< m
  int bin = 0;            ///< 1 or 2
};

/// The most impacts one history may hold (per bin, expected): about 7.5 GB with their loads.
inline constexpr double kMaxImpactsPerHistory = 5.0e7;

struct HistorySpec {
  Ellipsoid body;
  BinEdges bins;
  std::array<double, 2> expected{};  ///< Poisson means per bin
  bool fixed_counts = false;         ///< use round(expected) instead of Poisson draws
  double lifetime = 1e7 * 365.25 * 86400.0;  ///< s
  SizeModel sizes;
  SiteModel sites;
  void validate() const;
};

/// One history, sorted by time.
std::vector<Impact> sample_history(const HistorySpec& spec, std::uint64_t seed);

}  // namespace rubblequake::history
