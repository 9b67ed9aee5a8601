#pragma once
/// @file
/// A smooth response surface of one measured quantity over two parameters (FRIC and FRICR, or
/// any pair), fitted to the runs of a sweep.

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace calibration
{
  /// A point of the parameter plane, (p₀, p₁) in the parameters' own units.
  using Point = std::array<double, 2>;

  /// The rectangle of the parameter plane a sweep samples; `names` label reports and plots.
  struct ParameterBox
  {
    Point lower = {0.0, 0.0}, upper = {1.0, 1.0};
    std::array<std::string, 2> names = {"p0", "p1"};
  };

  /// One run of a sweep: where it was, and what it measured (with its uncertainty, 0 if none).
  struct Sample
  {
    Point p = {0.0, 0.0};
    double value = 0.0;
    double uncertainty = 0.0;
  };

  /**
   * A least-squares polynomial of total degree d in the two parameters, each mapped linearly to
   * [−1, 1] over the box (monomials u^a v^b, a + b ≤ d, solved by Householder QR). The degree is
   * the one of 1 … max_degree with the smallest leave-one-out (PRESS) residual, among those with
   * at least two samples more than terms; ties go to the lower degree. The leave-one-out
   * residual, e_i / (1 − h_ii) from the hat matrix, is the surface's honest error between the
   * samples: a fit that merely interpolates noise has a large one.
   *
   * Throws dem::InvalidParameter for fewer than 5 samples (a plane needs 3 plus 2 to judge it),
   * a sample outside the box, a non-finite value, or an empty box.
   */
  class ResponseSurface
  {
  public:
    ResponseSurface(std::span<const Sample> samples, const ParameterBox &box,
                    unsigned int max_degree = 3, std::string quantity = "value");

    /// The surface at p.
    double operator()(const Point &p) const;
    /// ∂f/∂p₀, ∂f/∂p₁ at p (in the parameters' units).
    Point gradient(const Point &p) const;

    unsigned int degree() const { return degree_; }
    /// RMS of the fit's residuals at the samples.
    double residual_rms() const { return residual_rms_; }
    /// RMS of the leave-one-out residuals.
    double loo_rms() const { return loo_rms_; }
    const ParameterBox &box() const { return box_; }
    const std::string &quantity() const { return quantity_; }
    std::size_t n_samples() const { return n_samples_; }

  private:
    ParameterBox box_;
    std::string quantity_;
    unsigned int degree_ = 1;
    std::vector<std::array<unsigned int, 2>> exponents_;
    std::vector<double> coefficients_;
    double residual_rms_ = 0.0, loo_rms_ = 0.0;
    std::size_t n_samples_ = 0;
    std::array<double, 2> scaled(const Point &p) const;
  };
} // namespace calibration
