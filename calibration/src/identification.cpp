#include <calibration/identification.h>

#include <dem/core/error.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace calibration
{
  std::vector<Segment> iso_line(const ResponseSurface &surface, const double level,
                                const unsigned int resolution)
  {
    const unsigned int n = std::max(resolution, 1u);
    const ParameterBox &box = surface.box();
    auto at = [&](const unsigned int i, const unsigned int j) -> Point {
      return {box.lower[0] + (box.upper[0] - box.lower[0]) * double(i) / n,
              box.lower[1] + (box.upper[1] - box.lower[1]) * double(j) / n};
    };
    std::vector<double> f((n + 1) * (n + 1));
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        f[j * (n + 1) + i] = surface(at(i, j)) - level;
    auto value = [&](const unsigned int i, const unsigned int j) { return f[j * (n + 1) + i]; };
    // the crossing on the edge from corner p (value fp) to corner q (value fq)
    auto cross = [](const Point &p, const Point &q, const double fp, const double fq) -> Point {
      const double t = fp / (fp - fq);
      return {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])};
    };
    std::vector<Segment> out;
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          // corners counter-clockwise: 0 (i, j), 1 (i+1, j), 2 (i+1, j+1), 3 (i, j+1)
          const std::array<Point, 4> c = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
          const std::array<double, 4> v = {value(i, j), value(i + 1, j), value(i + 1, j + 1),
                                           value(i, j + 1)};
          std::array<Point, 4> hit;
          unsigned int k = 0;
          for (unsigned int e = 0; e < 4; ++e)
            {
              const double a = v[e], b = v[(e + 1) % 4];
              if ((a < 0.0) != (b < 0.0))
                {
                  hit[k++] = cross(c[e], c[(e + 1) % 4], a, b);
                }
            }
          if (k == 2)
            out.push_back({hit[0], hit[1]});
          else if (k == 4)
            {
              // a saddle: the centre's sign says which corners the level set separates
              const double centre = 0.25 * (v[0] + v[1] + v[2] + v[3]);
              // hits are on edges 0, 1, 2, 3 in order; corner q sits between edges q − 1 and q.
              // With the centre on corner 1's side, corners 1 and 3 connect through it and the
              // line cuts off corners 0 and 2; otherwise it cuts off corners 1 and 3
              if ((centre < 0.0) == (v[1] < 0.0))
                {
                  out.push_back({hit[0], hit[3]});
                  out.push_back({hit[1], hit[2]});
                }
              else
                {
                  out.push_back({hit[0], hit[1]});
                  out.push_back({hit[2], hit[3]});
                }
            }
        }
    return out;
  }

  namespace
  {
    /// Residuals r_k = (f_k(p) − t_k)/tol_k for Eigen's Levenberg–Marquardt, in parameters
    /// scaled to the unit box (so that both parameters weigh alike).
    struct Misfit
    {
      std::span<const ResponseSurface> surfaces;
      std::span<const Target> targets;
      ParameterBox box;
      using Scalar = double;
      using InputType = Eigen::VectorXd;
      using ValueType = Eigen::VectorXd;
      using JacobianType = Eigen::MatrixXd;
      enum
      {
        InputsAtCompileTime = Eigen::Dynamic,
        ValuesAtCompileTime = Eigen::Dynamic
      };
      int inputs() const { return 2; }
      // at least as many residuals as unknowns (MINPACK's requirement): a zero pads one target
      int values() const { return std::max<int>(2, int(targets.size())); }
      Point unscale(const Eigen::VectorXd &s) const
      {
        return {box.lower[0] + s[0] * (box.upper[0] - box.lower[0]),
                box.lower[1] + s[1] * (box.upper[1] - box.lower[1])};
      }
      int operator()(const Eigen::VectorXd &s, Eigen::VectorXd &r) const
      {
        r.setZero(values());
        const Point p = unscale(s);
        for (std::size_t k = 0; k < targets.size(); ++k)
          r[Eigen::Index(k)] = (surfaces[k](p) - targets[k].value) / targets[k].tolerance;
        return 0;
      }
      int df(const Eigen::VectorXd &s, Eigen::MatrixXd &j) const
      {
        j.setZero(values(), 2);
        const Point p = unscale(s);
        for (std::size_t k = 0; k < targets.size(); ++k)
          {
            const Point g = surfaces[k].gradient(p);
            for (unsigned int q = 0; q < 2; ++q)
              j(Eigen::Index(k), q) = g[q] * (box.upper[q] - box.lower[q]) / targets[k].tolerance;
          }
        return 0;
      }
    };
  } // namespace

  Identification identify(std::span<const ResponseSurface> surfaces,
                          std::span<const Target> given, const IdentificationSettings &settings)
  {
    // the targets as judged: tolerances widened by the surfaces' own error
    std::vector<Target> judged(given.begin(), given.end());
    if (settings.include_surface_error && surfaces.size() == judged.size())
      for (std::size_t k = 0; k < judged.size(); ++k)
        judged[k].tolerance = std::hypot(judged[k].tolerance, surfaces[k].loo_rms());
    const std::span<const Target> targets(judged);
    if (surfaces.empty() || surfaces.size() != targets.size())
      throw dem::InvalidParameter("identification: targets", double(targets.size()),
                                  "one target per response surface (" +
                                    std::to_string(surfaces.size()) + " surfaces), at least one");
    const ParameterBox &box = surfaces[0].box();
    for (std::size_t k = 0; k < targets.size(); ++k)
      {
        if (!(given[k].tolerance > 0.0) || !std::isfinite(given[k].tolerance))
          throw dem::InvalidParameter("identification: tolerance of target " +
                                        given[k].quantity,
                                      given[k].tolerance, "> 0, finite");
        if (!std::isfinite(targets[k].value))
          throw dem::InvalidParameter("identification: target " + targets[k].quantity,
                                      targets[k].value, "a finite number");
        const ParameterBox &b = surfaces[k].box();
        if (b.lower != box.lower || b.upper != box.upper)
          throw dem::InvalidParameter("identification: box of " + surfaces[k].quantity(),
                                      "every surface must span the same box of parameters");
      }

    Identification id;
    for (const Target &t : targets)
      id.effective_tolerance.push_back(t.tolerance);
    const unsigned int n = std::max(settings.resolution, 2u);
    id.single_valleys.resize(targets.size());
    const Misfit misfit{surfaces, targets, box};
    double best = std::numeric_limits<double>::infinity();
    Eigen::VectorXd start(2), r;
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          Eigen::VectorXd s(2);
          s << double(i) / (n - 1), double(j) / (n - 1);
          misfit(s, r);
          const Point p = misfit.unscale(s);
          bool all = true;
          for (std::size_t k = 0; k < targets.size(); ++k)
            {
              const bool met = std::abs(r[Eigen::Index(k)]) <= 1.0;
              if (met)
                id.single_valleys[k].push_back(p);
              all = all && met;
            }
          if (all)
            id.valley.push_back(p);
          if (r.squaredNorm() < best)
            {
              best = r.squaredNorm();
              start = s;
            }
        }

    // polish from the best grid point; a step out of the box keeps the grid point
    Eigen::VectorXd s = start;
    Misfit functor = misfit;
    Eigen::LevenbergMarquardt<Misfit> lm(functor);
    lm.minimize(s);
    Eigen::VectorXd r_polished;
    misfit(s, r_polished);
    if (!(s.allFinite() && s.minCoeff() >= 0.0 && s.maxCoeff() <= 1.0 &&
          r_polished.squaredNorm() <= best))
      s = start;
    id.pair = misfit.unscale(s);
    misfit(s, r);
    id.targets_met = true;
    for (std::size_t k = 0; k < targets.size(); ++k)
      {
        id.misfit.push_back(r[Eigen::Index(k)]);
        id.targets_met = id.targets_met && std::abs(r[Eigen::Index(k)]) <= 1.0;
      }

    // the valley's extent
    if (!id.valley.empty())
      for (unsigned int q = 0; q < 2; ++q)
        {
          auto [lo, hi] = std::minmax_element(id.valley.begin(), id.valley.end(),
                                              [q](const Point &a, const Point &b) { return a[q] < b[q]; });
          id.valley_range[q] = {(*lo)[q], (*hi)[q]};
        }

    std::ostringstream w;
    w.precision(3);
    if (targets.size() == 1)
      w << "one experiment (" << targets[0].quantity << ") determines no pair: every pair on its "
        << "iso-line meets the target; add a second experiment";
    else
      {
        // crossing angle of the first two iso-lines in box-scaled parameters
        Eigen::MatrixXd jac;
        misfit.df(s, jac);
        const Eigen::Vector2d g0 = jac.row(0).transpose(), g1 = jac.row(1).transpose();
        const double sine = std::abs(g0.x() * g1.y() - g0.y() * g1.x()) / (g0.norm() * g1.norm());
        id.crossing_angle_deg = std::isfinite(sine) ?
                                  std::asin(std::min(sine, 1.0)) * 180.0 / std::numbers::pi :
                                  0.0;
        id.ill_conditioned = !(id.crossing_angle_deg >= settings.min_crossing_angle_deg);
        if (id.ill_conditioned)
          w << "the iso-lines of " << targets[0].quantity << " and " << targets[1].quantity
            << " cross at " << id.crossing_angle_deg << " deg (below "
            << settings.min_crossing_angle_deg << "): the pair is ill-determined along them; "
            << "choose an experiment that responds differently to the two parameters";
      }
    if (!w.str().empty())
      id.warnings.push_back(w.str());
    if (!id.targets_met)
      {
        std::ostringstream m;
        m.precision(3);
        m << "no pair in the box meets every target within its tolerance (misfits";
        for (const double x : id.misfit)
          m << ' ' << x;
        m << " tolerances): widen the box or check the targets";
        id.warnings.push_back(m.str());
      }
    return id;
  }

  PairShift pair_shift(std::span<const ResponseSurface> surfaces, std::span<const Target> targets,
                       const Identification &reference, const Point &pair)
  {
    if (surfaces.empty() || surfaces.size() != targets.size() ||
        reference.effective_tolerance.size() != targets.size())
      throw dem::InvalidParameter("pair shift: targets", double(targets.size()),
                                  "one target and one judged tolerance per surface (" +
                                      std::to_string(surfaces.size()) + " surfaces), at least one");
    if (!std::isfinite(pair[0]) || !std::isfinite(pair[1]))
      throw dem::InvalidParameter("pair shift: pair", std::isfinite(pair[0]) ? pair[1] : pair[0],
                                  "a finite point");
    PairShift s;
    for (unsigned int q = 0; q < 2; ++q)
      {
        s.shift[q] = pair[q] - reference.pair[q];
        const double extent = reference.valley_range[q][1] - reference.valley_range[q][0];
        s.relative[q] = !reference.valley.empty() && extent > 0.0
                            ? s.shift[q] / extent
                            : std::numeric_limits<double>::quiet_NaN();
      }
    s.inside_valley = true;
    for (std::size_t k = 0; k < targets.size(); ++k)
      s.inside_valley = s.inside_valley && std::abs(surfaces[k](pair) - targets[k].value) <=
                                               reference.effective_tolerance[k];
    return s;
  }
} // namespace calibration
