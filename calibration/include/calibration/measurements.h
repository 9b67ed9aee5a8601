#pragma once
/// @file
/// The measurement routines of the virtual experiments: what a process engineer reads off a
/// rotating drum, a poured pile and a hopper, computed from particle positions.

#include <dem/core/types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace calibration
{
  /// A rotating drum as the camera looking through its end wall sees it.
  struct DrumGeometry
  {
    dem::Vec3 centre = dem::Vec3::Zero(); ///< a point on the axis [m]
    dem::Vec3 axis = dem::Vec3::UnitY();  ///< direction of the axis (normalised on use)
    dem::Vec3 gravity = dem::Vec3(0.0, 0.0, -9.81); ///< [m/s²], not along the axis
    double radius = 0.1;        ///< inner radius [m], > 0
    double angular_speed = 1.0; ///< |ω| [rad/s], for the Froude number ω²R/g
  };

  /// The motion forms of the transverse bed motion (Mellmann, Powder Technol. 118, 2001).
  enum class DrumRegime
  {
    slumping,
    rolling,
    cascading,
    cataracting,
    centrifuging
  };
  std::string to_string(DrumRegime regime);

  /**
   * The drum's end view averaged over frames: each frame marks the pixels whose centre lies in
   * the projection of a sphere on the end plane (a disc of its radius), inside the drum. The
   * image spans [−R, R]² with x horizontal (across the axis) and y up (against gravity's part
   * across the axis), the axis at the origin.
   */
  class DrumImage
  {
  public:
    DrumImage(const DrumGeometry &geometry, unsigned int pixels = 200);
    /// One snapshot of the bed. Throws dem::InvalidParameter if the spans differ in length.
    void add_frame(std::span<const dem::Vec3> positions, std::span<const double> radii);
    std::size_t n_frames() const { return frames_.size(); }
    /// Mean radius of the spheres of all frames [m] (0 before the first).
    double mean_radius() const { return n_spheres_ > 0 ? radius_sum_ / double(n_spheres_) : 0.0; }
    unsigned int pixels() const { return pixels_; }
    double pixel_size() const { return 2.0 * geometry_.radius / pixels_; }
    const DrumGeometry &geometry() const { return geometry_; }
    /// Share of frames [first, last) in which pixel (i, j) (column i from x = −R, row j from
    /// y = −R) is covered, row-major by j.
    std::vector<double> occupancy(std::size_t first, std::size_t last) const;
    /// The end-plane coordinates (x, y) of a point [m].
    std::array<double, 2> project(const dem::Vec3 &p) const;

  private:
    DrumGeometry geometry_;
    unsigned int pixels_;
    dem::Vec3 ex_, ey_;
    std::vector<std::vector<std::uint8_t>> frames_;
    double radius_sum_ = 0.0;
    std::size_t n_spheres_ = 0;
  };

  /// What measure_drum() read off the averaged image.
  struct DrumMeasurement
  {
    double angle_deg = 0.0;        ///< dynamic angle of repose, from the whole average
    double uncertainty_deg = 0.0;  ///< standard error of the block averages' angles
    std::vector<double> block_angles_deg;
    double froude = 0.0;           ///< ω²R/g
    double shape_index = 0.0;      ///< RMS distance of the surface from its line, / R
    double mean_radius = 0.0;      ///< of the spheres imaged [m]
    DrumRegime regime = DrumRegime::rolling;
    std::vector<std::array<double, 2>> interface; ///< free surface y(x) [m], per pixel column
    std::array<double, 2> line = {0.0, 0.0};       ///< fit y = line[0] + line[1] x
    std::size_t frames = 0;
    std::vector<std::string> warnings;
  };

  /**
   * The dynamic angle of repose the camera method gives: occupancy averaged over all frames,
   * thresholded (occupied at ≥ threshold), the free surface y(x) as the top of the highest
   * occupied pixel of each column, and a least-squares line over the central `central_fraction`
   * of the surface's chord. The uncertainty is the standard error of the same angle measured
   * on `blocks` consecutive blocks of frames. The regime: by the Froude number (Mellmann's
   * limits: slumping below 1e-4 when the block angles swing by more than 2°, rolling up to
   * 1e-2 with a straight surface, cascading to 0.1 or with a curved surface (shape index above
   * 0.02 and the surface more than two mean sphere radii from its line, RMS: a coarse bed's
   * own roughness is not a curvature), cataracting to 1, centrifuging beyond); a warning for every regime but rolling,
   * where the paper (Fig. 7) warns that the angle of repose cannot be measured reliably.
   * Throws dem::InvalidParameter with no frames, a threshold outside (0, 1], a fraction outside
   * (0, 1], or no surface in the image.
   */
  DrumMeasurement measure_drum(const DrumImage &image, unsigned int blocks = 4,
                               double threshold = 0.5, double central_fraction = 0.6);

  /// What measure_pile() read off a heap.
  struct PileMeasurement
  {
    double angle_deg = 0.0;       ///< angle of repose of the flanks (all sectors together)
    double uncertainty_deg = 0.0; ///< standard error over the azimuthal sectors
    std::vector<double> sector_angles_deg;
    double height = 0.0;          ///< of the heap above the base [m]
    /// The surface profile: radius from the axis and height of the highest sphere top [m]
    /// per radial bin, all sectors together.
    std::vector<std::array<double, 2>> profile;
    std::array<double, 2> line = {0.0, 0.0}; ///< fit h = line[0] + line[1] ρ over the flanks
  };

  /// Settings of measure_pile().
  struct PileSettings
  {
    dem::Vec3 up = dem::Vec3::UnitZ(); ///< against gravity
    /// A point on the heap's axis at the height of its base (the floor).
    dem::Vec3 base = dem::Vec3::Zero();
    double bin_width = 0.0;    ///< radial bin [m]; 0: two mean diameters
    unsigned int sectors = 4;  ///< azimuthal sectors for the uncertainty
    double low = 0.2, high = 0.8; ///< the flank: heights between low·H and high·H
  };

  /**
   * The angle of repose of a heap: in radial bins about the axis, the height of the highest
   * sphere top; a least-squares line h(ρ) over the bins whose height lies between low·H and
   * high·H of the heap height H (the flank, away from the rounded top and the foot);
   * angle = atan(−slope). Per azimuthal sector the same fit gives the spread. Throws
   * dem::InvalidParameter for mismatched spans, fewer than 10 spheres, or too few flank bins.
   */
  PileMeasurement measure_pile(std::span<const dem::Vec3> positions, std::span<const double> radii,
                               const PileSettings &settings = {});

  /// Beverloo's law W = C ρ_b √g (D − k d)^{5/2} fitted to hopper discharge rates.
  struct BeverlooFit
  {
    double c = 0.0, k = 0.0;             ///< the law's constants
    double c_error = 0.0, k_error = 0.0; ///< standard errors (0 with 2 orifices)
    double rms_relative = 0.0;           ///< RMS of (W_fit − W)/W over the data
  };

  /**
   * Fits C and k: W^{2/5} = s (D − k d) is linear in the orifice diameter D, so a straight line
   * through (D, W^{2/5}) gives s = (C ρ_b √g)^{2/5} and k = −intercept/(s d), with the standard
   * errors from the line's covariance (delta method). Throws dem::InvalidParameter for fewer
   * than two orifices, mismatched spans, non-positive rates, diameters or densities.
   */
  BeverlooFit fit_beverloo(std::span<const double> orifice_diameters,
                           std::span<const double> mass_flow_rates, double particle_diameter,
                           double bulk_density, double g = 9.81);

  /// Settings of measure_discharge(): the steady window and its blocks.
  struct DischargeSettings
  {
    /// The window opens when this share of the inventory has passed the plane (the start
    /// transient: the fill settling and the flow setting up before it), 0 <= start < end.
    double start_fraction = 0.2;
    /// ... and not before this time [s], >= 0: a fill that starts with the orifice open
    /// collapses onto the floor first, and a large orifice passes its start fraction during the
    /// collapse.
    double start_time = 0.0;
    /// It closes when this share has passed (or at the record's end, if earlier): a
    /// flat-bottomed hopper's rate falls once the bed is shallower than about its orifice,
    /// start < end <= 1.
    double end_fraction = 0.7;
    unsigned int blocks = 5; ///< block averages over the window, >= 2
  };

  /// What measure_discharge() read off a mass-flow record.
  struct DischargeMeasurement
  {
    double rate = 0.0;        ///< steady discharge rate W: the mean of the block rates [kg/s]
    double uncertainty = 0.0; ///< standard error of the block rates [kg/s]
    std::vector<double> block_rates;       ///< [kg/s]
    double window_start = 0.0, window_end = 0.0; ///< the steady window [s]
    bool window_closed_by_fraction = false; ///< false: the record ended before end_fraction
    double discharged_mass = 0.0;  ///< ∫ W dt over the whole record (trapezoidal) [kg]
    std::size_t samples = 0;       ///< samples inside the window
    std::vector<std::string> warnings;
  };

  /**
   * The steady discharge rate of a hopper from the mass flow W(t_i) through a plane below its
   * orifice (a `mass_flow` probe's rows). The discharged mass Q(t) = ∫ W dt (trapezoidal rule)
   * sets the steady window: from Q = start_fraction·inventory (or t = start_time if later) to
   * Q = end_fraction·inventory (or the last sample). The window's samples are cut into `blocks` consecutive blocks of equal
   * count; the rate is the mean of the block means and its uncertainty their standard error
   * s/√n (block averaging: blocks longer than the flow's correlation time make the block means
   * independent). A warning when the block rates have a trend (a least-squares slope over the block index
   * beyond four of its standard errors: with 5 blocks a steady rate's noise
   * passes that in 2.8 % of records, P(|t₃| > 4)) that changes the rate by more than 5 % over the window
   * (a rate that is not steady). Throws dem::InvalidParameter for spans of different
   * length, times not increasing, a non-positive inventory, settings out of range, a record that
   * never reaches start_fraction of the inventory or start_time (a jammed orifice or too short a run), or
   * fewer than two samples per block.
   */
  DischargeMeasurement measure_discharge(std::span<const double> times,
                                         std::span<const double> mass_flow, double inventory,
                                         const DischargeSettings &settings = {});
} // namespace calibration
