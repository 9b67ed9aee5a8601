#pragma once
/// @file
/// The conveyor scene file (`conveyor.prm`): what it holds, and its reader. Plain C++: deal.II's
/// ParameterHandler is used inside conveyor_parameters.cc only.

#include <dem/core/types.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace conveyor
{
  /// The belt: a rubber-covered fabric belt, an FE strip from the tail pulley (x = 0) to the
  /// head pulley (x = length), its top surface at z = 0, centred on y = 0.
  struct Belt
  {
    double length = 3.0;           ///< tail to head pulley [m]
    double width = 0.5;            ///< [m]
    double thickness = 0.01;       ///< [m]
    double youngs_modulus = 4e7;   ///< effective E of the carcass and covers [Pa]
    double poisson_ratio = 0.3;    ///< [-]
    double density = 1100.0;       ///< [kg/m³]
    double pretension = 900.0;     ///< total belt tension T [N], S₀_xx = T/(width·thickness)
    double speed = 2.0;            ///< belt speed U along +x [m/s]
    unsigned int cells_along = 60; ///< FE cells along x
    unsigned int cells_across = 3;  ///< FE cells along y (one through the thickness)
    unsigned int degree = 2;       ///< FE_Q degree, 1 or 2
    double damping_ratio = 0.2;    ///< ζ of the first span mode, by mass-proportional damping
  };

  /// Carrying idlers: each a strip of the belt's bottom face held in z (rollers let it slide).
  struct Idlers
  {
    std::vector<double> positions{1.0, 2.0}; ///< x of each idler [m], inside (0, length)
    double contact_width = 0.05;             ///< width of the supported strip [m]
  };

  /// The feed: a chute's outflow, an inlet rectangle pouring at a mass rate.
  struct Feed
  {
    dem::Vec3 inlet_centre{0.4, 0.0, 0.25}; ///< [m]
    double inlet_length = 0.2;              ///< along x [m]
    double inlet_width = 0.16;              ///< along y [m]
    double mass_rate = 8.0;                 ///< [kg/s]
    dem::Vec3 velocity{0.5, 0.0, -1.0};     ///< leaving the inlet [m/s]
    double start = 0.3;                     ///< [s]: the belt settles under its own weight first
    double stop = 1e30;                     ///< [s]
  };

  /// Skirt boards and the back plate of the loading zone (rigid planes).
  struct Skirts
  {
    double length = 1.0; ///< from the tail along x [m]
    double gap = 0.3;    ///< distance between the two boards [m]
    double height = 0.25; ///< above the belt [m]
  };

  /// The gravel, coarse-grained (paper, Sec. 2: the coarse sphere takes the bulk density).
  struct Gravel
  {
    double grain_radius = 0.004;  ///< radius of the real grains the coarse spheres stand for [m]
    double radius = 0.012;        ///< mean radius of the coarse spheres [m]
    double radius_spread = 0.1;   ///< radii uniform in radius·(1 ± spread) [-], 0 ≤ s < 1
    double density = 1600.0;      ///< bulk density ρ_bulk [kg/m³]
    double youngs_modulus = 1e9;  ///< E of the bulk, as calibrated [Pa]
    double poisson_ratio = 0.3;   ///< [-]
  };

  /// `*CONTROL_DISCRETE_ELEMENT` for the gravel, and the friction against belt and skirts.
  struct Contact
  {
    double ndamp = 0.3, tdamp = 0.3, fric = 0.6, fricr = 0.05, normk = 0.01,
           sheark = 2.0 / 7.0;
    double belt_fric = 0.7;  ///< gravel on the rubber cover
    double skirt_fric = 0.3; ///< gravel on the steel skirt boards
  };

  /// The run.
  struct Run
  {
    double end_time = 2.6;                 ///< [s]
    double dem_time_step_fraction = 0.1;   ///< of the DEM critical step
    double structure_step_fraction = 0.9;  ///< of the belt's stable step
    double flow_section = 2.5;             ///< x where the mass flow is counted [m]
    double outlet_depth = 0.3;             ///< particles this far below the belt are removed [m]
  };

  /// What is written.
  struct Output
  {
    std::filesystem::path directory = "output/10_conveyor_belt";
    double vtu_interval = 0.05;  ///< [s]
    double csv_interval = 0.005; ///< [s]
  };

  struct Parameters
  {
    Belt belt;
    Idlers idlers;
    Feed feed;
    Skirts skirts;
    Gravel gravel;
    Contact contact;
    Run run;
    Output output;
  };

  /// A bad scene file: the message names file, line, entry, value and valid range.
  struct InputError : std::runtime_error
  {
    using std::runtime_error::runtime_error;
  };

  /// Reads `file` (ParameterHandler `.prm` syntax; every entry has the default above). Throws
  /// InputError for a missing file, a syntax error, an unknown entry or a value out of range.
  Parameters read_parameters(const std::filesystem::path &file);

  /// The file with every entry at its default, documented.
  void print_parameters(std::ostream &out);
} // namespace conveyor
