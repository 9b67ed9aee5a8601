#include <calibration/response_surface.h>

#include <dem/core/error.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <string>

namespace calibration
{
  namespace
  {
    std::vector<std::array<unsigned int, 2>> monomials(const unsigned int degree)
    {
      std::vector<std::array<unsigned int, 2>> e;
      for (unsigned int d = 0; d <= degree; ++d)
        for (unsigned int a = d + 1; a-- > 0;)
          e.push_back({a, d - a});
      return e;
    }

    double power(const double x, const unsigned int n)
    {
      double y = 1.0;
      for (unsigned int k = 0; k < n; ++k)
        y *= x;
      return y;
    }
  } // namespace

  std::array<double, 2> ResponseSurface::scaled(const Point &p) const
  {
    std::array<double, 2> u;
    for (unsigned int k = 0; k < 2; ++k)
      u[k] = 2.0 * (p[k] - box_.lower[k]) / (box_.upper[k] - box_.lower[k]) - 1.0;
    return u;
  }

  ResponseSurface::ResponseSurface(std::span<const Sample> samples, const ParameterBox &box,
                                   const unsigned int max_degree, std::string quantity)
    : box_(box), quantity_(std::move(quantity)), n_samples_(samples.size())
  {
    const std::string what = "response surface of " + quantity_;
    for (unsigned int k = 0; k < 2; ++k)
      if (!(box.upper[k] > box.lower[k]) || !std::isfinite(box.upper[k] - box.lower[k]))
        throw dem::InvalidParameter(what + ": range of " + box.names[k], box.upper[k],
                                    "upper > lower, both finite (lower " +
                                      std::to_string(box.lower[k]) + ")");
    if (samples.size() < 5)
      throw dem::InvalidParameter(what + ": number of runs", double(samples.size()),
                                  ">= 5 (a plane needs 3, and 2 more to judge it)");
    for (const Sample &s : samples)
      {
        if (!std::isfinite(s.value))
          throw dem::InvalidParameter(what + ": measured value", s.value, "a finite number");
        for (unsigned int k = 0; k < 2; ++k)
          {
            const double slack = 1e-12 * (box.upper[k] - box.lower[k]);
            if (!(s.p[k] >= box.lower[k] - slack && s.p[k] <= box.upper[k] + slack))
              throw dem::InvalidParameter(what + ": " + box.names[k] + " of a run", s.p[k],
                                          "inside the box [" + std::to_string(box.lower[k]) +
                                            ", " + std::to_string(box.upper[k]) + "]");
          }
      }

    const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
    Eigen::VectorXd y(n);
    for (Eigen::Index i = 0; i < n; ++i)
      y[i] = samples[i].value;
    const double y_scale = y.cwiseAbs().maxCoeff();
    double best_loo = std::numeric_limits<double>::infinity();
    for (unsigned int d = 1; d <= std::max(max_degree, 1u); ++d)
      {
        const std::vector<std::array<unsigned int, 2>> e = monomials(d);
        const Eigen::Index m = static_cast<Eigen::Index>(e.size());
        if (n < m + 2)
          break;
        Eigen::MatrixXd a(n, m);
        for (Eigen::Index i = 0; i < n; ++i)
          {
            const std::array<double, 2> u = scaled(samples[i].p);
            for (Eigen::Index j = 0; j < m; ++j)
              a(i, j) = power(u[0], e[j][0]) * power(u[1], e[j][1]);
          }
        const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
        if (qr.rank() < m)
          continue; // the design does not determine this degree
        const Eigen::VectorXd c = qr.solve(y);
        const Eigen::VectorXd residual = y - a * c;
        // h_ii = |row i of the thin Q|²
        const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, m);
        double press = 0.0;
        bool defined = true;
        for (Eigen::Index i = 0; i < n; ++i)
          {
            const double h = q.row(i).squaredNorm();
            if (!(1.0 - h > 1e-10))
              {
                defined = false; // a run the fit passes through whatever its value
                break;
              }
            press += std::pow(residual[i] / (1.0 - h), 2);
          }
        if (!defined)
          continue;
        const double loo = std::sqrt(press / double(n));
        // a higher degree must do clearly better (1 %, and beyond round-off) to be taken
        if (loo < best_loo * (1.0 - 1e-2) - 1e-12 * y_scale || exponents_.empty())
          {
            best_loo = loo;
            degree_ = d;
            exponents_ = e;
            coefficients_.assign(c.data(), c.data() + c.size());
            residual_rms_ = std::sqrt(residual.squaredNorm() / double(n));
            loo_rms_ = loo;
          }
      }
    if (exponents_.empty())
      throw dem::InvalidParameter(what + ": design of the runs", double(samples.size()),
                                  "runs that span both parameters (not all on one line)");
  }

  double ResponseSurface::operator()(const Point &p) const
  {
    const std::array<double, 2> u = scaled(p);
    double f = 0.0;
    for (std::size_t j = 0; j < exponents_.size(); ++j)
      f += coefficients_[j] * power(u[0], exponents_[j][0]) * power(u[1], exponents_[j][1]);
    return f;
  }

  Point ResponseSurface::gradient(const Point &p) const
  {
    const std::array<double, 2> u = scaled(p);
    Point g = {0.0, 0.0};
    for (std::size_t j = 0; j < exponents_.size(); ++j)
      {
        const unsigned int a = exponents_[j][0], b = exponents_[j][1];
        if (a > 0)
          g[0] += coefficients_[j] * a * power(u[0], a - 1) * power(u[1], b);
        if (b > 0)
          g[1] += coefficients_[j] * b * power(u[0], a) * power(u[1], b - 1);
      }
    for (unsigned int k = 0; k < 2; ++k)
      g[k] *= 2.0 / (box_.upper[k] - box_.lower[k]); // du/dp
    return g;
  }
} // namespace calibration
