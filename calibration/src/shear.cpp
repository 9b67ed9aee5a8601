#include <calibration/shear.h>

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
    double degrees(const double rad)
    {
      return rad * 180.0 / std::numbers::pi;
    }
  } // namespace

  ShearMeasurement measure_shear(std::span<const ShearSample> record, const ShearSettings &settings)
  {
    if (!(settings.residual_share > 0.0 && settings.residual_share <= 1.0))
      throw dem::InvalidParameter("shear residual share", settings.residual_share,
                                  "0 < share <= 1");
    if (settings.smoothing < 1 || settings.smoothing % 2 == 0)
      throw dem::InvalidParameter("shear smoothing", double(settings.smoothing),
                                  "an odd number of rows >= 1");
    const std::size_t n = record.size();
    if (n < 3)
      throw dem::InvalidParameter("shear record rows", double(n), ">= 3 rows");
    for (std::size_t i = 0; i < n; ++i)
      {
        const ShearSample &s = record[i];
        if (!(s.normal_stress > 0.0) || !std::isfinite(s.normal_stress) ||
            !std::isfinite(s.shear_stress) || !std::isfinite(s.displacement) ||
            !std::isfinite(s.height))
          throw dem::InvalidParameter("shear record row " + std::to_string(i) + ": normal stress",
                                      s.normal_stress, "> 0 [Pa], every value finite");
        if (i > 0 && s.displacement < record[i - 1].displacement)
          throw dem::InvalidParameter("shear record row " + std::to_string(i) + ": displacement",
                                      s.displacement, "non-decreasing along the record");
      }
    ShearMeasurement m;

    // 1. the peak of the smoothed stress ratio τ/σ
    const std::size_t h = settings.smoothing / 2;
    const auto [peak, i_peak] =
      detail::smoothed_peak(n, settings.smoothing, [&](const std::size_t k) {
        return record[k].shear_stress / record[k].normal_stress;
      });
    m.peak_stress_ratio = peak;
    m.peak_displacement = record[i_peak].displacement;
    m.peak_shear_stress = m.peak_stress_ratio * record[i_peak].normal_stress;
    m.peak_friction_angle = degrees(std::atan(m.peak_stress_ratio));
    if (i_peak + 1 + h >= n)
      m.warnings.push_back("the stress ratio peaks at the end of the record: no peak yet, the "
                           "value is a lower bound (shear further)");

    // 2. the residual window: the last share of the displacement range
    const double x0 = record[0].displacement, x_end = record[n - 1].displacement;
    const double x_res = x_end - settings.residual_share * (x_end - x0);
    std::vector<double> xr, ratio, tau, height;
    for (const ShearSample &s : record)
      if (s.displacement >= x_res)
        {
          xr.push_back(s.displacement);
          ratio.push_back(s.shear_stress / s.normal_stress);
          tau.push_back(s.shear_stress);
          height.push_back(s.height);
        }
    const auto [mean, deviation] = detail::mean_and_deviation(ratio);
    m.residual_stress_ratio = mean;
    m.residual_stress_ratio_error = deviation;
    m.residual_shear_stress = detail::mean_and_deviation(tau).first;
    m.residual_friction_angle = degrees(std::atan(mean));
    if (xr.size() >= 2)
      m.dilatancy_angle = degrees(std::atan(detail::fit_line(xr, height).second)); // dh/dx

    // 3. the height and the normal stress
    double sigma = 0.0;
    for (const ShearSample &s : record)
      {
        m.max_contraction = std::max(m.max_contraction, record[0].height - s.height);
        sigma += s.normal_stress / double(n);
      }
    m.final_dilation = record[n - 1].height - record[0].height;
    m.mean_normal_stress = sigma;
    for (const ShearSample &s : record)
      m.normal_stress_spread =
          std::max(m.normal_stress_spread, std::abs(s.normal_stress / sigma - 1.0));
    if (m.normal_stress_spread > 0.1)
      m.warnings.push_back("the normal stress varies by " +
                           std::to_string(int(std::lround(100 * m.normal_stress_spread))) +
                           " % about its mean: the loading plate does not hold it (a heavier "
                           "or better damped servo, or a slower test)");
    return m;
  }

  MohrCoulombFit fit_mohr_coulomb(std::span<const double> sigma, std::span<const double> tau)
  {
    if (sigma.size() != tau.size())
      throw dem::InvalidParameter("Mohr-Coulomb fit: shear stresses", double(tau.size()),
                                  "as many as normal stresses (" + std::to_string(sigma.size()) +
                                      ")");
    const std::size_t n = sigma.size();
    if (n < 2)
      throw dem::InvalidParameter("Mohr-Coulomb fit: points", double(n), ">= 2 normal stresses");
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite(sigma[k]) || !std::isfinite(tau[k]))
        throw dem::InvalidParameter("Mohr-Coulomb fit: point " + std::to_string(k),
                                    std::isfinite(sigma[k]) ? tau[k] : sigma[k], "finite");
    if (std::all_of(sigma.begin(), sigma.end(), [&](const double s) { return s == sigma[0]; }))
      throw dem::InvalidParameter("Mohr-Coulomb fit: distinct normal stresses", 1.0,
                                  ">= 2 distinct normal stresses");
    const auto [c, b] = detail::fit_line(sigma, tau);
    MohrCoulombFit f;
    f.slope = b;
    f.cohesion = c;
    f.friction_angle = degrees(std::atan(b));
    double mx = 0.0, sxx = 0.0, ssr = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      mx += sigma[k] / double(n);
    for (std::size_t k = 0; k < n; ++k)
      {
        sxx += (sigma[k] - mx) * (sigma[k] - mx);
        const double r = tau[k] - (c + b * sigma[k]);
        ssr += r * r;
      }
    f.rms_residual = std::sqrt(ssr / double(n));
    if (n > 2)
      {
        const double s2 = ssr / double(n - 2);
        const double sb = std::sqrt(s2 / sxx);
        f.friction_angle_error = degrees(sb / (1.0 + b * b)); // d atan(b)/db = 1/(1 + b²)
        f.cohesion_error = std::sqrt(s2 * (1.0 / double(n) + mx * mx / sxx));
      }
    else
      f.friction_angle_error = f.cohesion_error = std::numeric_limits<double>::quiet_NaN();
    return f;
  }
} // namespace calibration
