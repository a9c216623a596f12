#include "rubblequake/modal/seismic_frequency.h"

#include "rubblequake/core/errors.h"
#include "rubblequake/modal/lamb.h"

namespace rubblequake::modal {

double seismic_frequency(FrequencyChoice choice, const SeismicFrequencyInputs& in) {
  const auto& a = in.full_axes;
  switch (choice) {
    case FrequencyChoice::Paper:
      require_positive("frequency", in.paper_frequency, "Hz");
      return in.paper_frequency;
    case FrequencyChoice::LambEqualVolume:
      return lamb_breathing_frequency(in.p_wave_speed, equal_volume_radius(a[0], a[1], a[2]), in.poisson);
    case FrequencyChoice::FemBreathing: {
      FemModalOptions o;
      const bool sphere = a[0] == a[1] && a[1] == a[2];
      o.shape = sphere ? BodyShape::Sphere : BodyShape::Ellipsoid;
      o.axes = a;  // full lengths, as SeismicFrequencyInputs::full_axes
      o.p_wave_speed = in.p_wave_speed;
      o.poisson = in.poisson;
      o.density = in.density;
      o.refinements = in.fem_refinements;
      o.fe_degree = in.fem_degree;
      o.n_lowest = 1;
      return solve_fem_modes(o).breathing_frequency();
    }
  }
  throw InputError("frequency-model", "unknown choice", "paper, lamb, fem");
}

}  // namespace rubblequake::modal
