#include <calibration/measurements.h>

#include <dem/core/error.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace calibration
{
  namespace
  {
    constexpr double degrees = 180.0 / std::numbers::pi;

    /// Least-squares line y = a + b x; false with fewer than two distinct x.
    bool fit_line(std::span<const std::array<double, 2>> xy, std::array<double, 2> &line)
    {
      if (xy.size() < 2)
        return false;
      double sx = 0.0, sy = 0.0;
      for (const auto &p : xy)
        {
          sx += p[0];
          sy += p[1];
        }
      const double n = double(xy.size()), mx = sx / n, my = sy / n;
      double sxx = 0.0, sxy = 0.0;
      for (const auto &p : xy)
        {
          sxx += (p[0] - mx) * (p[0] - mx);
          sxy += (p[0] - mx) * (p[1] - my);
        }
      if (!(sxx > 0.0))
        return false;
      line[1] = sxy / sxx;
      line[0] = my - line[1] * mx;
      return true;
    }

    /// Mean and standard error of the mean.
    std::array<double, 2> mean_and_error(std::span<const double> v)
    {
      if (v.empty())
        return {0.0, 0.0};
      const double mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
      if (v.size() < 2)
        return {mean, 0.0};
      double ss = 0.0;
      for (const double x : v)
        ss += (x - mean) * (x - mean);
      return {mean, std::sqrt(ss / double(v.size() - 1) / double(v.size()))};
    }
  } // namespace

  std::string to_string(const DrumRegime regime)
  {
    switch (regime)
      {
        case DrumRegime::slumping:
          return "slumping";
        case DrumRegime::rolling:
          return "rolling";
        case DrumRegime::cascading:
          return "cascading";
        case DrumRegime::cataracting:
          return "cataracting";
        case DrumRegime::centrifuging:
          return "centrifuging";
      }
    return "unknown";
  }

  DrumImage::DrumImage(const DrumGeometry &geometry, const unsigned int pixels)
    : geometry_(geometry), pixels_(pixels)
  {
    if (!(geometry.radius > 0.0) || !std::isfinite(geometry.radius))
      throw dem::InvalidParameter("drum radius", geometry.radius, "> 0 m, finite");
    if (pixels < 8 || pixels > 4096)
      throw dem::InvalidParameter("drum image pixels", double(pixels), "8 <= pixels <= 4096");
    const double a_norm = geometry.axis.norm();
    if (!(a_norm > 0.0) || !geometry.axis.allFinite())
      throw dem::InvalidParameter("drum axis", a_norm, "a non-zero, finite direction");
    const dem::Vec3 a = geometry.axis / a_norm;
    const dem::Vec3 up = -(geometry.gravity - geometry.gravity.dot(a) * a);
    if (!(up.norm() > 1e-9 * geometry.gravity.norm()) || !up.allFinite())
      throw dem::InvalidParameter("drum gravity across the axis", up.norm(),
                                  "> 0: gravity must not be along the drum's axis");
    ey_ = up.normalized();
    ex_ = ey_.cross(a); // right-handed (x, y, axis)
  }

  std::array<double, 2> DrumImage::project(const dem::Vec3 &p) const
  {
    const dem::Vec3 d = p - geometry_.centre;
    return {d.dot(ex_), d.dot(ey_)};
  }

  void DrumImage::add_frame(std::span<const dem::Vec3> positions, std::span<const double> radii)
  {
    if (positions.size() != radii.size())
      throw dem::InvalidParameter("drum frame: radii", double(radii.size()),
                                  "one per position (" + std::to_string(positions.size()) + ")");
    const double R = geometry_.radius, h = pixel_size();
    std::vector<std::uint8_t> covered(std::size_t(pixels_) * pixels_, 0);
    for (std::size_t q = 0; q < positions.size(); ++q)
      {
        const std::array<double, 2> c = project(positions[q]);
        const double r = radii[q];
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !(r > 0.0))
          continue;
        radius_sum_ += r;
        ++n_spheres_;
        // pixel centres (−R + (i + ½)h) within the disc
        const int i0 = std::max(0, int(std::ceil((c[0] - r + R) / h - 0.5)));
        const int i1 = std::min(int(pixels_) - 1, int(std::floor((c[0] + r + R) / h - 0.5)));
        const int j0 = std::max(0, int(std::ceil((c[1] - r + R) / h - 0.5)));
        const int j1 = std::min(int(pixels_) - 1, int(std::floor((c[1] + r + R) / h - 0.5)));
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            {
              const double x = -R + (i + 0.5) * h, y = -R + (j + 0.5) * h;
              if ((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) <= r * r &&
                  x * x + y * y <= R * R)
                covered[std::size_t(j) * pixels_ + std::size_t(i)] = 1;
            }
      }
    frames_.push_back(std::move(covered));
  }

  std::vector<double> DrumImage::occupancy(const std::size_t first, const std::size_t last) const
  {
    std::vector<double> o(std::size_t(pixels_) * pixels_, 0.0);
    const std::size_t b = std::min(first, frames_.size()), e = std::min(last, frames_.size());
    for (std::size_t f = b; f < e; ++f)
      for (std::size_t p = 0; p < o.size(); ++p)
        o[p] += frames_[f][p];
    if (e > b)
      for (double &x : o)
        x /= double(e - b);
    return o;
  }

  namespace
  {
    /// The free surface of an occupancy image: per column, the top of its highest occupied
    /// pixel.
    std::vector<std::array<double, 2>> free_surface(const DrumImage &image,
                                                    const std::vector<double> &occupancy,
                                                    const double threshold)
    {
      const unsigned int n = image.pixels();
      const double R = image.geometry().radius, h = image.pixel_size();
      std::vector<std::array<double, 2>> s;
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = n; j-- > 0;)
          if (occupancy[std::size_t(j) * n + i] >= threshold)
            {
              s.push_back({-R + (i + 0.5) * h, -R + (j + 1.0) * h});
              break;
            }
      return s;
    }

    /// The part of the surface over the central `fraction` of its chord.
    std::vector<std::array<double, 2>> central(const std::vector<std::array<double, 2>> &s,
                                               const double fraction)
    {
      if (s.empty())
        return {};
      const double x0 = s.front()[0], x1 = s.back()[0], mid = 0.5 * (x0 + x1);
      const double half = 0.5 * fraction * (x1 - x0);
      std::vector<std::array<double, 2>> c;
      for (const auto &p : s)
        if (std::abs(p[0] - mid) <= half)
          c.push_back(p);
      return c;
    }
  } // namespace

  DrumMeasurement measure_drum(const DrumImage &image, const unsigned int blocks,
                               const double threshold, const double central_fraction)
  {
    if (image.n_frames() == 0)
      throw dem::InvalidParameter("drum measurement: frames", 0.0, ">= 1 snapshot of the bed");
    if (!(threshold > 0.0 && threshold <= 1.0))
      throw dem::InvalidParameter("drum measurement: occupancy threshold", threshold,
                                  "0 < threshold <= 1");
    if (!(central_fraction > 0.0 && central_fraction <= 1.0))
      throw dem::InvalidParameter("drum measurement: central fraction of the surface",
                                  central_fraction, "0 < fraction <= 1");
    DrumMeasurement m;
    m.frames = image.n_frames();
    m.mean_radius = image.mean_radius();
    const DrumGeometry &g = image.geometry();
    m.froude = g.angular_speed * g.angular_speed * g.radius / g.gravity.norm();

    m.interface = free_surface(image, image.occupancy(0, image.n_frames()), threshold);
    const std::vector<std::array<double, 2>> mid = central(m.interface, central_fraction);
    if (!fit_line(mid, m.line))
      throw dem::InvalidParameter("drum measurement: free surface", double(mid.size()),
                                  "an occupied bed whose surface spans at least two pixel "
                                  "columns (is the drum empty, or full?)");
    m.angle_deg = std::atan(std::abs(m.line[1])) * degrees;

    // the surface's distance from its line over 10 %–90 % of the chord, relative to R
    std::array<double, 2> chord_line;
    const std::vector<std::array<double, 2>> chord = central(m.interface, 0.8);
    if (fit_line(chord, chord_line))
      {
        double ss = 0.0;
        for (const auto &p : chord)
          {
            const double d = (p[1] - chord_line[0] - chord_line[1] * p[0]) /
                             std::sqrt(1.0 + chord_line[1] * chord_line[1]);
            ss += d * d;
          }
        m.shape_index = std::sqrt(ss / double(chord.size())) / g.radius;
      }

    const std::size_t n_blocks = std::min<std::size_t>(std::max(blocks, 1u), image.n_frames());
    for (std::size_t b = 0; b < n_blocks; ++b)
      {
        const std::size_t first = b * image.n_frames() / n_blocks;
        const std::size_t last = (b + 1) * image.n_frames() / n_blocks;
        const std::vector<std::array<double, 2>> s =
          central(free_surface(image, image.occupancy(first, last), threshold), central_fraction);
        std::array<double, 2> line;
        if (fit_line(s, line))
          m.block_angles_deg.push_back(std::atan(std::abs(line[1])) * degrees);
      }
    const std::array<double, 2> me = mean_and_error(m.block_angles_deg);
    m.uncertainty_deg = me[1];
    double swing = 0.0;
    if (!m.block_angles_deg.empty())
      {
        const auto [lo, hi] =
          std::minmax_element(m.block_angles_deg.begin(), m.block_angles_deg.end());
        swing = *hi - *lo;
      }

    if (m.froude >= 1.0)
      m.regime = DrumRegime::centrifuging;
    else if (m.froude >= 0.1)
      m.regime = DrumRegime::cataracting;
    else if (m.froude >= 1e-2 ||
             (m.shape_index > 0.02 && m.shape_index * g.radius > 2.0 * m.mean_radius))
      m.regime = DrumRegime::cascading;
    else if (m.froude < 1e-4 && swing > 2.0)
      m.regime = DrumRegime::slumping;
    else
      m.regime = DrumRegime::rolling;
    if (m.regime != DrumRegime::rolling)
      {
        char text[400];
        std::snprintf(text, sizeof text,
                      "the drum runs in the %s regime (Froude number %.3g, surface shape index "
                      "%.3g, block angles swing %.2g deg): calibrate FRIC/FRICR on the rolling "
                      "regime, where the surface is flat and steady (the reference paper, "
                      "Fig. 7, shows what a cascading-cataracting drum gives)",
                      to_string(m.regime).c_str(), m.froude, m.shape_index, swing);
        m.warnings.push_back(text);
      }
    return m;
  }

  PileMeasurement measure_pile(std::span<const dem::Vec3> positions, std::span<const double> radii,
                               const PileSettings &settings)
  {
    if (positions.size() != radii.size())
      throw dem::InvalidParameter("pile measurement: radii", double(radii.size()),
                                  "one per position (" + std::to_string(positions.size()) + ")");
    if (positions.size() < 10)
      throw dem::InvalidParameter("pile measurement: spheres", double(positions.size()),
                                  ">= 10 spheres on the floor");
    if (!(settings.low >= 0.0 && settings.low < settings.high && settings.high <= 1.0))
      throw dem::InvalidParameter("pile measurement: flank heights (low, high)", settings.low,
                                  "0 <= low < high <= 1 (high " + std::to_string(settings.high) +
                                    ")");
    const dem::Vec3 up = settings.up.normalized();
    // two axes across `up`
    const dem::Vec3 e1 = (std::abs(up.x()) < 0.9 ? dem::Vec3::UnitX() : dem::Vec3::UnitY())
                           .cross(up)
                           .normalized();
    const dem::Vec3 e2 = up.cross(e1);
    double mean_r = 0.0, rho_max = 0.0;
    for (std::size_t q = 0; q < positions.size(); ++q)
      {
        const dem::Vec3 d = positions[q] - settings.base;
        rho_max = std::max(rho_max, std::hypot(d.dot(e1), d.dot(e2)));
        mean_r += radii[q];
      }
    mean_r /= double(positions.size());
    const double bin = settings.bin_width > 0.0 ? settings.bin_width : 4.0 * mean_r;
    const std::size_t n_bins = std::size_t(rho_max / bin) + 1;
    const unsigned int n_sectors = std::max(settings.sectors, 1u);
    // top[s][b]: highest sphere top in sector s, bin b; sector n_sectors: all together
    std::vector<std::vector<double>> top(n_sectors + 1, std::vector<double>(n_bins, -1.0));
    for (std::size_t q = 0; q < positions.size(); ++q)
      {
        const dem::Vec3 d = positions[q] - settings.base;
        const double x = d.dot(e1), y = d.dot(e2), z = d.dot(up) + radii[q];
        const std::size_t b = std::size_t(std::hypot(x, y) / bin);
        double phi = std::atan2(y, x) + std::numbers::pi; // [0, 2π]
        const unsigned int s =
          std::min(n_sectors - 1, unsigned(phi / (2.0 * std::numbers::pi) * n_sectors));
        top[s][b] = std::max(top[s][b], z);
        top[n_sectors][b] = std::max(top[n_sectors][b], z);
      }
    PileMeasurement m;
    m.height = *std::max_element(top[n_sectors].begin(), top[n_sectors].end());
    auto flank_angle = [&](const std::vector<double> &t, std::array<double, 2> &line,
                           double &angle) {
      std::vector<std::array<double, 2>> flank;
      for (std::size_t b = 0; b < t.size(); ++b)
        if (t[b] >= settings.low * m.height && t[b] <= settings.high * m.height)
          flank.push_back({(b + 0.5) * bin, t[b]});
      if (flank.size() < 3 || !fit_line(flank, line))
        return false;
      angle = std::atan(-line[1]) * degrees;
      return true;
    };
    for (std::size_t b = 0; b < n_bins; ++b)
      if (top[n_sectors][b] >= 0.0)
        m.profile.push_back({(b + 0.5) * bin, top[n_sectors][b]});
    if (!flank_angle(top[n_sectors], m.line, m.angle_deg))
      throw dem::InvalidParameter("pile measurement: flank bins", double(n_bins),
                                  ">= 3 radial bins between the flank heights (a bin of " +
                                    std::to_string(bin) + " m; is this a heap?)");
    for (unsigned int s = 0; s < n_sectors; ++s)
      {
        std::array<double, 2> line;
        double angle = 0.0;
        if (flank_angle(top[s], line, angle))
          m.sector_angles_deg.push_back(angle);
      }
    m.uncertainty_deg = mean_and_error(m.sector_angles_deg)[1];
    return m;
  }

  BeverlooFit fit_beverloo(std::span<const double> orifice_diameters,
                           std::span<const double> mass_flow_rates, const double particle_diameter,
                           const double bulk_density, const double g)
  {
    if (orifice_diameters.size() != mass_flow_rates.size())
      throw dem::InvalidParameter("Beverloo fit: mass flow rates", double(mass_flow_rates.size()),
                                  "one per orifice (" + std::to_string(orifice_diameters.size()) +
                                    ")");
    if (orifice_diameters.size() < 2)
      throw dem::InvalidParameter("Beverloo fit: orifices", double(orifice_diameters.size()),
                                  ">= 2 orifice sizes");
    if (!(particle_diameter > 0.0))
      throw dem::InvalidParameter("Beverloo fit: particle diameter", particle_diameter, "> 0 m");
    if (!(bulk_density > 0.0))
      throw dem::InvalidParameter("Beverloo fit: bulk density", bulk_density, "> 0 kg/m^3");
    if (!(g > 0.0))
      throw dem::InvalidParameter("Beverloo fit: gravity", g, "> 0 m/s^2");
    const std::size_t n = orifice_diameters.size();
    Eigen::MatrixXd a(n, 2);
    Eigen::VectorXd y(n);
    for (std::size_t i = 0; i < n; ++i)
      {
        if (!(orifice_diameters[i] > 0.0))
          throw dem::InvalidParameter("Beverloo fit: orifice diameter", orifice_diameters[i],
                                      "> 0 m");
        if (!(mass_flow_rates[i] > 0.0))
          throw dem::InvalidParameter("Beverloo fit: mass flow rate", mass_flow_rates[i],
                                      "> 0 kg/s (an orifice that jams has no rate to fit)");
        a(Eigen::Index(i), 0) = orifice_diameters[i];
        a(Eigen::Index(i), 1) = 1.0;
        y[Eigen::Index(i)] = std::pow(mass_flow_rates[i], 0.4);
      }
    const Eigen::Vector2d c = a.colPivHouseholderQr().solve(y);
    const double s = c[0], q = c[1];
    if (!(s > 0.0))
      throw dem::InvalidParameter("Beverloo fit: slope of W^(2/5) against D", s,
                                  "> 0 (a rate that grows with the orifice)");
    BeverlooFit fit;
    const double scale = bulk_density * std::sqrt(g);
    fit.c = std::pow(s, 2.5) / scale;
    fit.k = -q / (s * particle_diameter);
    double rel = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      {
        const double w = fit.c * scale * std::pow(std::max(orifice_diameters[i] - fit.k * particle_diameter, 0.0), 2.5);
        rel += std::pow((w - mass_flow_rates[i]) / mass_flow_rates[i], 2);
      }
    fit.rms_relative = std::sqrt(rel / double(n));
    if (n > 2)
      {
        const Eigen::VectorXd res = y - a * c;
        const double sigma2 = res.squaredNorm() / double(n - 2);
        const Eigen::Matrix2d cov = sigma2 * (a.transpose() * a).inverse();
        fit.c_error = 2.5 * std::pow(s, 1.5) / scale * std::sqrt(cov(0, 0));
        const double dk_dq = -1.0 / (s * particle_diameter), dk_ds = q / (s * s * particle_diameter);
        fit.k_error = std::sqrt(std::max(0.0, dk_dq * dk_dq * cov(1, 1) + dk_ds * dk_ds * cov(0, 0) +
                                                 2.0 * dk_dq * dk_ds * cov(0, 1)));
      }
    return fit;
  }
  DischargeMeasurement measure_discharge(std::span<const double> times,
                                         std::span<const double> mass_flow, const double inventory,
                                         const DischargeSettings &settings)
  {
    if (times.size() != mass_flow.size())
      throw dem::InvalidParameter("discharge measurement: mass flow samples",
                                  double(mass_flow.size()),
                                  "one per time (" + std::to_string(times.size()) + ")");
    if (!(inventory > 0.0))
      throw dem::InvalidParameter("discharge measurement: inventory", inventory,
                                  "> 0 kg (the mass in the hopper at the start)");
    if (!(settings.start_fraction >= 0.0 && settings.start_fraction < settings.end_fraction))
      throw dem::InvalidParameter("discharge measurement: start fraction", settings.start_fraction,
                                  "0 <= start fraction < end fraction");
    if (!(settings.end_fraction <= 1.0))
      throw dem::InvalidParameter("discharge measurement: end fraction", settings.end_fraction,
                                  "start fraction < end fraction <= 1");
    if (!(settings.start_time >= 0.0))
      throw dem::InvalidParameter("discharge measurement: start time", settings.start_time, ">= 0 s");
    if (settings.blocks < 2)
      throw dem::InvalidParameter("discharge measurement: blocks", double(settings.blocks), ">= 2");
    const std::size_t n = times.size();
    for (std::size_t i = 1; i < n; ++i)
      if (!(times[i] > times[i - 1]))
        throw dem::InvalidParameter("discharge measurement: time of sample " + std::to_string(i),
                                    times[i], "> the previous sample's time (increasing)");
    DischargeMeasurement m;
    // Q(t_i) = Σ ½ (W_{j-1} + W_j)(t_j − t_{j-1}): the mass that passed the plane
    std::vector<double> q(n, 0.0);
    for (std::size_t i = 1; i < n; ++i)
      q[i] = q[i - 1] + 0.5 * (mass_flow[i - 1] + mass_flow[i]) * (times[i] - times[i - 1]);
    m.discharged_mass = n > 0 ? q.back() : 0.0;
    const double q_start = settings.start_fraction * inventory;
    const double q_end = settings.end_fraction * inventory;
    std::size_t first = n;
    for (std::size_t i = 0; i < n; ++i)
      if (q[i] >= q_start && times[i] >= settings.start_time)
        {
          first = i;
          break;
        }
    if (first + 1 >= n)
      throw dem::InvalidParameter("discharge measurement: discharged mass", m.discharged_mass,
                                  ">= start fraction x inventory = " + std::to_string(q_start) +
                                    " kg after the start time and before the record's end (a jammed orifice, or a run "
                                    "too short for a steady window)");
    std::size_t last = n - 1; // inclusive
    for (std::size_t i = first; i < n; ++i)
      if (q[i] >= q_end)
        {
          last = i;
          m.window_closed_by_fraction = true;
          break;
        }
    m.window_start = times[first];
    m.window_end = times[last];
    m.samples = last - first + 1;
    if (m.samples < 2 * std::size_t(settings.blocks))
      throw dem::InvalidParameter("discharge measurement: samples in the steady window",
                                  double(m.samples),
                                  ">= 2 per block (" + std::to_string(2 * settings.blocks) +
                                    "): sample the probe more often");
    for (unsigned int b = 0; b < settings.blocks; ++b)
      {
        const std::size_t lo = first + m.samples * b / settings.blocks;
        const std::size_t hi = first + m.samples * (b + 1) / settings.blocks;
        double sum = 0.0;
        for (std::size_t i = lo; i < hi; ++i)
          sum += mass_flow[i];
        m.block_rates.push_back(sum / double(hi - lo));
      }
    const std::array<double, 2> me = mean_and_error(m.block_rates);
    m.rate = me[0];
    m.uncertainty = me[1];
    // a trend of the block rates: the least-squares slope β over the block index, with its
    // standard error from the residuals (n − 2 degrees of freedom)
    const double nb = double(settings.blocks), xm = 0.5 * (nb - 1.0);
    double sxx = 0.0, sxy = 0.0;
    for (unsigned int b = 0; b < settings.blocks; ++b)
      {
        sxx += (b - xm) * (b - xm);
        sxy += (b - xm) * (m.block_rates[b] - m.rate);
      }
    const double beta = sxy / sxx;
    double rss = 0.0;
    for (unsigned int b = 0; b < settings.blocks; ++b)
      rss += std::pow(m.block_rates[b] - m.rate - beta * (b - xm), 2);
    const double beta_error = settings.blocks > 2 ? std::sqrt(rss / (nb - 2.0) / sxx) : 0.0;
    const double change = beta * (nb - 1.0);
    if (std::abs(beta) > 4.0 * beta_error && std::abs(change) > 0.05 * std::abs(m.rate))
      m.warnings.push_back("the rate drifts over the window by " +
                           std::to_string(100.0 * change / m.rate) + " % (first block " +
                           std::to_string(m.block_rates.front()) + " kg/s, last " +
                           std::to_string(m.block_rates.back()) +
                           " kg/s): not steady; narrow the window's fractions");
    return m;
  }
} // namespace calibration
