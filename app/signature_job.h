#pragma once
// The `signature` subcommand's job: the paper's fig:signature case — eps at X for an impact 50 m east
// along the equator, Q as given against Q -> infinity, on the paper's time axis
// tau = t / 0.0167 s — and the shaking it gives for the parameters' impactor, written as CSV,
// a PNG figure, HDF5 and a summary.
#include <ostream>
#include <vector>

#include "output.h"
#include "parameters.h"
#include "rubblequake/diffusion/metrics.h"

namespace rubblequake::app {

struct SignatureResult {
  diffusion::Cuboid box;
  Vec3 source{}, receiver{};
  std::vector<double> t, tau, eps_q, eps_inf;
  diffusion::SignalMetrics metrics_q, metrics_inf;
  /// Shaking at the receiver from the Q peak for the Impactor of the parameters (eqs. 2.5,
  /// 2.6, 2.10), with the Source/Energy normalisation (normalisation_factor N).
  diffusion::Shaking shaking;
  double normalisation_factor = 1.0;
  /// g at the receiver used for Gamma and A, m/s^2 (Gravity subsection: Body/Surface gravity, or
  /// under Model = local |g_eff| of the body's ellipsoid at the receiver's body-frame point).
  double gravity = 0.0;
};

/// g at the run's receiver under p.gravity: X1|X2|X3 are the ellipsoid's named points
/// (a/2,0,0), (0,b/2,0), (0,0,c/2); x,y,z (cuboid frame, origin at a corner) is shifted to the
/// body frame (minus half the cuboid's dimensions) and must then lie on the ellipsoid's surface
/// under Model = local (InputError("Signal/Receiver") otherwise).
double receiver_gravity(const RunParameters& p, const diffusion::Cuboid& box, const Vec3& receiver);

SignatureResult compute_signature(const RunParameters& p, int samples = 400);
/// Writes signature.csv, signature.gp (+ signature.png), summary.md and parameters.prm.
void write_signature(const RunParameters& p, const SignatureResult& r, RunDirectory& dir, std::ostream& log);

}  // namespace rubblequake::app
