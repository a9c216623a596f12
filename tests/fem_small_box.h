#pragma once
// The small box the finite-element tests share: L^2 / K = 1 s so every solve takes seconds, the
// source width sigma = 0.1 m is 1/10 of the box, and the damping 2 pi f / Q = 0.126 / s takes
// the plateau down by 1e-4 (the fall-off of eq. 3.16) by ~75 s.
#include "rubblequake/diffusion/cuboid_signal.h"

namespace rq_test {

inline rubblequake::diffusion::DiffusionParameters small_box_parameters() {
  rubblequake::diffusion::DiffusionParameters p;
  p.diffusivity = 1.0;
  p.frequency = 1.0;
  p.quality = 50.0;
  p.source_width = 0.1;
  return p;
}
inline const rubblequake::diffusion::Cuboid kSmallBox{1.0, 0.8, 0.6};

}  // namespace rq_test
