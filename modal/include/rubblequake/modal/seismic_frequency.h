#pragma once
// The seismic frequency f of eqs. 2.5, 2.6 and 2.14 as an explicit pipeline parameter.
// deal.II-free header; the FEM choice runs solve_fem_modes (library rubblequake::modal_fem).
#include <array>

#include "rubblequake/core/properties.h"
#include "rubblequake/modal/fem_modes.h"

namespace rubblequake::modal {

enum class FrequencyChoice {
  Paper,            ///< the paper's f (SeismicProperties::frequency, eq. 2.14), or the value given
  LambEqualVolume,  ///< Lamb's breathing mode 0S0 of the sphere with the body's volume
  FemBreathing      ///< the FEM breathing(-like) mode of the body itself (largest volumetric participation)
};

struct SeismicFrequencyInputs {
  // Defaults from the value types of core (properties.h): one place for each number.
  double paper_frequency = SeismicProperties{}.frequency;  ///< Hz (eq. 2.14)
  /// FULL lengths of the principal axes, m (Body::axes, the Itokawa-like ellipsoid)
  std::array<double, 3> full_axes{Body{}.axes[0], Body{}.axes[1], Body{}.axes[2]};
  double p_wave_speed = SeismicProperties{}.p_wave_speed;  ///< true P-wave speed, m/s
  double poisson = default_poisson_ratio;  ///< nu (material.h)
  double density = Body{}.bulk_density;  ///< kg/m^3 (no effect at fixed v_p and nu)
  unsigned fem_refinements = 1;  ///< with degree 3: 4953 DoFs, ~15 s (docs/modal.md)
  unsigned fem_degree = 3;
};

/// f in Hz for the chosen model.  InputError for inputs out of range, RunError if the FEM fails.
double seismic_frequency(FrequencyChoice choice, const SeismicFrequencyInputs& inputs = {});

}  // namespace rubblequake::modal
