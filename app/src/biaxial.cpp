#include <app/biaxial.h>
#include <app/hopper.h>
#include <app/input_error.h>
#include <app/insertion.h>
#include <app/output.h>
#include <app/prm_text.h>
#include <app/scene_file.h>

#include "run_jobs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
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

    struct Config : runs::ExperimentHead
    {
      BiaxialSpec spec;
    };

    Config read_config(const fs::path &file)
    {
      const std::string h = "Biaxial/";
      const std::set<std::string> sections = {"Biaxial"};
      const PrmConfig t(file, sections,
                        runs::experiment_entries(
                          "Biaxial", {"Pressure", "Width", "Depth", "Height", "Particles",
                                      "Consolidation time", "Axial strain rate", "Axial strain",
                                      "Ramp time", "Servo mass factor", "Servo speed",
                                      "Probe interval", "VTU interval", "Elastic strain",
                                      "Yield fraction", "Residual share", "Smoothing"}));
      const std::string name = file.string();
      Config cfg;
      static_cast<runs::ExperimentHead &>(cfg) =
        runs::read_experiment_head(t, "Biaxial", "output/biaxial");
      cfg.spec.source = name;
      BiaxialSpec &s = cfg.spec;
      s.pressure = t.number(h + "Pressure", 1e3, 1e-6, 1e12, "0 < Pressure [Pa]");
      s.width = t.number(h + "Width", 0.085, 1e-6, 1e3, "0 < Width [m]");
      s.depth = t.number(h + "Depth", 0.028, 1e-6, 1e3, "0 < Depth [m]");
      s.height = t.number(h + "Height", 0.19, 1e-6, 1e3, "0 < Height [m]");
      s.particles =
          (unsigned long)(t.integer(h + "Particles", 4000, 50, 1e7, "50 <= Particles <= 1e7"));
      s.consolidation_time =
          t.number(h + "Consolidation time", 0.8, 1e-9, 1e4, "0 < Consolidation time [s]");
      s.strain_rate =
          t.number(h + "Axial strain rate", 0.1, 1e-9, 1e6, "0 < Axial strain rate [1/s]");
      s.axial_strain = t.number(h + "Axial strain", 0.15, 1e-6, 0.5, "0 < Axial strain <= 0.5");
      s.ramp_time = t.number(h + "Ramp time", 0.1, 0.0, 1e4, "0 <= Ramp time [s]");
      s.servo_mass_factor =
          t.number(h + "Servo mass factor", 0.1, 1e-6, 1e6, "0 < Servo mass factor");
      s.servo_speed = t.number(h + "Servo speed", 0.0, 0.0, 1e6,
                               "0 <= Servo speed [m/s] (0: 20 x Axial strain rate x Height)");
      s.probe_interval = (unsigned long)(t.integer(h + "Probe interval", 50, 1, 1e9,
                                                   "1 <= Probe interval [steps]"));
      s.vtu_interval = t.number(h + "VTU interval", 0.0, 0.0, 1e4, "0 <= VTU interval [s]");
      s.measure.elastic_strain =
          t.number(h + "Elastic strain", 2e-3, 1e-9, 0.5, "0 < Elastic strain < Axial strain");
      if (!(s.measure.elastic_strain < s.axial_strain))
        throw InputError(name, t.line(h + "Elastic strain"), h + "Elastic strain",
                         format(s.measure.elastic_strain), "not below Axial strain",
                         "0 < Elastic strain < Axial strain = " + format(s.axial_strain));
      s.measure.yield_fraction =
          t.number(h + "Yield fraction", 0.9, 1e-6, 1.0 - 1e-9, "0 < Yield fraction < 1");
      s.measure.residual_share =
          t.number(h + "Residual share", 0.2, 1e-6, 1.0, "0 < Residual share <= 1");
      s.measure.smoothing = runs::read_smoothing(t, "Biaxial", 5);
      return cfg;
    }

    /// σ1/σ3 and ε_v against ε_a for every seed, by gnuplot; a warning when it fails.
    void write_plot(const fs::path &dir, const std::vector<BiaxialRun> &runs,
                    const std::vector<std::uint64_t> &seeds, std::ostream &log)
    {
      {
        std::ofstream data(dir / "biaxial.dat");
        for (const BiaxialRun &r : runs)
          {
            for (const calibration::BiaxialSample &s : r.record)
              data << 100.0 * s.axial_strain << ' ' << s.sigma1 / s.sigma3 << ' '
                   << 100.0 * s.volumetric_strain << '\n';
            data << "\n\n"; // a gnuplot data block per run
          }
      }
      std::ofstream gp(dir / "biaxial.gp");
      gp << "set terminal pngcairo size 900,900\nset output 'biaxial.png'\n"
         << "set multiplot layout 2,1\nset grid\nset key bottom right\n"
         << "set xlabel 'axial strain [%]'\nset ylabel 'stress ratio sigma1/sigma3'\n";
      const BiaxialRun &first = runs.front();
      const calibration::BiaxialMeasurement &m = first.measurement;
      gp << "set title 'biaxial test, seed " << seeds.front()
         << ": peak sigma1/sigma3 = " << format(m.peak_stress_ratio, "%.3f")
         << " (phi = " << format(m.peak_friction_angle, "%.1f") << " deg), residual "
         << format(m.residual_stress_ratio, "%.3f")
         << " (phi = " << format(m.residual_friction_angle, "%.1f") << " deg)'\n";
      if (std::isfinite(m.yield_strain))
        gp << "set arrow from " << 100.0 * m.yield_strain << ", graph 0 to "
           << 100.0 * m.yield_strain << ", graph 1 nohead dt 2 lc rgb 'gray'\n"
           << "set label 'onset of yield' at " << 100.0 * m.yield_strain
           << ", graph 0.1 offset 0.5,0\n";
      gp << "plot ";
      for (std::size_t k = 0; k < runs.size(); ++k)
        gp << (k ? ", " : "") << "'biaxial.dat' index " << k
           << " using 1:2 with lines lw 2 title 'seed " << seeds[k] << "'";
      gp << "\nunset arrow\nunset label\nset key top right\n"
         << "set ylabel 'volumetric strain [%] (contraction > 0)'\nset title ''\nplot ";
      for (std::size_t k = 0; k < runs.size(); ++k)
        gp << (k ? ", " : "") << "'biaxial.dat' index " << k
           << " using 1:3 with lines lw 2 title 'seed " << seeds[k] << "'";
      gp << "\nunset multiplot\n";
      gp.close();
      const std::string cmd = "cd '" + dir.string() + "' && gnuplot biaxial.gp > gnuplot.log 2>&1";
      if (std::system(cmd.c_str()) != 0)
        log << "demfem biaxial: warning: gnuplot did not make biaxial.png (see "
            << (dir / "gnuplot.log").string() << ")\n";
    }
  } // namespace

  double expected_consolidated_height(const Scene &material, const BiaxialSpec &spec)
  {
    const double r = largest_radius(material);
    const double phi0 = double(spec.particles) * 4.0 / 3.0 * std::numbers::pi * r * r * r /
                        (spec.width * spec.depth * spec.height);
    return spec.height * std::cbrt(std::min(1.0, phi0 / 0.6));
  }

  Scene biaxial_scene(const Scene &material, const BiaxialSpec &spec)
  {
    const std::string &src = spec.source;
    if (material.insertions.empty())
      throw InputError(src, 0, "Biaxial/Scene", "", "its scene has no insertion",
                       "a scene whose first insertion gives the material and size distribution");
    const double r_max = largest_radius(material);
    for (const auto &[entry, size] : {std::pair<const char *, double>{"Biaxial/Width", spec.width},
                                      {"Biaxial/Depth", spec.depth},
                                      {"Biaxial/Height", spec.height}})
      if (!(size > 8.0 * r_max))
        throw InputError(src, 0, entry, format(size), "less than four particle diameters",
                         "> 8 r_max = " + format(8.0 * r_max) + " m");
    const double rho = runs::insertion_density(material);
    if (!(rho > 0.0))
      throw InputError(src, 0, "Biaxial/Scene: Insertion 1/Material",
                       material.insertions.front().material, "not a material of the scene",
                       "the name of one of its materials");

    Scene s = runs::experiment_scene(
      material, "biaxial test at p = " + format(spec.pressure) + " Pa (" + material.title + ")",
      "specimen width", spec.width);
    s.gravity = {0, 0, 0}; // an element test: ρ g H would be of the order of p
    const double h_c = expected_consolidated_height(material, spec);
    const double v_top = spec.strain_rate * h_c;
    // the top moves axial_strain H_c: at full speed after the ramp, half of it during the ramp
    s.time.end_time =
        spec.consolidation_time + 0.5 * spec.ramp_time + spec.axial_strain / spec.strain_rate;
    s.output.vtu_interval = spec.vtu_interval;

    WallCommonSpec common = runs::template_wall_card(material);

    const double W = spec.width, D = spec.depth, H = spec.height;
    const double mass = double(spec.particles) * rho * 4.0 / 3.0 * std::numbers::pi *
                        std::pow(r_max, 3); // an upper bound of the specimen's mass
    const double speed = spec.servo_speed > 0 ? spec.servo_speed : 20.0 * spec.strain_rate * H;
    auto plane = [&](const char *name, const Vector3 &origin, const Vector3 &normal) {
      PlaneSpec p;
      p.common = common;
      p.common.name = name;
      p.origin = origin;
      p.normal = normal;
      return p;
    };
    auto servo = [&](PlaneSpec &p, const double area0, std::vector<unsigned> area_walls) {
      p.servo.pressure = spec.pressure;
      p.servo.mass = spec.servo_mass_factor * mass;
      p.servo.damping = spec.pressure * area0 / speed; // (S1): v = p A0 / c at full imbalance
      p.servo.area_walls = std::move(area_walls);
    };
    s.planes.push_back(plane("bottom", {0, 0, 0}, {0, 0, 1})); // 1
    s.planes.push_back(plane("top", {0, 0, H}, {0, 0, -1}));   // 2
    s.planes.push_back(plane("front", {0, 0, 0}, {0, 1, 0}));  // 3
    s.planes.push_back(plane("back", {0, D, 0}, {0, -1, 0}));  // 4
    s.planes.push_back(plane("left", {0, 0, 0}, {1, 0, 0}));   // 5
    s.planes.push_back(plane("right", {W, 0, 0}, {-1, 0, 0})); // 6
    servo(s.planes[1], W * D, {5, 6, 3, 4});
    s.planes[1].servo.release_time = spec.consolidation_time;
    s.planes[1].servo.release_velocity = {0, 0, -v_top};
    s.planes[1].servo.release_ramp = spec.ramp_time;
    servo(s.planes[4], D * H, {3, 4, 1, 2});
    servo(s.planes[5], D * H, {3, 4, 1, 2});

    s.insertions.push_back(runs::specimen_fill(material, {0, 0, 0}, {W, D, H}, spec.particles));
    static constexpr const char *probed[] = {"top", "left", "right"};
    runs::add_specimen_probes(s, probed, {-W, -D, -H}, {2 * W, 2 * D, 2 * H},
                              spec.probe_interval);
    return s;
  }

  BiaxialRun measure_biaxial_run(const fs::path &directory, const Scene &scene,
                                 const BiaxialSpec &spec)
  {
    if (scene.planes.size() != 6 || scene.insertions.empty())
      throw std::runtime_error("measure_biaxial_run: not a scene of biaxial_scene()");
    const double D = scene.planes[3].origin.y - scene.planes[2].origin.y;
    const double rho = runs::insertion_density(scene);
    const fs::path tf = directory / "top.csv", lf = directory / "left.csv",
                   rf = directory / "right.csv", sf = directory / "specimen.csv";
    const auto top = runs::read_columns(tf), left = runs::read_columns(lf),
               right = runs::read_columns(rf), all = runs::read_columns(sf);
    const std::vector<double> &t = runs::column(top, "time", tf);
    const std::vector<double> &z = runs::column(top, "z", tf);
    const std::vector<double> &fz = runs::column(top, "force_z", tf);
    const std::vector<double> &vz = runs::column(top, "vz", tf);
    const std::vector<double> &xl = runs::column(left, "x", lf);
    const std::vector<double> &fl = runs::column(left, "force_x", lf);
    const std::vector<double> &xr = runs::column(right, "x", rf);
    const std::vector<double> &fr = runs::column(right, "force_x", rf);
    const std::vector<double> &mass = runs::column(all, "mass_kg", sf);
    const std::vector<double> &count = runs::column(all, "n_particles", sf);
    const std::size_t n = std::min({t.size(), xl.size(), xr.size(), mass.size()});
    std::size_t i0 = 0; // the last row before the release: the consolidated state
    while (i0 + 1 < n && t[i0 + 1] < spec.consolidation_time)
      ++i0;
    if (i0 + 3 > n || !(t[i0] < spec.consolidation_time))
      throw std::runtime_error(tf.string() + ": fewer than 3 rows after the release at t = " +
                               format(spec.consolidation_time) + " s (did the run finish?)");
    BiaxialRun r;
    const double H0 = z[i0], W0 = xr[i0] - xl[i0];
    r.height_at_release = H0;
    r.width_at_release = W0;
    for (std::size_t i = i0; i < n; ++i)
      {
        const double H = z[i], W = xr[i] - xl[i];
        calibration::BiaxialSample s;
        s.axial_strain = (H0 - H) / H0;
        s.volumetric_strain = 1.0 - (W * H) / (W0 * H0); // D is fixed
        s.sigma1 = fz[i] / (W * D);                      // the particles push the top up
        s.sigma3 = 0.5 * (-fl[i] + fr[i]) / (D * H);     // and the side walls outwards
        r.record.push_back(s);
        r.time.push_back(t[i]);
      }
    r.sigma1_at_release = r.record.front().sigma1;
    r.sigma3_at_release = r.record.front().sigma3;
    if (rho > 0.0 && count[i0] > 0.0)
      {
        r.solid_fraction = mass[i0] / rho / (W0 * D * H0);
        r.particle_diameter = std::cbrt(6.0 * (mass[i0] / count[i0]) / (std::numbers::pi * rho));
      }
    r.strain_rate = -vz.back() / H0;
    r.inertial_number = r.strain_rate * r.particle_diameter * std::sqrt(rho / spec.pressure);
    r.measurement = calibration::measure_biaxial(r.record, spec.measure);
    const double p = spec.pressure;
    if (std::abs(r.sigma1_at_release / p - 1.0) > 0.05 ||
        std::abs(r.sigma3_at_release / p - 1.0) > 0.05)
      r.measurement.warnings.push_back(
          "at the release sigma1 = " + format(r.sigma1_at_release) + " Pa and sigma3 = " +
          format(r.sigma3_at_release) + " Pa are not within 5 % of p = " + format(p) +
          " Pa: the consolidation had not settled (a longer Consolidation time)");
    if (r.inertial_number > 1e-3)
      r.measurement.warnings.push_back("the inertial number I = " + format(r.inertial_number) +
                                       " is above 1e-3: not quasi-static (a lower Axial strain "
                                       "rate)");
    return r;
  }

  int biaxial(const fs::path &config_file, const fs::path &exe, std::ostream &log)
  {
    const Config cfg = read_config(config_file);
    Scene material = runs::read_material_scene(cfg.scene);

    std::vector<runs::Job> jobs;
    std::vector<Scene> scenes;
    std::vector<std::uint64_t> seeds;
    for (unsigned int k = 0; k < cfg.seeds; ++k)
      {
        Scene s = biaxial_scene(material, cfg.spec);
        s.seed = material.seed + k;
        scenes.push_back(s);
        seeds.push_back(s.seed);
        jobs.push_back(
            runs::make_job(s, cfg.output / "runs", "biaxial", "seed " + std::to_string(s.seed)));
      }
    const std::size_t cached =
        std::count_if(jobs.begin(), jobs.end(), [](const runs::Job &j) { return j.cached; });
    const double h_c = expected_consolidated_height(material, cfg.spec);
    log << "demfem biaxial: " << jobs.size() << " run(s), " << cached << " cached, "
        << jobs.size() - cached << " to run, " << cfg.jobs << " at once; " << cfg.spec.particles
        << " particles at p = " << format(cfg.spec.pressure) << " Pa, consolidated for "
        << format(cfg.spec.consolidation_time) << " s, then compressed to "
        << format(100 * cfg.spec.axial_strain) << " % axial strain at "
        << format(cfg.spec.strain_rate) << " /s (top at " << format(cfg.spec.strain_rate * h_c)
        << " m/s); " << format(scenes.front().time.end_time) << " s each\n";
    if (runs::run_jobs(jobs, exe, cfg.jobs, "biaxial", log) == 130)
      return 130;

    std::vector<BiaxialRun> measured;
    std::vector<std::uint64_t> measured_seeds;
    std::vector<std::string> failures;
    for (std::size_t k = 0; k < jobs.size(); ++k)
      {
        if (jobs[k].failed)
          {
            failures.push_back("seed " + std::to_string(seeds[k]) + ": " + jobs[k].failure);
            continue;
          }
        try
          {
            BiaxialRun r = measure_biaxial_run(jobs[k].directory, scenes[k], cfg.spec);
            const calibration::BiaxialMeasurement &m = r.measurement;
            log << "  seed " << seeds[k] << ": consolidated to H = " << format(r.height_at_release)
                << " m, W = " << format(r.width_at_release) << " m, solid fraction "
                << format(r.solid_fraction, "%.3f") << " (sigma1 " << format(r.sigma1_at_release)
                << ", sigma3 " << format(r.sigma3_at_release) << " Pa); rate "
                << format(r.strain_rate) << " /s, I = " << format(r.inertial_number, "%.2g") << "\n"
                << "    elastic slope dq/de = " << format(m.elastic_slope) << " Pa; yield at "
                << format(100 * m.yield_strain, "%.3f")
                << " % (sigma1/sigma3 = " << format(m.yield_stress_ratio, "%.3f")
                << "); peak sigma1/sigma3 = " << format(m.peak_stress_ratio, "%.3f") << " at "
                << format(100 * m.peak_strain, "%.2f")
                << " % (phi = " << format(m.peak_friction_angle, "%.2f") << " deg); residual "
                << format(m.residual_stress_ratio, "%.3f") << " +- "
                << format(m.residual_stress_ratio_error, "%.3f")
                << " (phi = " << format(m.residual_friction_angle, "%.2f") << " deg); eps_v max "
                << format(100 * m.max_contraction, "%.3f") << " %, end "
                << format(100 * m.final_volumetric_strain, "%.3f") << " %, dilatancy angle "
                << format(m.dilatancy_angle, "%.1f") << " deg; sigma3 within "
                << format(100 * m.sigma3_spread, "%.1f") << " % of its mean\n";
            for (const std::string &w : m.warnings)
              log << "    warning: " << w << "\n";
            measured.push_back(std::move(r));
            measured_seeds.push_back(seeds[k]);
          }
        catch (const std::exception &e)
          {
            failures.push_back("seed " + std::to_string(seeds[k]) + ": measurement: " + e.what());
            log << "demfem biaxial: warning: " << failures.back() << "\n";
          }
      }
    fs::create_directories(cfg.output);
    {
      std::ostringstream csv;
      csv << "seed,time_s,axial_strain,volumetric_strain,sigma1_Pa,sigma3_Pa,stress_ratio\n";
      for (std::size_t k = 0; k < measured.size(); ++k)
        for (std::size_t i = 0; i < measured[k].record.size(); ++i)
          {
            const calibration::BiaxialSample &s = measured[k].record[i];
            csv << measured_seeds[k] << ',' << format(measured[k].time[i], "%.17g") << ','
                << format(s.axial_strain, "%.17g") << ',' << format(s.volumetric_strain, "%.17g")
                << ',' << format(s.sigma1, "%.17g") << ',' << format(s.sigma3, "%.17g") << ','
                << format(s.sigma1 / s.sigma3, "%.17g") << '\n';
          }
      write_file_atomically(cfg.output / "biaxial.csv", csv.str());
    }
    if (measured.empty())
      {
        log << "demfem biaxial: no run was measured:\n";
        for (const std::string &f : failures)
          log << "  " << f << "\n";
        return 1;
      }
    // over the seeds: means and, with several, the standard error s/√n
    auto stat = [&](auto get) {
      double mean = 0.0, ss = 0.0;
      const double n = double(measured.size());
      for (const BiaxialRun &r : measured)
        mean += get(r) / n;
      for (const BiaxialRun &r : measured)
        ss += std::pow(get(r) - mean, 2);
      return std::make_pair(mean, n > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0);
    };
    using R = const BiaxialRun &;
    const auto slope = stat([](R r) { return r.measurement.elastic_slope; });
    const auto yield = stat([](R r) { return r.measurement.yield_strain; });
    const auto peak = stat([](R r) { return r.measurement.peak_stress_ratio; });
    const auto phi = stat([](R r) { return r.measurement.peak_friction_angle; });
    const auto residual = stat([](R r) { return r.measurement.residual_stress_ratio; });
    const auto phi_r = stat([](R r) { return r.measurement.residual_friction_angle; });
    const auto solid = stat([](R r) { return r.solid_fraction; });
    const std::string pm = measured.size() > 1 ? " +- " : "";
    auto err = [&](const std::pair<double, double> &v, const char *f) {
      return measured.size() > 1 ? pm + format(v.second, f) : std::string();
    };
    log << "demfem biaxial: over " << measured.size() << " run(s): elastic slope "
        << format(slope.first) << err(slope, "%.3g") << " Pa, yield at "
        << format(100 * yield.first, "%.3f") << err({0, 100 * yield.second}, "%.3f")
        << " % axial strain, peak sigma1/sigma3 " << format(peak.first, "%.3f") << err(peak, "%.3f")
        << " (phi = " << format(phi.first, "%.2f") << err(phi, "%.2f") << " deg), residual "
        << format(residual.first, "%.3f") << err(residual, "%.3f")
        << " (phi = " << format(phi_r.first, "%.2f") << err(phi_r, "%.2f") << " deg)\n";

    std::ostringstream md;
    const BiaxialSpec &sp = cfg.spec;
    md << "# Biaxial test report\n\nConfiguration: `" << config_file.string()
       << "`; material scene `" << cfg.scene.string() << "`. " << sp.particles
       << " spheres filled at random into a " << format(sp.width) << " x " << format(sp.depth)
       << " x " << format(sp.height) << " m box of plane walls, consolidated for "
       << format(sp.consolidation_time) << " s by servo walls at p = " << format(sp.pressure)
       << " Pa on the sides (x) and the top (front, back and bottom fixed, frictionless unless "
          "the material scene's first wall has friction, no gravity), then compressed by the top "
          "wall at a constant speed (reached over "
       << format(sp.ramp_time) << " s) to " << format(100 * sp.axial_strain)
       << " % axial strain while the side walls hold p. "
       << "sigma1 = top load / current top area, sigma3 = the side walls' mean load / current "
          "side area; strains from the walls' positions, compression positive. Elastic slope: "
          "the least-squares dq/d(eps_a) of q = sigma1 - sigma3 over the first "
       << format(100 * sp.measure.elastic_strain) << " %; onset of yield: where the secant slope "
       << "first drops below " << format(sp.measure.yield_fraction)
       << " of it; peak: the maximum of sigma1/sigma3 (running mean of " << sp.measure.smoothing
       << " rows); residual: the mean over the last " << format(100 * sp.measure.residual_share)
       << " % of the strain range; phi = asin((sigma1 - sigma3)/(sigma1 + sigma3)).\n\n"
       << "![stress ratio and volumetric strain](biaxial.png)\n\n"
       << "| seed | solid fraction | sigma1, sigma3 at release [Pa] | rate [1/s] | I | E = dq/de "
          "[Pa] | yield [%] | ratio at yield | peak ratio | at [%] | phi peak [deg] | residual "
          "ratio | phi res. [deg] | max contraction [%] | final eps_v [%] | psi [deg] |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < measured.size(); ++k)
      {
        const BiaxialRun &r = measured[k];
        const calibration::BiaxialMeasurement &m = r.measurement;
        md << "| " << measured_seeds[k] << " | " << format(r.solid_fraction, "%.3f") << " | "
           << format(r.sigma1_at_release, "%.4g") << ", " << format(r.sigma3_at_release, "%.4g")
           << " | " << format(r.strain_rate, "%.3g") << " | " << format(r.inertial_number, "%.2g")
           << " | " << format(m.elastic_slope, "%.4g") << " | "
           << format(100 * m.yield_strain, "%.3f") << " | " << format(m.yield_stress_ratio, "%.3f")
           << " | " << format(m.peak_stress_ratio, "%.3f") << " | "
           << format(100 * m.peak_strain, "%.2f") << " | " << format(m.peak_friction_angle, "%.2f")
           << " | " << format(m.residual_stress_ratio, "%.3f") << " +- "
           << format(m.residual_stress_ratio_error, "%.3f") << " | "
           << format(m.residual_friction_angle, "%.2f") << " | "
           << format(100 * m.max_contraction, "%.3f") << " | "
           << format(100 * m.final_volumetric_strain, "%.3f") << " | "
           << format(m.dilatancy_angle, "%.1f") << " |\n";
      }
    if (measured.size() > 1)
      md << "\nOver the seeds (mean +- standard error): solid fraction "
         << format(solid.first, "%.3f") << " +- " << format(solid.second, "%.3f")
         << ", E = " << format(slope.first, "%.4g") << " +- " << format(slope.second, "%.2g")
         << " Pa, peak ratio " << format(peak.first, "%.3f") << " +- "
         << format(peak.second, "%.3f") << " (phi " << format(phi.first, "%.2f") << " +- "
         << format(phi.second, "%.2f") << " deg), residual " << format(residual.first, "%.3f")
         << " +- " << format(residual.second, "%.3f") << ".\n";
    std::vector<std::string> labels;
    std::vector<std::vector<std::string>> warnings;
    for (std::size_t k = 0; k < measured.size(); ++k)
      {
        labels.push_back("seed " + std::to_string(measured_seeds[k]));
        warnings.push_back(measured[k].measurement.warnings);
      }
    runs::write_failures_and_warnings(md, failures, labels, warnings);
    write_file_atomically(cfg.output / "report.md", md.str());
    write_plot(fs::absolute(cfg.output), measured, measured_seeds, log);
    log << "demfem biaxial: report: " << (cfg.output / "report.md").string() << "\n";
    return 0;
  }
} // namespace app
