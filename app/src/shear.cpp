#include <app/hopper.h>
#include <app/input_error.h>
#include <app/output.h>
#include <app/prm_text.h>
#include <app/scene_builder.h>
#include <app/shear.h>

#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/normal/linear_lsdyna.h>
#include <dem/materials/material.h>

#include "run_jobs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace app
{
  namespace
  {
    namespace fs = std::filesystem;

    using runs::format;

    /// The walls of shear_scene(), in order: lower half 1–6, upper half 7–11, the plate 12.
    const char *const wall_names[12] = {
        "bottom",     "lower_left",  "lower_right", "lower_front", "lower_back",   "lower_flange",
        "upper_left", "upper_right", "upper_front", "upper_back",  "upper_flange", "plate"};
    constexpr std::size_t n_lower = 6;

    struct Config : runs::ExperimentHead // seeds: replicates per normal stress
    {
      ShearSpec spec;
    };

    Config read_config(const fs::path &file)
    {
      const std::string h = "Shear/";
      const PrmConfig t(
          file, {"Shear"},
          runs::experiment_entries("Shear", {"Normal stresses", "Length", "Depth", "Shear plane",
                                             "Fill height", "Particles", "Consolidation time",
                                             "Shear speed", "Shear displacement", "Ramp time",
                                             "Servo mass factor", "Servo speed", "Probe interval",
                                             "VTU interval", "Residual share", "Smoothing"}));
      const std::string name = file.string();
      Config cfg;
      static_cast<runs::ExperimentHead &>(cfg) =
          runs::read_experiment_head(t, "Shear", "output/shear");
      ShearSpec &s = cfg.spec;
      s.source = name;
      if (!t.text(h + "Normal stresses").empty())
        s.normal_stresses =
            t.numbers(h + "Normal stresses", "normal stresses > 0 [Pa], comma-separated");
      if (s.normal_stresses.size() < 2)
        throw InputError(name, t.line(h + "Normal stresses"), h + "Normal stresses",
                         t.text(h + "Normal stresses"),
                         "one normal stress: a friction angle needs two",
                         "at least two normal stresses > 0 [Pa]");
      std::set<double> distinct;
      for (const double p : s.normal_stresses)
        {
          if (!(p > 0.0) || !(p < 1e12))
            throw InputError(name, t.line(h + "Normal stresses"), h + "Normal stresses", format(p),
                             "not a normal stress", "0 < normal stress < 1e12 [Pa]");
          if (!distinct.insert(p).second)
            throw InputError(name, t.line(h + "Normal stresses"), h + "Normal stresses", format(p),
                             "given twice", "distinct normal stresses");
        }
      s.length = t.number(h + "Length", 0.06, 1e-6, 1e3, "0 < Length [m]");
      s.depth = t.number(h + "Depth", 0.06, 1e-6, 1e3, "0 < Depth [m]");
      s.fill_height = t.number(h + "Fill height", 0.06, 1e-6, 1e3, "0 < Fill height [m]");
      s.shear_plane =
          t.number(h + "Shear plane", 0.015, 1e-6, 1e3, "0 < Shear plane < Fill height [m]");
      if (!(s.shear_plane < s.fill_height))
        throw InputError(name, t.line(h + "Shear plane"), h + "Shear plane", format(s.shear_plane),
                         "not below the Fill height",
                         "0 < Shear plane < Fill height = " + format(s.fill_height) + " m");
      s.particles =
          (unsigned long)(t.integer(h + "Particles", 2000, 50, 1e7, "50 <= Particles <= 1e7"));
      s.consolidation_time =
          t.number(h + "Consolidation time", 0.3, 1e-9, 1e4, "0 < Consolidation time [s]");
      s.shear_speed = t.number(h + "Shear speed", 0.005, 1e-9, 1e3, "0 < Shear speed [m/s]");
      s.shear_displacement = t.number(h + "Shear displacement", 0.006, 1e-9, 1e3,
                                      "0 < Shear displacement <= Length / 4 [m]");
      if (!(s.shear_displacement <= 0.25 * s.length))
        throw InputError(name, t.line(h + "Shear displacement"), h + "Shear displacement",
                         format(s.shear_displacement), "more than a quarter of the Length",
                         "0 < Shear displacement <= Length / 4 = " + format(0.25 * s.length) +
                             " m");
      s.ramp_time = t.number(h + "Ramp time", 0.02, 0.0, 1e4, "0 <= Ramp time [s]");
      s.servo_mass_factor =
          t.number(h + "Servo mass factor", 0.1, 1e-6, 1e6, "0 < Servo mass factor");
      s.servo_speed = t.number(h + "Servo speed", 0.0, 0.0, 1e6,
                               "0 <= Servo speed [m/s] (0: 40 x Shear speed)");
      s.probe_interval = (unsigned long)(t.integer(h + "Probe interval", 50, 1, 1e9,
                                                   "1 <= Probe interval [steps]"));
      s.vtu_interval = t.number(h + "VTU interval", 0.0, 0.0, 1e4, "0 <= VTU interval [s]");
      s.measure.residual_share =
          t.number(h + "Residual share", 0.2, 1e-6, 1.0, "0 < Residual share <= 1");
      s.measure.smoothing = runs::read_smoothing(t, "Shear", 5);
      return cfg;
    }

    /// τ/σ and the height change against the displacement per normal stress, and τ against σ
    /// with the Mohr–Coulomb lines, by gnuplot; a warning when it fails.
    void write_plot(const fs::path &dir, const std::vector<ShearRun> &runs,
                    const calibration::MohrCoulombFit &peak,
                    const calibration::MohrCoulombFit &residual, std::ostream &log)
    {
      {
        std::ofstream data(dir / "shear.dat");
        for (const ShearRun &r : runs)
          {
            const double h0 = r.record.front().height;
            for (const calibration::ShearSample &s : r.record)
              data << 1e3 * s.displacement << ' ' << s.shear_stress / s.normal_stress << ' '
                   << 1e3 * (s.height - h0) << '\n';
            data << "\n\n";
          }
        std::ofstream points(dir / "shear_strength.dat");
        for (const ShearRun &r : runs)
          points << r.measurement.mean_normal_stress << ' ' << r.measurement.peak_shear_stress
                 << ' ' << r.measurement.residual_shear_stress << '\n';
      }
      double sigma_max = 0.0;
      for (const ShearRun &r : runs)
        sigma_max = std::max(sigma_max, r.measurement.mean_normal_stress);
      std::ofstream gp(dir / "shear.gp");
      gp << "set terminal pngcairo size 1500,500 noenhanced\nset output 'shear.png'\n"
         << "set multiplot layout 1,3\nset grid\nset key bottom right\n"
         << "set xlabel 'shear displacement [mm]'\nset ylabel 'tau / sigma'\n"
         << "set title 'stress ratio'\nplot ";
      for (std::size_t k = 0; k < runs.size(); ++k)
        gp << (k ? ", " : "") << "'shear.dat' index " << k << " using 1:2 with lines lw 2 title "
           << "'sigma_n = " << format(runs[k].normal_stress) << " Pa'";
      gp << "\nset ylabel 'height change [mm] (dilation > 0)'\nset title 'dilation'\nplot ";
      for (std::size_t k = 0; k < runs.size(); ++k)
        gp << (k ? ", " : "") << "'shear.dat' index " << k << " using 1:3 with lines lw 2 title "
           << "'sigma_n = " << format(runs[k].normal_stress) << " Pa'";
      gp << "\nset key top left\nset xlabel 'normal stress [Pa]'\nset ylabel 'shear stress [Pa]'\n"
         << "set title 'Mohr-Coulomb: peak phi = " << format(peak.friction_angle, "%.1f")
         << " deg, residual " << format(residual.friction_angle, "%.1f") << " deg'\n"
         << "set xrange [0:" << 1.1 * sigma_max << "]\nset yrange [0:*]\n"
         << "plot 'shear_strength.dat' using 1:2 with points pt 7 ps 1.5 title 'peak', "
         << peak.cohesion << " + " << peak.slope << " * x with lines title 'peak line', "
         << "'shear_strength.dat' using 1:3 with points pt 5 ps 1.5 title 'residual', "
         << residual.cohesion << " + " << residual.slope
         << " * x with lines dt 2 title 'residual line'\nunset multiplot\n";
      gp.close();
      const std::string cmd = "cd '" + dir.string() + "' && gnuplot shear.gp > gnuplot.log 2>&1";
      if (std::system(cmd.c_str()) != 0)
        log << "demfem shear: warning: gnuplot did not make shear.png (see "
            << (dir / "gnuplot.log").string() << ")\n";
    }
  } // namespace

  Scene shear_scene(const Scene &material, const ShearSpec &spec, const double normal_stress)
  {
    const std::string &src = spec.source;
    if (material.insertions.empty())
      throw InputError(src, 0, "Shear/Scene", "", "its scene has no insertion",
                       "a scene whose first insertion gives the material and size distribution");
    const double r_max = largest_radius(material);
    for (const auto &[entry, size] : {std::pair<const char *, double>{"Shear/Length", spec.length},
                                      {"Shear/Depth", spec.depth}})
      if (!(size > 8.0 * r_max))
        throw InputError(src, 0, entry, format(size), "less than four particle diameters",
                         "> 8 r_max = " + format(8.0 * r_max) + " m");
    if (!(spec.shear_plane >= 4.0 * r_max) || !(spec.fill_height - spec.shear_plane >= 4.0 * r_max))
      throw InputError(src, 0, "Shear/Shear plane", format(spec.shear_plane),
                       "less than two particle diameters of fill below or above it",
                       "4 r_max <= Shear plane <= Fill height - 4 r_max (r_max = " + format(r_max) +
                           " m)");
    const double rho = runs::insertion_density(material);
    if (!(rho > 0.0))
      throw InputError(src, 0, "Shear/Scene: Insertion 1/Material",
                       material.insertions.front().material, "not a material of the scene",
                       "the name of one of its materials");

    Scene s = runs::experiment_scene(material,
                                     "direct shear at sigma_n = " + format(normal_stress) +
                                       " Pa (" + material.title + ")",
                                     "shear box length", spec.length);
    s.gravity = {0, 0, 0}; // an element test: the stress is σ_n throughout
    s.time.end_time = spec.consolidation_time + 0.5 * spec.ramp_time +
                      spec.shear_displacement / spec.shear_speed;
    s.output.vtu_interval = spec.vtu_interval;

    const WallCommonSpec common = runs::template_wall_card(material);
    const double L = spec.length, D = spec.depth, h = spec.shear_plane;
    const double F = spec.shear_displacement + 4.0 * r_max; // the flanges' width
    const double top = spec.fill_height + 2.0 * r_max;      // the upper walls' top edge
    const double Hu = top - h;
    auto rectangle = [&](const char *name, const Vector3 &centre, const Vector3 &normal,
                         const Vector3 &u, const double half_u, const double half_v) {
      PlaneSpec p;
      p.common = common;
      p.common.name = name;
      p.kind = PlaneSpec::Kind::rectangle;
      p.origin = centre;
      p.normal = normal;
      p.u = u;
      p.half_extent_u = half_u;
      p.half_extent_v = half_v;
      return p;
    };
    const Vector3 ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1};
    PlaneSpec bottom;
    bottom.common = common;
    bottom.common.name = wall_names[0];
    bottom.normal = ez;
    s.planes.push_back(bottom);
    s.planes.push_back(rectangle(wall_names[1], {0, D / 2, h / 2}, ex, ey, D / 2, h / 2));
    s.planes.push_back(rectangle(wall_names[2], {L, D / 2, h / 2}, {-1, 0, 0}, ey, D / 2, h / 2));
    s.planes.push_back(rectangle(wall_names[3], {L / 2, 0, h / 2}, ey, ex, L / 2, h / 2));
    s.planes.push_back(rectangle(wall_names[4], {L / 2, D, h / 2}, {0, -1, 0}, ex, L / 2, h / 2));
    s.planes.push_back(rectangle(wall_names[5], {-F / 2, D / 2, h}, ez, ex, F / 2, D / 2));
    for (std::size_t w = 0; w < n_lower; ++w) // held, then moving with the lower half
      {
        ServoSpec &held = s.planes[w].servo;
        held.release_time = spec.consolidation_time;
        held.release_velocity = {spec.shear_speed, 0, 0};
        held.release_ramp = spec.ramp_time;
      }
    s.planes.push_back(rectangle(wall_names[6], {0, D / 2, h + Hu / 2}, ex, ey, D / 2, Hu / 2));
    s.planes.push_back(
        rectangle(wall_names[7], {L, D / 2, h + Hu / 2}, {-1, 0, 0}, ey, D / 2, Hu / 2));
    s.planes.push_back(rectangle(wall_names[8], {L / 2, 0, h + Hu / 2}, ey, ex, L / 2, Hu / 2));
    s.planes.push_back(
        rectangle(wall_names[9], {L / 2, D, h + Hu / 2}, {0, -1, 0}, ex, L / 2, Hu / 2));
    s.planes.push_back(
        rectangle(wall_names[10], {L + F / 2, D / 2, h}, {0, 0, -1}, ex, F / 2, D / 2));
    PlaneSpec plate;
    plate.common = common;
    plate.common.name = wall_names[11];
    plate.origin = {0, 0, spec.fill_height};
    plate.normal = {0, 0, -1};
    const double mass = double(spec.particles) * rho * 4.0 / 3.0 * std::numbers::pi *
                        std::pow(r_max, 3); // an upper bound of the specimen's mass
    const double speed = spec.servo_speed > 0 ? spec.servo_speed : 40.0 * spec.shear_speed;
    plate.servo.pressure = normal_stress;
    plate.servo.area = L * D;
    plate.servo.mass = spec.servo_mass_factor * mass;
    plate.servo.damping = normal_stress * L * D / speed; // (S1): v = σ A / c at full imbalance
    s.planes.push_back(plate);

    s.insertions.push_back(
      runs::specimen_fill(material, {0, 0, 0}, {L, D, spec.fill_height}, spec.particles));
    runs::add_specimen_probes(s, wall_names, {-L, -D, -top}, {2 * L, 2 * D, 2 * top},
                              spec.probe_interval);
    return s;
  }

  double contact_stiffness_number(const Scene &scene, const double diameter,
                                  const double normal_stress)
  {
    if (scene.insertions.empty())
      throw std::runtime_error("contact_stiffness_number: the scene has no insertion");
    const std::string &name = scene.insertions.front().material;
    const auto m = std::find_if(scene.materials.begin(), scene.materials.end(),
                                [&](const MaterialSpec &x) { return x.name == name; });
    if (m == scene.materials.end())
      throw std::runtime_error("contact_stiffness_number: the insertion's material '" + name +
                               "' is not a material of the scene");
    const dem::Material material{m->name, m->young_modulus, m->poisson_ratio, m->density};
    const dem::ContactModel model = contact_model(scene);
    const dem::InteractionCoefficients c =
        dem::make_coefficients(model, model.particle, material, &material);
    if (model.normal == dem::NormalModel::hertz)
      return std::pow(c.e_star / normal_stress, 2.0 / 3.0); // κ = (E*/σ_n)^(2/3)
    // κ = K_n / (σ_n d), K_n of eq. (5) for two spheres of radius d/2
    const double r = 0.5 * diameter;
    return dem::contact::normal::LinearLsDyna::pair_parameter(c, r, r) / (normal_stress * diameter);
  }

  std::size_t spheres_outside_box(const ParticleSnapshot &snapshot, const ShearSpec &spec,
                                  const double displacement, const double plate_height)
  {
    const double L = spec.length, D = spec.depth, h = spec.shear_plane;
    std::size_t outside = 0;
    for (const dem::Vec3 &x : snapshot.position)
      {
        const bool in_depth = x.y() >= 0.0 && x.y() <= D;
        const bool lower =
            x.z() >= 0.0 && x.z() <= h && x.x() >= displacement && x.x() <= L + displacement;
        const bool upper = x.z() >= h && x.z() <= plate_height && x.x() >= 0.0 && x.x() <= L;
        outside += !(in_depth && (lower || upper));
      }
    return outside;
  }

  ShearRun measure_shear_run(const fs::path &directory, const Scene &scene, const ShearSpec &spec,
                             const double normal_stress)
  {
    if (scene.planes.size() != 12 || scene.insertions.empty())
      throw std::runtime_error("measure_shear_run: not a scene of shear_scene()");
    const double L = spec.length, D = spec.depth, A = L * D;
    const double rho = runs::insertion_density(scene);
    std::vector<std::map<std::string, std::vector<double>>> walls;
    std::size_t n = std::numeric_limits<std::size_t>::max();
    for (const char *name : wall_names)
      {
        const fs::path f = directory / (std::string(name) + ".csv");
        walls.push_back(runs::read_columns(f));
        n = std::min(n, runs::column(walls.back(), "force_x", f).size());
      }
    const fs::path sf = directory / "specimen.csv";
    const auto all = runs::read_columns(sf);
    auto col = [&](const std::size_t w, const char *c) -> const std::vector<double> & {
      return runs::column(walls[w], c, directory / (std::string(wall_names[w]) + ".csv"));
    };
    const std::vector<double> &t = col(11, "time");
    const std::vector<double> &z = col(11, "z");
    const std::vector<double> &fz = col(11, "force_z");
    const std::vector<double> &x_lower = col(1, "x");
    const std::vector<double> &mass = runs::column(all, "mass_kg", sf);
    const std::vector<double> &count = runs::column(all, "n_particles", sf);
    n = std::min({n, t.size(), mass.size()});
    std::size_t i0 = 0; // the last row before the release: the consolidated specimen
    while (i0 + 1 < n && t[i0 + 1] < spec.consolidation_time)
      ++i0;
    const fs::path pf = directory / "plate.csv";
    if (i0 + 3 > n || !(t[i0] < spec.consolidation_time))
      throw std::runtime_error(pf.string() + ": fewer than 3 rows after the release at t = " +
                               format(spec.consolidation_time) + " s (did the run finish?)");
    ShearRun r;
    r.normal_stress = normal_stress;
    r.height_at_release = z[i0];
    for (std::size_t i = i0; i < n; ++i)
      {
        double upper = 0.0, lower = 0.0; // the x-loads the particles exert on each half
        for (std::size_t w = 0; w < 12; ++w)
          (w < n_lower ? lower : upper) += col(w, "force_x")[i];
        calibration::ShearSample s;
        s.displacement = x_lower[i] - x_lower[i0];
        s.shear_stress = upper / A;
        s.normal_stress = fz[i] / A; // the particles push the plate up
        s.height = z[i];
        r.record.push_back(s);
        r.lower_shear_stress.push_back(-lower / A);
        r.time.push_back(t[i]);
      }
    if (rho > 0.0 && count[i0] > 0.0)
      {
        r.solid_fraction = mass[i0] / rho / (A * z[i0]);
        r.particle_diameter = std::cbrt(6.0 * (mass[i0] / count[i0]) / (std::numbers::pi * rho));
      }
    r.inertial_number = spec.shear_speed / 10.0 * std::sqrt(rho / normal_stress);
    r.measurement = calibration::measure_shear(r.record, spec.measure);
    // the halves' loads balance in a quasi-static test (no inertia): over the residual window
    const double x_end = r.record.back().displacement;
    const double x_res = x_end * (1.0 - spec.measure.residual_share);
    const double tau = std::max(std::abs(r.measurement.residual_shear_stress), 1e-300);
    double sum = 0.0;
    std::size_t n_res = 0;
    for (std::size_t i = 0; i < r.record.size(); ++i)
      if (r.record[i].displacement >= x_res)
        {
          sum += (r.record[i].shear_stress - r.lower_shear_stress[i]) / tau;
          ++n_res;
        }
    r.balance = n_res > 0 ? std::abs(sum / double(n_res)) : 0.0;
    if (r.balance > 0.05)
      r.measurement.warnings.push_back(
          "the upper and the lower half's shear loads differ by " +
          format(100 * r.balance, "%.1f") +
          " % on average over the residual window: not quasi-static (a lower Shear speed)");
    if (std::abs(r.measurement.mean_normal_stress / normal_stress - 1.0) > 0.05)
      r.measurement.warnings.push_back(
          "the mean normal stress " + format(r.measurement.mean_normal_stress) +
          " Pa is not within 5 % of sigma_n = " + format(normal_stress) +
          " Pa (a heavier or better damped plate, a longer Consolidation time)");
    if (r.inertial_number > 1e-3)
      r.measurement.warnings.push_back("the inertial number I = " + format(r.inertial_number) +
                                       " is above 1e-3: not quasi-static (a lower Shear speed)");
    const double h_lower = spec.shear_plane, h_upper = r.height_at_release - spec.shear_plane;
    if (h_upper < 0.5 * h_lower || h_upper > 2.0 * h_lower)
      r.measurement.warnings.push_back(
          "the consolidated specimen (" + format(r.height_at_release) +
          " m) puts the shear plane far from its middle: " + format(h_lower) + " m below, " +
          format(h_upper) + " m above (a Shear plane near half the consolidated height)");
    // the box at the last snapshot: the lower half moved by its left wall's travel, the plate
    // where the record's row at the snapshot's time (the last one at or before it) has it
    const auto snapshots = read_pvd(directory / "particles.pvd");
    const ParticleSnapshot last = read_particles_vtu(snapshots.back().second);
    std::size_t i_end = n - 1;
    while (i_end > 0 && t[i_end] > snapshots.back().first * (1.0 + 1e-12))
      --i_end;
    r.outside_box =
        spheres_outside_box(last, spec, x_lower[i_end] - scene.planes[1].origin.x, z[i_end]);
    if (r.outside_box > 0)
      r.measurement.warnings.push_back(
          std::to_string(r.outside_box) + " of " + std::to_string(last.position.size()) +
          " spheres have left the box by t = " + format(snapshots.back().first) +
          " s (their centre outside the walls): the box leaks, tau and sigma miss them");
    if (r.particle_diameter > 0.0)
      {
        r.stiffness_number = contact_stiffness_number(scene, r.particle_diameter, normal_stress);
        if (r.stiffness_number < 1e3)
          r.measurement.warnings.push_back(
              "soft contacts: the stiffness number kappa = " + format(r.stiffness_number, "%.3g") +
              " is below 1e3 (overlaps of the order of d/kappa): the measured strength depends on "
              "the contact stiffness (a stiffer contact: NORMK or the Young modulus)");
      }
    return r;
  }

  int shear(const fs::path &config_file, const fs::path &exe, std::ostream &log)
  {
    const Config cfg = read_config(config_file);
    const Scene material = runs::read_material_scene(cfg.scene);
    const ShearSpec &sp = cfg.spec;

    std::vector<runs::Job> jobs;
    std::vector<Scene> scenes;
    std::vector<double> stresses;
    std::vector<std::uint64_t> seeds;
    for (const double p : sp.normal_stresses)
      for (unsigned int k = 0; k < cfg.seeds; ++k)
        {
          Scene s = shear_scene(material, sp, p);
          s.seed = material.seed + k;
          scenes.push_back(s);
          stresses.push_back(p);
          seeds.push_back(s.seed);
          jobs.push_back(
              runs::make_job(s, cfg.output / "runs", "shear",
                             "sigma_n " + format(p) + " Pa, seed " + std::to_string(s.seed)));
        }
    const std::size_t cached =
        std::count_if(jobs.begin(), jobs.end(), [](const runs::Job &j) { return j.cached; });
    log << "demfem shear: " << jobs.size() << " run(s), " << cached << " cached, "
        << jobs.size() - cached << " to run, " << cfg.jobs << " at once; " << sp.particles
        << " particles in a " << format(sp.length) << " x " << format(sp.depth)
        << " m box, consolidated for " << format(sp.consolidation_time) << " s, then sheared by "
        << format(1e3 * sp.shear_displacement) << " mm at " << format(sp.shear_speed) << " m/s; "
        << format(scenes.front().time.end_time) << " s each\n";
    if (runs::run_jobs(jobs, exe, cfg.jobs, "shear", log) == 130)
      return 130;

    std::vector<ShearRun> measured;
    std::vector<std::uint64_t> measured_seeds;
    std::vector<std::string> failures;
    for (std::size_t k = 0; k < jobs.size(); ++k)
      {
        const std::string label = jobs[k].label;
        if (jobs[k].failed)
          {
            failures.push_back(label + ": " + jobs[k].failure);
            continue;
          }
        try
          {
            ShearRun r = measure_shear_run(jobs[k].directory, scenes[k], sp, stresses[k]);
            const calibration::ShearMeasurement &m = r.measurement;
            log << "  " << label << ": consolidated to H = " << format(r.height_at_release)
                << " m, solid fraction " << format(r.solid_fraction, "%.3f")
                << ", I = " << format(r.inertial_number, "%.2g")
                << ", kappa = " << format(r.stiffness_number, "%.3g")
                << "\n    peak tau/sigma = " << format(m.peak_stress_ratio, "%.3f") << " at "
                << format(1e3 * m.peak_displacement, "%.2f")
                << " mm (phi = " << format(m.peak_friction_angle, "%.2f") << " deg); residual "
                << format(m.residual_stress_ratio, "%.3f") << " +- "
                << format(m.residual_stress_ratio_error, "%.3f")
                << " (phi = " << format(m.residual_friction_angle, "%.2f") << " deg); dilation "
                << format(1e3 * m.final_dilation, "%.3f") << " mm, psi "
                << format(m.dilatancy_angle, "%.1f") << " deg; sigma "
                << format(m.mean_normal_stress) << " Pa within "
                << format(100 * m.normal_stress_spread, "%.1f") << " %; halves balance to "
                << format(100 * r.balance, "%.1f") << " %; " << r.outside_box
                << " sphere(s) left the box\n";
            for (const std::string &w : m.warnings)
              log << "    warning: " << w << "\n";
            measured.push_back(std::move(r));
            measured_seeds.push_back(seeds[k]);
          }
        catch (const std::exception &e)
          {
            failures.push_back(label + ": measurement: " + e.what());
            log << "demfem shear: warning: " << failures.back() << "\n";
          }
      }
    fs::create_directories(cfg.output);
    {
      std::ostringstream csv;
      csv << "normal_stress_Pa,seed,time_s,displacement_m,shear_stress_Pa,"
             "lower_shear_stress_Pa,measured_normal_stress_Pa,height_m\n";
      for (std::size_t k = 0; k < measured.size(); ++k)
        for (std::size_t i = 0; i < measured[k].record.size(); ++i)
          {
            const calibration::ShearSample &s = measured[k].record[i];
            csv << format(measured[k].normal_stress, "%.17g") << ',' << measured_seeds[k] << ','
                << format(measured[k].time[i], "%.17g") << ',' << format(s.displacement, "%.17g")
                << ',' << format(s.shear_stress, "%.17g") << ','
                << format(measured[k].lower_shear_stress[i], "%.17g") << ','
                << format(s.normal_stress, "%.17g") << ',' << format(s.height, "%.17g") << '\n';
          }
      write_file_atomically(cfg.output / "shear.csv", csv.str());
    }
    std::set<double> measured_stresses;
    for (const ShearRun &r : measured)
      measured_stresses.insert(r.normal_stress);
    if (measured_stresses.size() < 2)
      {
        log << "demfem shear: fewer than two normal stresses were measured:\n";
        for (const std::string &f : failures)
          log << "  " << f << "\n";
        return 1;
      }
    std::vector<double> sigma, tau_peak, tau_res;
    for (const ShearRun &r : measured)
      {
        sigma.push_back(r.measurement.mean_normal_stress);
        tau_peak.push_back(r.measurement.peak_shear_stress);
        tau_res.push_back(r.measurement.residual_shear_stress);
      }
    const calibration::MohrCoulombFit peak = calibration::fit_mohr_coulomb(sigma, tau_peak);
    const calibration::MohrCoulombFit residual = calibration::fit_mohr_coulomb(sigma, tau_res);
    auto pm = [](const double e, const char *f) {
      return std::isfinite(e) ? " +- " + format(e, f) : std::string();
    };
    const std::string two_points =
        std::isfinite(peak.friction_angle_error) ? "" : " (two points: no standard errors)";
    log << "demfem shear: Mohr-Coulomb over " << measured.size()
        << " run(s): peak phi = " << format(peak.friction_angle, "%.2f")
        << pm(peak.friction_angle_error, "%.2f") << " deg, c = " << format(peak.cohesion, "%.4g")
        << pm(peak.cohesion_error, "%.2g")
        << " Pa; residual phi = " << format(residual.friction_angle, "%.2f")
        << pm(residual.friction_angle_error, "%.2f")
        << " deg, c = " << format(residual.cohesion, "%.4g") << pm(residual.cohesion_error, "%.2g")
        << " Pa" << two_points << "\n";

    std::ostringstream md;
    md << "# Direct shear test report\n\nConfiguration: `" << config_file.string()
       << "`; material scene `" << cfg.scene.string() << "`. " << sp.particles
       << " spheres filled at random into a " << format(sp.length) << " x " << format(sp.depth)
       << " m box split at z = " << format(sp.shear_plane)
       << " m, consolidated under a loading plate (a servo wall) at each normal stress for "
       << format(sp.consolidation_time)
       << " s (no gravity; walls frictionless unless the material scene's first wall has "
          "friction), then the lower half moved along x at "
       << format(sp.shear_speed) << " m/s (reached over " << format(sp.ramp_time) << " s) by "
       << format(1e3 * sp.shear_displacement)
       << " mm while the upper half and the plate's horizontal position are held. tau = the "
          "x-load on the upper half and the plate over the box's area L D (the nominal area; the "
          "contact area shrinks by the displacement over L = "
       << format(100 * sp.shear_displacement / sp.length, "%.0f")
       << " % at the end), sigma = the plate's load over L D. Peak: the maximum of tau/sigma "
          "(running mean of "
       << sp.measure.smoothing << " rows); residual: the mean over the last "
       << format(100 * sp.measure.residual_share)
       << " % of the displacement; phi = atan(tau/sigma); Mohr-Coulomb: the least-squares line "
          "tau = c + sigma tan(phi) through the runs' (sigma, tau) with standard errors. I: the "
          "inertial number over a shear band of 10 d (d: the spheres' mean diameter); kappa: the "
          "contacts' stiffness number, "
       << (material.contact.normal == NormalLaw::hertz
               ? "(E*/sigma_n)^(2/3) with the spheres' effective modulus E* (Hertz)"
               : "K_n/(sigma_n d) with K_n of the linear law (eq. 5) between two spheres of "
                 "diameter d")
       << ": the contacts overlap by about d/kappa, and below 1e3 the strength depends on their "
          "stiffness. Left the box: the spheres whose centre lies outside the walls (the lower "
          "half where it has moved to) in the run's last snapshot, 0 in a box that holds.\n\n"
       << "![stress ratio, dilation and Mohr-Coulomb lines](shear.png)\n\n"
       << "| sigma_n [Pa] | seed | solid fraction | I | kappa | peak tau/sigma | at [mm] "
          "| phi peak [deg] | residual tau/sigma | phi res. [deg] | dilation [mm] | psi [deg] "
          "| sigma held [%] | halves' balance [%] | left the box "
          "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < measured.size(); ++k)
      {
        const ShearRun &r = measured[k];
        const calibration::ShearMeasurement &m = r.measurement;
        md << "| " << format(r.normal_stress) << " | " << measured_seeds[k] << " | "
           << format(r.solid_fraction, "%.3f") << " | " << format(r.inertial_number, "%.2g")
           << " | " << format(r.stiffness_number, "%.3g") << " | "
           << format(m.peak_stress_ratio, "%.3f") << " | "
           << format(1e3 * m.peak_displacement, "%.2f") << " | "
           << format(m.peak_friction_angle, "%.2f") << " | "
           << format(m.residual_stress_ratio, "%.3f") << " +- "
           << format(m.residual_stress_ratio_error, "%.3f") << " | "
           << format(m.residual_friction_angle, "%.2f") << " | "
           << format(1e3 * m.final_dilation, "%.3f") << " | " << format(m.dilatancy_angle, "%.1f")
           << " | " << format(100 * m.normal_stress_spread, "%.1f") << " | "
           << format(100 * r.balance, "%.1f") << " | " << r.outside_box << " |\n";
      }
    md << "\n**Mohr-Coulomb** (mean +- standard error): peak phi = "
       << format(peak.friction_angle, "%.2f") << pm(peak.friction_angle_error, "%.2f")
       << " deg, c = " << format(peak.cohesion, "%.4g") << pm(peak.cohesion_error, "%.2g")
       << " Pa; residual phi = " << format(residual.friction_angle, "%.2f")
       << pm(residual.friction_angle_error, "%.2f")
       << " deg, c = " << format(residual.cohesion, "%.4g") << pm(residual.cohesion_error, "%.2g")
       << " Pa" << two_points
       << ". A dry, cohesionless material should give c near 0: a c far from it within its "
          "error says the line is not straight over these stresses.\n";
    std::vector<std::string> labels;
    std::vector<std::vector<std::string>> warnings;
    for (std::size_t k = 0; k < measured.size(); ++k)
      {
        labels.push_back("sigma_n " + format(measured[k].normal_stress) + " Pa, seed " +
                         std::to_string(measured_seeds[k]));
        warnings.push_back(measured[k].measurement.warnings);
      }
    runs::write_failures_and_warnings(md, failures, labels, warnings);
    write_file_atomically(cfg.output / "report.md", md.str());
    write_plot(fs::absolute(cfg.output), measured, peak, residual, log);
    log << "demfem shear: report: " << (cfg.output / "report.md").string() << "\n";
    return 0;
  }
} // namespace app
