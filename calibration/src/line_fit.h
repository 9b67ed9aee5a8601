#pragma once
/// @file
/// Least-squares helpers the measurement routines share (internal to calibration/).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>

namespace calibration::detail
{
  /// Least-squares line y = a + b x: {a, b} (b = 0 when all x are equal).
  inline std::pair<double, double> fit_line(std::span<const double> x, std::span<const double> y)
  {
    const double n = double(x.size());
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      {
        mx += x[i] / n;
        my += y[i] / n;
      }
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
      }
    const double b = sxx > 0 ? sxy / sxx : 0.0;
    return {my - b * mx, b};
  }

  /// Mean and sample standard deviation (0 for fewer than two values).
  inline std::pair<double, double> mean_and_deviation(std::span<const double> v)
  {
    double mean = 0.0;
    for (const double x : v)
      mean += x / double(v.size());
    double ss = 0.0;
    for (const double x : v)
      ss += (x - mean) * (x - mean);
    return {mean, v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0};
  }

  /// The largest running mean of value(k) over the rows k of a window of `window` rows (odd)
  /// centred on each row i < n, the windows truncated at the ends: {that mean, its row i}.
  template <class Value>
  std::pair<double, std::size_t> smoothed_peak(const std::size_t n, const unsigned int window,
                                               Value value)
  {
    const std::size_t h = window / 2;
    double peak = 0.0;
    std::size_t i_peak = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        const std::size_t lo = i >= h ? i - h : 0, hi = std::min(n, i + h + 1);
        double r = 0.0;
        for (std::size_t k = lo; k < hi; ++k)
          r += value(k) / double(hi - lo);
        if (i == 0 || r > peak)
          {
            peak = r;
            i_peak = i;
          }
      }
    return {peak, i_peak};
  }
} // namespace calibration::detail
