#include <app/hopper.h>
#include <app/input_error.h>
#include <app/insertion.h>
#include <app/output.h>
#include <app/prm_text.h>
#include <app/scene_file.h>

#include "run_jobs.h"

#include <calibration/measurements.h>

#include <algorithm>
#include <array>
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

    /// The bulk box's heights: a quarter and half of the bed the fill settles to at a solid
    /// fraction of 0.6 (its expected height, from the largest sphere's volume: an upper bound).
    std::array<double, 2> bulk_box(const HopperSpec &spec, const double r_max)
    {
      const double area = std::numbers::pi * 0.25 * spec.silo_diameter * spec.silo_diameter;
      const double volume = double(spec.particles) * 4.0 / 3.0 * std::numbers::pi * std::pow(r_max, 3);
      const double bed = std::min(volume / (0.6 * area), spec.fill_height);
      return {0.25 * bed, 0.5 * bed};
    }

    struct Config : runs::ExperimentHead // seeds: replicates per orifice
    {
      HopperSpec spec;
      std::map<std::string, std::size_t> lines; ///< of the entries hopper_scene() may refuse
    };

    Config read_config(const fs::path &file)
    {
      const std::string h = "Hopper/";
      const std::set<std::string> sections = {"Hopper"};
      const PrmConfig t(file, sections,
                        runs::experiment_entries(
                          "Hopper", {"Orifice diameters", "Silo diameter", "Particles",
                                     "Fill height", "End time", "Probe interval", "VTU interval",
                                     "Start time", "Start fraction", "End fraction", "Blocks"}));
      const std::string name = file.string();
      Config cfg;
      static_cast<runs::ExperimentHead &>(cfg) =
        runs::read_experiment_head(t, "Hopper", "output/hopper");
      cfg.spec.source = name;
      for (const char *e : {"Scene", "Silo diameter", "Fill height"})
        cfg.lines[h + e] = t.line(h + e);
      HopperSpec &s = cfg.spec;
      if (t.text(h + "Orifice diameters").empty())
        throw InputError(name, t.line(h + "Orifice diameters"), h + "Orifice diameters", "",
                         "not set", "at least two diameters > 0 [m], comma-separated");
      s.orifice_diameters = t.numbers(h + "Orifice diameters", "diameters > 0 [m], comma-separated");
      if (s.orifice_diameters.size() < 2)
        throw InputError(name, t.line(h + "Orifice diameters"), h + "Orifice diameters",
                         t.text(h + "Orifice diameters"), "one orifice: a Beverloo fit needs two",
                         "at least two diameters > 0 [m]");
      std::set<double> distinct;
      for (const double d : s.orifice_diameters)
        {
          if (!(d > 0.0))
            throw InputError(name, t.line(h + "Orifice diameters"), h + "Orifice diameters",
                             format(d), "not a diameter", "diameters > 0 [m]");
          if (!distinct.insert(d).second)
            throw InputError(name, t.line(h + "Orifice diameters"), h + "Orifice diameters",
                             format(d), "given twice", "distinct diameters");
        }
      s.silo_diameter = t.number(h + "Silo diameter", 0.1, 1e-6, 1e3, "0 < Silo diameter [m]");
      s.particles = (unsigned long)(t.integer(h + "Particles", 4000, 100, 1e7, "100 <= Particles <= 1e7"));
      s.fill_height = t.number(h + "Fill height", 0.2, 1e-6, 1e3, "0 < Fill height [m]");
      s.end_time = t.number(h + "End time", 3.0, 1e-6, 1e4, "0 < End time [s]");
      s.probe_interval =
        (unsigned long)(t.integer(h + "Probe interval", 20, 1, 1e9, "1 <= Probe interval [steps]"));
      s.vtu_interval = t.number(h + "VTU interval", 0.0, 0.0, 1e4, "0 <= VTU interval [s]");
      s.discharge.start_time = t.number(h + "Start time", 0.0, 0.0, 1e4, "0 <= Start time [s]");
      if (!(s.discharge.start_time < s.end_time))
        throw InputError(name, t.line(h + "Start time"), h + "Start time",
                         format(s.discharge.start_time), "not before End time",
                         "0 <= Start time < End time = " + format(s.end_time));
      s.discharge.start_fraction =
        t.number(h + "Start fraction", 0.2, 0.0, 1.0, "0 <= Start fraction < End fraction <= 1");
      s.discharge.end_fraction =
        t.number(h + "End fraction", 0.7, 0.0, 1.0, "0 <= Start fraction < End fraction <= 1");
      if (!(s.discharge.end_fraction > s.discharge.start_fraction))
        throw InputError(name, t.line(h + "End fraction"), h + "End fraction",
                         format(s.discharge.end_fraction), "not above Start fraction",
                         "0 <= Start fraction < End fraction <= 1");
      s.discharge.blocks = unsigned(t.integer(h + "Blocks", 5, 2, 1000, "2 <= Blocks <= 1000"));
      return cfg;
    }

    /// W^{2/5} against D with the fitted line, by gnuplot; a warning when it fails.
    void write_plot(const fs::path &dir, const std::vector<HopperRun> &runs,
                    const calibration::BeverlooFit &fit, const double rho_b, const double d,
                    const double g, std::ostream &log)
    {
      {
        std::ofstream data(dir / "beverloo.dat");
        for (const HopperRun &r : runs)
          {
            const double w = r.discharge.rate, e = r.discharge.uncertainty;
            // W^{2/5} and its error bar, (2/5) W^{-3/5} σ_W
            data << r.orifice_diameter * 1e3 << ' ' << std::pow(w, 0.4) << ' '
                 << 0.4 * std::pow(w, -0.6) * e << '\n';
          }
      }
      const double s = std::pow(fit.c * rho_b * std::sqrt(g), 0.4);
      std::ofstream gp(dir / "beverloo.gp");
      gp << "set terminal pngcairo size 800,600\nset output 'beverloo.png'\n"
         << "set xlabel 'orifice diameter D [mm]'\nset ylabel 'W^{2/5} [(kg/s)^{2/5}]'\n"
         << "set key top left\nset xrange [0:*]\nset yrange [0:*]\n"
         << "set title 'Beverloo fit: C = " << format(fit.c, "%.3f") << " +- "
         << format(fit.c_error, "%.3f") << ", k = " << format(fit.k, "%.2f") << " +- "
         << format(fit.k_error, "%.2f") << " (d = " << format(d * 1e3, "%.3g") << " mm)'\n"
         << "f(x) = x > " << fit.k * d * 1e3 << " ? " << s << " * (x * 1e-3 - " << fit.k * d
         << ") : 0\nset samples 400\n"
         << "plot 'beverloo.dat' using 1:2:3 with yerrorbars pt 7 ps 1.5 title 'measured "
            "(block averages)', f(x) with lines lw 2 title 'W = C rho_b sqrt(g) (D - k d)^{5/2}'\n";
      gp.close();
      const std::string cmd = "cd '" + dir.string() + "' && gnuplot beverloo.gp > gnuplot.log 2>&1";
      if (std::system(cmd.c_str()) != 0)
        log << "demfem hopper: warning: gnuplot did not make beverloo.png (see "
            << (dir / "gnuplot.log").string() << ")\n";
    }
  } // namespace

  double largest_radius(const Scene &material)
  {
    if (material.insertions.empty())
      return 0.0;
    return max_radius(material.insertions.front().size) * material.coarse_graining.scale_factor;
  }

  void write_orifice_plate_stl(const fs::path &file, const double half_width,
                               const double orifice_diameter, const unsigned int segments)
  {
    if (segments < 8 || segments % 8 != 0)
      throw InputError(file.string(), 0, "orifice polygon segments", std::to_string(segments),
                       "not a multiple of 8", "8, 16, 24, ...");
    const unsigned int n = segments;
    const double pi = std::numbers::pi;
    // the n-gon of circumradius ρ has the area (n/2) ρ² sin(2π/n) = π D²/4
    const double rho = 0.5 * orifice_diameter * std::sqrt(2.0 * pi / (n * std::sin(2.0 * pi / n)));
    if (!(orifice_diameter > 0.0) || !(rho < half_width))
      throw InputError(file.string(), 0, "orifice diameter", format(orifice_diameter),
                       "does not fit the plate", "0 < D < the plate width " + format(2 * half_width));
    std::ostringstream out;
    out.precision(17);
    out << "solid orifice_plate\n";
    auto facet = [&](const double (&a)[2], const double (&b)[2], const double (&c)[2]) {
      out << "facet normal 0 0 1\nouter loop\n";
      for (const double *p : {a, b, c})
        out << "vertex " << p[0] << ' ' << p[1] << " 0\n";
      out << "endloop\nendfacet\n";
    };
    for (unsigned int i = 0; i < n; ++i)
      {
        double hole[2][2], edge[2][2];
        for (unsigned int j = 0; j < 2; ++j)
          {
            const double phi = 2.0 * pi * double((i + j) % n) / n;
            const double c = std::cos(phi), s = std::sin(phi);
            hole[j][0] = rho * c;
            hole[j][1] = rho * s;
            // where the ray meets the square's boundary (the corners are rays: n % 8 == 0)
            const double t = half_width / std::max(std::abs(c), std::abs(s));
            edge[j][0] = t * c;
            edge[j][1] = t * s;
          }
        facet(hole[0], edge[0], edge[1]);
        facet(hole[0], edge[1], hole[1]);
      }
    out << "endsolid orifice_plate\n";
    fs::create_directories(file.parent_path());
    write_file_atomically(file, out.str());
  }

  Scene hopper_scene(const Scene &material, const HopperSpec &spec, const double orifice_diameter,
                     const fs::path &plate_stl)
  {
    const std::string &src = spec.source;
    if (material.insertions.empty())
      throw InputError(src, 0, "Hopper/Scene", "", "its scene has no insertion",
                       "a scene whose first insertion gives the material and size distribution");
    const Vector3 &g = material.gravity;
    if (!(g.z < 0.0) || std::hypot(g.x, g.y) > 1e-12 * std::abs(g.z))
      throw InputError(src, 0, "Hopper/Scene: Gravity",
                       format(g.x) + ", " + format(g.y) + ", " + format(g.z),
                       "the hopper's axis is z", "gravity along -z (0, 0, -g)");
    const double r_max = largest_radius(material);
    const double R = 0.5 * spec.silo_diameter;
    if (!(orifice_diameter + 8.0 * r_max < spec.silo_diameter))
      throw InputError(src, 0, "Hopper/Silo diameter", format(spec.silo_diameter),
                       "leaves less than 2 particle diameters on each side of the orifice of " +
                         format(orifice_diameter) + " m",
                       "> D + 8 r_max = " + format(orifice_diameter + 8.0 * r_max) + " m");
    if (!(spec.fill_height > 4.0 * r_max))
      throw InputError(src, 0, "Hopper/Fill height", format(spec.fill_height),
                       "lower than two particle diameters", "> 4 r_max = " + format(4.0 * r_max) + " m");

    // the orifices run as processes of their own, several at once: one thread each unless the
    // material scene asks for more (runs::experiment_scene)
    Scene s = runs::experiment_scene(material,
                                     "hopper discharge, orifice D = " + format(orifice_diameter) +
                                       " m (" + material.title + ")",
                                     "orifice diameter", orifice_diameter);
    s.time.end_time = spec.end_time;
    // the fill falls onto the floor at up to √(2 g H): a skin of 0.1 d (the default) rebuilds the
    // neighbour list every few steps; 0.6 r_max rebuilds it a third as often
    if (!(s.time.skin > 0.0))
      s.time.skin = 0.6 * r_max;
    s.output.vtu_interval = spec.vtu_interval;

    // the walls' card: the material scene's first wall's, else its particle card
    WallCommonSpec common = runs::template_wall_card(material);

    CylinderSpec silo;
    silo.common = common;
    silo.common.name = "silo";
    silo.axis_point = {0, 0, 0};
    silo.axis = {0, 0, 1};
    silo.radius = R;
    silo.side = CylinderSpec::Side::inside;
    s.cylinders.push_back(silo);

    MeshWallSpec floor;
    floor.common = common;
    floor.common.name = "floor";
    floor.stl_file = plate_stl.string();
    floor.merge_tolerance = 1e-9 * spec.silo_diameter;
    s.meshes.push_back(floor);

    InsertionSpec fill;
    fill.name = "fill";
    fill.kind = InsertionSpec::Kind::fill_cylinder;
    fill.material = material.insertions.front().material;
    fill.size = material.insertions.front().size;
    fill.cylinder_base = {0, 0, 0};
    fill.cylinder_axis = {0, 0, 1};
    fill.cylinder_radius = R;
    fill.cylinder_height = spec.fill_height;
    fill.target = InsertionSpec::Target::count;
    fill.count = spec.particles;
    s.insertions.push_back(fill);

    const double z_probe = -(0.5 * orifice_diameter + 4.0 * r_max);
    ProbeSpec flow;
    flow.name = "flow";
    flow.kind = ProbeSpec::Kind::mass_flow;
    flow.point = {0, 0, z_probe};
    flow.normal = {0, 0, -1}; // downwards: the discharge is positive
    flow.thickness = 4.0 * r_max;
    flow.every_n_steps = spec.probe_interval;
    s.probes.push_back(flow);

    ProbeSpec hopper;
    hopper.name = "hopper";
    hopper.kind = ProbeSpec::Kind::region;
    hopper.point = {-R, -R, 0.0};
    hopper.end_point = {R, R, spec.fill_height + 1e3 * spec.silo_diameter};
    hopper.every_n_steps = spec.probe_interval;
    s.probes.push_back(hopper);

    const std::array<double, 2> zb = bulk_box(spec, r_max);
    ProbeSpec bulk = hopper;
    bulk.name = "bulk";
    bulk.point.z = zb[0];
    bulk.end_point.z = zb[1];
    s.probes.push_back(bulk);

    OutletSpec out;
    out.name = "below";
    out.point = {0, 0, -(orifice_diameter + 20.0 * r_max)};
    out.normal = {0, 0, 1};
    out.every_n_steps = 100;
    s.outlets.push_back(out);
    return s;
  }

  HopperRun measure_hopper_run(const fs::path &directory, const Scene &scene,
                               const HopperSpec &spec, const double orifice_diameter)
  {
    HopperRun r;
    r.orifice_diameter = orifice_diameter;
    r.fill_height = spec.fill_height;
    double density = 0.0;
    for (const MaterialSpec &m : scene.materials)
      if (!scene.insertions.empty() && m.name == scene.insertions.front().material)
        density = m.density;
    const ProbeSpec *bulk_probe = nullptr;
    for (const ProbeSpec &p : scene.probes)
      if (p.name == "bulk")
        bulk_probe = &p;
    if (!(density > 0.0) || bulk_probe == nullptr)
      throw std::runtime_error("measure_hopper_run: not a scene of hopper_scene() (its fill's "
                               "material or its bulk probe is missing)");
    const fs::path hf = directory / "hopper.csv", ff = directory / "flow.csv",
                   bf = directory / "bulk.csv";
    const auto hopper = runs::read_columns(hf);
    const std::vector<double> &mass = runs::column(hopper, "mass_kg", hf);
    const std::vector<double> &count = runs::column(hopper, "n_particles", hf);
    r.inventory = mass.front();
    r.remaining = mass.back();
    if (!(count.front() > 0.0) || !(r.inventory > 0.0))
      throw std::runtime_error(hf.string() + ": no particles in the silo at the start");
    // the mass-equivalent diameter: m̄ = ρ π d³ / 6
    r.particle_diameter = std::cbrt(6.0 * (r.inventory / count.front()) / (std::numbers::pi * density));
    const auto flow = runs::read_columns(ff);
    const std::vector<double> &t = runs::column(flow, "time", ff);
    r.discharge = calibration::measure_discharge(t, runs::column(flow, "mass_flow_kg_per_s", ff),
                                                 r.inventory, spec.discharge);
    {
      const std::vector<double> &th = runs::column(hopper, "time", hf);
      auto nearest = [&](const double time) {
        return std::size_t(std::min_element(th.begin(), th.end(),
                                            [&](const double a, const double b) {
                                              return std::abs(a - time) < std::abs(b - time);
                                            }) -
                           th.begin());
      };
      const std::size_t i0 = nearest(r.discharge.window_start), i1 = nearest(r.discharge.window_end);
      if (i1 > i0)
        r.silo_rate = -(mass[i1] - mass[i0]) / (th[i1] - th[i0]);
    }
    const auto bulk = runs::read_columns(bf);
    const std::vector<double> &tb = runs::column(bulk, "time", bf);
    const std::vector<double> &mb = runs::column(bulk, "mass_kg", bf);
    const double r_max_box = 0.5 * spec.silo_diameter;
    const std::array<double, 2> zb = {bulk_probe->point.z, bulk_probe->end_point.z};
    const double volume = std::numbers::pi * r_max_box * r_max_box * (zb[1] - zb[0]);
    const double t0 = r.discharge.window_start,
                 t1 = t0 + 0.25 * (r.discharge.window_end - r.discharge.window_start);
    std::vector<double> rho;
    for (std::size_t i = 0; i < tb.size(); ++i)
      if (tb[i] >= t0 && tb[i] <= t1)
        rho.push_back(mb[i] / volume);
    if (rho.empty())
      throw std::runtime_error(bf.string() + ": no sample in the window's first quarter");
    double mean = 0.0, ss = 0.0;
    for (const double x : rho)
      mean += x / double(rho.size());
    for (const double x : rho)
      ss += (x - mean) * (x - mean);
    r.bulk_density = mean;
    r.bulk_density_error = rho.size() > 1 ? std::sqrt(ss / double(rho.size() - 1)) : 0.0;
    return r;
  }

  int hopper(const fs::path &config_file, const fs::path &exe, std::ostream &log)
  {
    const Config cfg = read_config(config_file);
    Scene material = runs::read_material_scene(cfg.scene);
    double density = 0.0;
    for (const MaterialSpec &m : material.materials)
      if (m.name == material.insertions.front().material)
        density = m.density;
    if (!(density > 0.0))
      throw InputError(cfg.scene.string(), 0, "Insertion 1/Material",
                       material.insertions.front().material, "not a material of the scene",
                       "the name of one of its materials");
    const double g = std::sqrt(material.gravity.x * material.gravity.x +
                               material.gravity.y * material.gravity.y +
                               material.gravity.z * material.gravity.z);

    // one run per orifice and seed, every scene checked before any run starts
    std::vector<runs::Job> jobs;
    std::vector<Scene> scenes;
    std::vector<double> run_orifice;
    std::vector<std::uint64_t> run_seed;
    const fs::path plates = fs::absolute(cfg.output / "plates");
    for (const double D : cfg.spec.orifice_diameters)
      {
        const fs::path stl = plates / ("plate-D" + format(D * 1e3, "%.4g") + "mm.stl");
        try
          {
            hopper_scene(material, cfg.spec, D, stl); // refuses a silo too narrow for D first
          }
        catch (const InputError &e)
          {
            // the template names the configuration's entry; give its line too
            const auto line = cfg.lines.find(e.parameter());
            if (e.line() != 0 || line == cfg.lines.end())
              throw;
            throw InputError(e.file(), line->second, e.parameter(), e.value(), e.problem(),
                             e.valid_range());
          }
        write_orifice_plate_stl(stl, 0.5 * cfg.spec.silo_diameter + 2.0 * largest_radius(material), D);
        for (unsigned int k = 0; k < cfg.seeds; ++k)
          {
            Scene s = hopper_scene(material, cfg.spec, D, stl);
            s.seed = material.seed + k;
            scenes.push_back(s);
            run_orifice.push_back(D);
            run_seed.push_back(s.seed);
            jobs.push_back(runs::make_job(s, cfg.output / "runs", "hopper",
                                          "orifice D = " + format(D) + " m" +
                                            (cfg.seeds > 1 ? ", seed " + std::to_string(s.seed) : "")));
          }
      }
    const std::size_t cached = std::count_if(jobs.begin(), jobs.end(), [](const runs::Job &j) { return j.cached; });
    log << "demfem hopper: " << cfg.spec.orifice_diameters.size() << " orifices"
        << (cfg.seeds > 1 ? " x " + std::to_string(cfg.seeds) + " seeds" : "") << ", " << cached
        << " cached, "
        << jobs.size() - cached << " to run, " << cfg.jobs << " at once; " << cfg.spec.particles
        << " particles, " << format(cfg.spec.end_time) << " s each\n";
    if (runs::run_jobs(jobs, exe, cfg.jobs, "hopper", log) == 130)
      return 130;

    std::vector<HopperRun> each; // every measured run
    std::vector<std::uint64_t> each_seed;
    std::vector<std::string> failures, warnings;
    for (std::size_t k = 0; k < jobs.size(); ++k)
      {
        const double D = run_orifice[k];
        if (jobs[k].failed)
          {
            failures.push_back("D = " + format(D) + " m: " + jobs[k].failure);
            continue;
          }
        try
          {
            HopperRun r = measure_hopper_run(jobs[k].directory, scenes[k], cfg.spec, D);
            log << "  D = " << format(D * 1e3) << " mm"
                << (cfg.seeds > 1 ? ", seed " + std::to_string(run_seed[k]) : "") << ": W = " << format(r.discharge.rate) << " +- "
                << format(r.discharge.uncertainty) << " kg/s (the silo's loss: "
                << format(r.silo_rate) << " kg/s) over t = "
                << format(r.discharge.window_start, "%.3f") << " .. "
                << format(r.discharge.window_end, "%.3f") << " s; rho_b = "
                << format(r.bulk_density, "%.1f") << " kg/m^3; " << format(r.remaining)
                << " of " << format(r.inventory) << " kg left in the silo\n";
            for (const std::string &w : r.discharge.warnings)
              warnings.push_back("D = " + format(D) + " m: " + w);
            each.push_back(r);
            each_seed.push_back(run_seed[k]);
          }
        catch (const std::exception &e)
          {
            failures.push_back("D = " + format(D) + " m: measurement: " + e.what());
            log << "demfem hopper: warning: " << failures.back() << "\n";
          }
      }
    // per orifice: one run as measured, or the replicates' means with W's error their standard
    // error s/√n (the scatter between seeds, which the block averages of one run do not see)
    std::vector<HopperRun> measured;
    std::vector<unsigned int> replicates;
    for (const double D : cfg.spec.orifice_diameters)
      {
        std::vector<const HopperRun *> of;
        for (const HopperRun &r : each)
          if (r.orifice_diameter == D)
            of.push_back(&r);
        if (of.empty())
          continue;
        HopperRun m = *of.front();
        const double n = double(of.size());
        if (of.size() > 1)
          {
            m.discharge.rate = m.silo_rate = m.bulk_density = m.remaining = m.particle_diameter = 0.0;
            m.discharge.discharged_mass = 0.0;
            for (const HopperRun *r : of)
              {
                m.discharge.rate += r->discharge.rate / n;
                m.silo_rate += r->silo_rate / n;
                m.bulk_density += r->bulk_density / n;
                m.remaining += r->remaining / n;
                m.particle_diameter += r->particle_diameter / n;
                m.discharge.discharged_mass += r->discharge.discharged_mass / n;
                m.discharge.window_start = std::min(m.discharge.window_start, r->discharge.window_start);
                m.discharge.window_end = std::max(m.discharge.window_end, r->discharge.window_end);
                m.discharge.window_closed_by_fraction =
                  m.discharge.window_closed_by_fraction && r->discharge.window_closed_by_fraction;
              }
            double ss = 0.0;
            for (const HopperRun *r : of)
              ss += std::pow(r->discharge.rate - m.discharge.rate, 2);
            m.discharge.uncertainty = std::sqrt(ss / (n - 1.0) / n);
          }
        measured.push_back(m);
        replicates.push_back(unsigned(of.size()));
      }
    fs::create_directories(cfg.output);
    {
      std::ostringstream csv;
      csv << "orifice_diameter_m,rate_kg_per_s,rate_error_kg_per_s,window_start_s,window_end_s,"
             "bulk_density_kg_per_m3,particle_diameter_m,inventory_kg,remaining_kg,"
             "discharged_by_probe_kg,silo_loss_rate_kg_per_s,seed\n";
      for (std::size_t i = 0; i < each.size(); ++i)
        {
        const HopperRun &r = each[i];
        csv << format(r.orifice_diameter, "%.17g") << ',' << format(r.discharge.rate, "%.17g")
            << ',' << format(r.discharge.uncertainty, "%.17g") << ','
            << format(r.discharge.window_start, "%.17g") << ','
            << format(r.discharge.window_end, "%.17g") << ',' << format(r.bulk_density, "%.17g")
            << ',' << format(r.particle_diameter, "%.17g") << ',' << format(r.inventory, "%.17g")
            << ',' << format(r.remaining, "%.17g") << ','
            << format(r.discharge.discharged_mass, "%.17g") << ','
            << format(r.silo_rate, "%.17g") << ',' << each_seed[i] << '\n';
        }
      write_file_atomically(cfg.output / "discharge.csv", csv.str());
    }
    if (measured.size() < 2)
      {
        log << "demfem hopper: only " << measured.size()
            << " orifice(s) gave a rate; a Beverloo fit needs 2:\n";
        for (const std::string &f : failures)
          log << "  " << f << "\n";
        return 1;
      }
    // one ρ_b and one d for the fit: the means over the orifices
    double rho_b = 0.0, d = 0.0;
    std::vector<double> D, W;
    for (const HopperRun &r : measured)
      {
        rho_b += r.bulk_density / double(measured.size());
        d += r.particle_diameter / double(measured.size());
        D.push_back(r.orifice_diameter);
        W.push_back(r.discharge.rate);
      }
    const calibration::BeverlooFit fit = calibration::fit_beverloo(D, W, d, rho_b, g);
    log << "demfem hopper: Beverloo fit over " << measured.size() << " orifices: C = "
        << format(fit.c, "%.4f") << " +- " << format(fit.c_error, "%.4f")
        << ", k = " << format(fit.k, "%.3f") << " +- " << format(fit.k_error, "%.3f")
        << " (rho_b = " << format(rho_b, "%.1f") << " kg/m^3, d = " << format(d * 1e3, "%.4g")
        << " mm, RMS misfit " << format(100.0 * fit.rms_relative, "%.2f") << " %)\n";
    for (const std::string &w : warnings)
      log << "demfem hopper: warning: " << w << "\n";

    std::ostringstream md;
    md << "# Hopper discharge report\n\nConfiguration: `" << config_file.string()
       << "`; material scene `" << cfg.scene.string() << "`. A flat-bottomed silo of diameter "
       << format(cfg.spec.silo_diameter) << " m, " << cfg.spec.particles
       << " particles filled at random up to " << format(cfg.spec.fill_height)
       << " m, discharging through a circular orifice for " << format(cfg.spec.end_time)
       << " s. W: the mean of " << cfg.spec.discharge.blocks
       << " block averages of the mass flow below the orifice, from "
       << format(100 * cfg.spec.discharge.start_fraction) << " % (and t >= "
       << format(cfg.spec.discharge.start_time) << " s) to "
       << format(100 * cfg.spec.discharge.end_fraction)
       << " % of the inventory discharged; +- "
       << (cfg.seeds > 1 ? "the standard error of the rates of " + std::to_string(cfg.seeds) +
                             " seeds (random fills) per orifice, their means in the table (an "
                             "orifice with one successful run: its block averages' standard error)"
                         : std::string("the block averages' standard error"))
       << ".\n\n"
       << "## Beverloo fit\n\nW = C rho_b sqrt(g) (D - k d)^(5/2): **C = " << format(fit.c, "%.4f")
       << " +- " << format(fit.c_error, "%.4f") << ", k = " << format(fit.k, "%.3f") << " +- "
       << format(fit.k_error, "%.3f") << "**, with rho_b = " << format(rho_b, "%.1f")
       << " kg/m^3 (mean over the orifices, measured in the silo) and d = "
       << format(d * 1e3, "%.4g") << " mm (mass-equivalent mean diameter); RMS misfit "
       << format(100.0 * fit.rms_relative, "%.2f") << " %.\n\n![Beverloo](beverloo.png)\n\n"
       << "| D [mm] | D/d | W [kg/s] | +- | the silo's loss rate [kg/s] | window [s] | rho_b "
          "[kg/m^3] | inventory [kg] | left [kg] | passed the probe [kg] |"
       << (cfg.seeds > 1 ? " runs |" : "") << "\n|---|---|---|---|---|---|---|---|---|---|"
       << (cfg.seeds > 1 ? "---|" : "") << "\n";
    for (std::size_t i = 0; i < measured.size(); ++i)
      {
      const HopperRun &r = measured[i];
      md << "| " << format(r.orifice_diameter * 1e3, "%.4g") << " | "
         << format(r.orifice_diameter / r.particle_diameter, "%.3g") << " | "
         << format(r.discharge.rate, "%.5g") << " | " << format(r.discharge.uncertainty, "%.2g")
         << " | " << format(r.silo_rate, "%.5g") << " | " << format(r.discharge.window_start, "%.3f") << " .. "
         << format(r.discharge.window_end, "%.3f") << (r.discharge.window_closed_by_fraction ? "" : " (run ended)")
         << " | " << format(r.bulk_density, "%.1f") << " | " << format(r.inventory, "%.4g")
         << " | " << format(r.remaining, "%.4g") << " | "
         << format(r.discharge.discharged_mass, "%.4g") << " |"
         << (cfg.seeds > 1 ? " " + std::to_string(replicates[i]) + " |" : "") << "\n";
      }
    if (!failures.empty() || !warnings.empty())
      {
        md << "\n## Failures and warnings\n\n";
        for (const std::string &f : failures)
          md << "- failed: " << f << "\n";
        for (const std::string &w : warnings)
          md << "- " << w << "\n";
      }
    write_file_atomically(cfg.output / "report.md", md.str());
    write_plot(fs::absolute(cfg.output), measured, fit, rho_b, d, g, log);
    log << "demfem hopper: report: " << (cfg.output / "report.md").string() << "\n";
    return 0;
  }
} // namespace app
