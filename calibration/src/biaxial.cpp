#include <calibration/biaxial.h>

#include <dem/core/error.h>

#include "line_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace calibration
{
  namespace
  {
    using detail::fit_line;

    double degrees(const double rad)
    {
      return rad * 180.0 / std::numbers::pi;
    }
  } // namespace

  double friction_angle(const double stress_ratio)
  {
    // sin φ = (σ1 − σ3)/(σ1 + σ3) = (R − 1)/(R + 1)
    return degrees(std::asin(std::clamp((stress_ratio - 1.0) / (stress_ratio + 1.0), -1.0, 1.0)));
  }

  BiaxialMeasurement measure_biaxial(std::span<const BiaxialSample> record,
                                     const BiaxialSettings &settings)
  {
    if (!(settings.elastic_strain > 0.0) || !std::isfinite(settings.elastic_strain))
      throw dem::InvalidParameter("biaxial elastic strain", settings.elastic_strain,
                                  "> 0 (the window of the initial slope)");
    if (!(settings.yield_fraction > 0.0 && settings.yield_fraction < 1.0))
      throw dem::InvalidParameter("biaxial yield fraction", settings.yield_fraction,
                                  "0 < fraction < 1");
    if (!(settings.residual_share > 0.0 && settings.residual_share <= 1.0))
      throw dem::InvalidParameter("biaxial residual share", settings.residual_share,
                                  "0 < share <= 1");
    if (settings.smoothing < 1 || settings.smoothing % 2 == 0)
      throw dem::InvalidParameter("biaxial smoothing", double(settings.smoothing),
                                  "an odd number of rows >= 1");
    const std::size_t n = record.size();
    for (std::size_t i = 0; i < n; ++i)
      {
        const BiaxialSample &s = record[i];
        if (!(s.sigma3 > 0.0) || !std::isfinite(s.sigma1) || !std::isfinite(s.axial_strain) ||
            !std::isfinite(s.volumetric_strain))
          throw dem::InvalidParameter("biaxial record row " + std::to_string(i) + ": sigma3",
                                      s.sigma3, "> 0 Pa, with finite strains and sigma1");
        if (i > 0 && !(s.axial_strain >= record[i - 1].axial_strain))
          throw dem::InvalidParameter(
              "biaxial record row " + std::to_string(i) + ": axial strain", s.axial_strain,
              ">= the row before's " + std::to_string(record[i - 1].axial_strain));
      }
    BiaxialMeasurement m;
    const double eps0 = n > 0 ? record[0].axial_strain : 0.0;
    // 1. the initial slope: q against ε_a over the elastic window
    std::vector<double> xe, ye;
    for (const BiaxialSample &s : record)
      if (s.axial_strain - eps0 <= settings.elastic_strain)
        {
          xe.push_back(s.axial_strain);
          ye.push_back(s.sigma1 - s.sigma3);
        }
    if (xe.size() < 3)
      throw dem::InvalidParameter("biaxial elastic strain", settings.elastic_strain,
                                  "a window holding at least 3 rows (it holds " +
                                      std::to_string(xe.size()) + "; record more often)");
    const auto [a, b] = fit_line(xe, ye);
    m.elastic_slope = b;
    m.elastic_intercept = a;
    if (!(b > 0.0))
      m.warnings.push_back("the initial slope is not positive: the specimen was not loaded");

    // 2. the onset of yield: the secant slope from the first row drops below fraction × E
    const double q0 = record[0].sigma1 - record[0].sigma3;
    m.yield_strain = std::numeric_limits<double>::quiet_NaN();
    m.yield_stress_ratio = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 1; i < n; ++i)
      {
        const double de = record[i].axial_strain - eps0;
        if (de <= settings.elastic_strain)
          continue;
        const double secant = (record[i].sigma1 - record[i].sigma3 - q0) / de;
        if (secant < settings.yield_fraction * b)
          {
            m.yield_strain = record[i].axial_strain;
            m.yield_stress_ratio = record[i].sigma1 / record[i].sigma3;
            break;
          }
      }
    if (std::isnan(m.yield_strain))
      m.warnings.push_back("no onset of yield: the secant slope stays above " +
                           std::to_string(settings.yield_fraction) +
                           " of the initial one (strain the specimen further)");

    // 3. the peak of the smoothed stress ratio
    const std::size_t h = settings.smoothing / 2;
    const auto [peak, i_peak] =
      detail::smoothed_peak(n, settings.smoothing, [&](const std::size_t k) {
        return record[k].sigma1 / record[k].sigma3;
      });
    m.peak_stress_ratio = peak;
    m.peak_strain = record[i_peak].axial_strain;
    m.peak_friction_angle = friction_angle(m.peak_stress_ratio);
    if (i_peak + 1 + h >= n)
      m.warnings.push_back("the stress ratio peaks at the end of the record: no peak yet, the "
                           "value is a lower bound");

    // 4. the residual window: the last share of the strain range
    const double eps_end = record[n - 1].axial_strain;
    const double eps_res = eps_end - settings.residual_share * (eps_end - eps0);
    std::vector<double> xr, ratio, ev;
    for (const BiaxialSample &s : record)
      if (s.axial_strain >= eps_res)
        {
          xr.push_back(s.axial_strain);
          ratio.push_back(s.sigma1 / s.sigma3);
          ev.push_back(s.volumetric_strain);
        }
    const auto [mean, deviation] = detail::mean_and_deviation(ratio);
    m.residual_stress_ratio = mean;
    m.residual_stress_ratio_error = deviation;
    m.residual_friction_angle = friction_angle(mean);
    if (xr.size() >= 2)
      {
        const double s = fit_line(xr, ev).second; // dε_v/dε_a
        m.dilatancy_angle = degrees(std::asin(std::clamp(-s / (2.0 - s), -1.0, 1.0)));
      }

    // 5. the volumetric strain and the confinement
    double s3 = 0.0;
    for (const BiaxialSample &s : record)
      {
        m.max_contraction = std::max(m.max_contraction, s.volumetric_strain);
        s3 += s.sigma3 / double(n);
      }
    m.final_volumetric_strain = record[n - 1].volumetric_strain;
    m.mean_sigma3 = s3;
    for (const BiaxialSample &s : record)
      m.sigma3_spread = std::max(m.sigma3_spread, std::abs(s.sigma3 / s3 - 1.0));
    if (m.sigma3_spread > 0.1)
      m.warnings.push_back("the confining stress varies by " +
                           std::to_string(int(std::lround(100 * m.sigma3_spread))) +
                           " % about its mean: the servo does not hold it (a heavier or "
                           "better damped servo wall, or a slower test)");
    return m;
  }
} // namespace calibration
