/// @file
/// `demfem check`: what a scene derives, printed without running it.

#include <app/input_error.h>
#include <app/run.h>
#include <app/scene_builder.h>

#include "structure.h"

#include <dem/contact/cohesion/capillary.h>
#include <dem/contact/interaction_coefficients.h>
#include <dem/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <ostream>

namespace app
{
  namespace
  {
    std::string g(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.4g", v);
      return b;
    }

    double sphere_mass(const double r, const double rho)
    {
      return 4.0 / 3.0 * std::numbers::pi * r * r * r * rho;
    }

    /// Radius range and count per material at t = 0 and what pours may add.
    struct Range
    {
      double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
      std::size_t n_initial = 0;
      double n_poured = 0.0;
      bool present() const { return hi > 0; }
    };
  } // namespace

  void check_scene(const Scene &scene, const std::filesystem::path &scene_file,
                   const SourceMap *source, std::ostream &out)
  {
    std::vector<BuiltStructure> structures;
    std::vector<dem::MeshWall> surfaces;
    // the structures' common step (coupling::StaggeredScheme): the smallest they ask for
    double common_step = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < scene.structures.size(); ++k)
      {
        structures.push_back(build_structure(scene.structures[k],
                                             "Structure " + std::to_string(k + 1), scene,
                                             scene_file, source));
        surfaces.push_back(structures.back().surface);
        if (scene.structures[k].model == StructureSpec::Model::deformable)
          common_step = std::min(common_step, structures.back().options.structure_step);
      }
    BuiltScene built = build_scene(scene, scene_file, source, std::move(surfaces));
    const dem::System &s = built.system;
    const double scale = scene.coarse_graining.scale_factor;

    std::vector<Range> range(s.materials.size());
    for (std::size_t i = 0; i < s.particles.n_particles(); ++i)
      {
        Range &r = range[s.particles.material[i]];
        r.lo = std::min(r.lo, s.particles.radius[i]);
        r.hi = std::max(r.hi, s.particles.radius[i]);
        ++r.n_initial;
      }
    double n_poured = 0.0;
    for (const InsertionSpec &in : scene.insertions)
      if (in.kind == InsertionSpec::Kind::pour)
        {
          std::size_t m = 0;
          while (scene.materials[m].name != in.material)
            ++m;
          Range &r = range[m];
          r.lo = std::min(r.lo, min_radius(in.size) * scale);
          r.hi = std::max(r.hi, max_radius(in.size) * scale);
          // a pour runs from its start to its stop or the end of the run, whichever is first
          double n = in.rate * std::max(0.0, std::min(in.stop_time, scene.time.end_time) -
                                                 in.start_time);
          if (in.rate_kind == InsertionSpec::RateKind::mass)
            {
              // the mean sphere mass of the distribution, from a sample (not the run's stream)
              Random sample(12345);
              double mass = 0.0;
              constexpr int n_sample = 4000;
              for (int k = 0; k < n_sample; ++k)
                mass +=
                    sphere_mass(sample_radius(in.size, sample) * scale, scene.materials[m].density);
              n /= mass / n_sample;
            }
          if (in.max_particles > 0)
            n = std::min(n, double(in.max_particles));
          r.n_poured += n;
          n_poured += n;
        }

    out << "scene            " << scene_file.string()
        << (scene.title.empty() ? "" : "  \"" + scene.title + "\"") << "\n";
    out << "particles        " << s.particles.n_particles() << " at t = 0";
    if (!built.pours.empty())
      out << ", about " << std::llround(n_poured) << " more from " << built.pours.size()
          << " pour(s) (batches every " << g(built.pours.front().pour.interval()) << " s)";
    out << "\n";
    for (std::size_t m = 0; m < range.size(); ++m)
      if (range[m].present())
        out << "  " << s.materials[m].name << ": radius " << g(range[m].lo) << " .. "
            << g(range[m].hi) << " m, " << range[m].n_initial << " at t = 0\n";

    // the law composition, from a stepper made for the scene (with pour particles if it starts
    // empty)
    dem::System probe = s;
    for (const ScheduledPour &p : built.pours)
      probe.add_particle(dem::Vec3(0, 0, 1e6 + 10.0 * probe.particles.n_particles()),
                         range[p.material].hi, p.material, dem::Vec3::Zero(), p.convention);
    std::string composition;
    try
      {
        composition = dem::make_stepper(probe, built.options)->composition();
      }
    catch (const dem::InvalidParameter &e)
      {
        throw InputError(scene_file.string(), 0, e.parameter(), "", e.what());
      }
    out << "contact law      " << composition << "\n";
    out << "conventions      lever arm of friction: "
        << (s.contact.lever_arm == dem::LeverArm::radius ? "radius r"
                                                         : "contact point (r - d/2, walls r - d)")
        << "; rolling torque eq. (9) M_r = r FRICR F_n with r = "
        << (s.contact.rolling_radius == dem::RollingRadius::particle
              ? "each sphere's own radius"
              : "R* = r1 r2/(r1 + r2) for both")
        << (s.contact.rolling_model == dem::RollingModel::epsd
              ? " as the cap of an EPSD rolling spring k_r = k_t r^2 (Ai et al. 2011), damping "
                "ratio " + std::to_string(s.contact.rolling_damping)
              : std::string())
        << (s.contact.normal == dem::NormalModel::hertz
              ? (s.contact.particle.tdamp > 0.0
                   ? "; tangential dashpot 2 TDAMP sqrt(m* k_t) (TDAMP of the Mindlin spring)"
                   : "; tangential dashpot gamma(e) sqrt(m* k_t) (Tsuji, TDAMP = 0)")
              : "")
        << "\n";

    const bool hertz = s.contact.normal == dem::NormalModel::hertz;
    out << (hertz ? "pairs (Hertz-Mindlin: stiffness k = dF/dd and damping D = gamma sqrt(m* k) "
                    "at an overlap of 1 % of R*)\n"
                  : "pairs (eq. 5: K_n, K_t = SHEARK K_n; eq. 7: D = 2 DAMP sqrt(m* K))\n");
    auto stiffness = [&](const dem::InteractionCoefficients &c, const double r1, const double r2,
                         const bool wall, double &kn, double &kt, double &r_star) {
      r_star = wall ? r1 : r1 * r2 / (r1 + r2);
      if (hertz)
        {
          const double d = 0.01 * r_star;
          kn = 2.0 * c.e_star * std::sqrt(r_star * d);
          kt = 8.0 * c.g_star * std::sqrt(r_star * d);
        }
      else
        {
          kn = c.normk < 0 ? -c.normk
               : wall
                   ? c.normk * c.kappa_i * r1
                   : c.normk * c.kappa_i * r1 * c.kappa_j * r2 / (c.kappa_i * r1 + c.kappa_j * r2);
          kt = c.sheark * kn;
        }
    };
    for (std::size_t a = 0; a < range.size(); ++a)
      for (std::size_t b = a; b < range.size(); ++b)
        {
          if (!range[a].present() || !range[b].present())
            continue;
          const auto c = dem::make_coefficients(s.contact, s.contact.particle, s.materials[a],
                                                &s.materials[b]);
          auto radii = [](const Range &r) {
            return r.lo == r.hi ? std::vector<double>{r.lo} : std::vector<double>{r.lo, r.hi};
          };
          for (const double r1 : radii(range[a]))
            for (const double r2 : radii(range[b]))
              {
                if (a == b && r2 < r1)
                  continue; // the same pairing as (r2, r1)
                double kn, kt, rs;
                stiffness(c, r1, r2, false, kn, kt, rs);
                const double m1 = sphere_mass(r1, s.materials[a].density),
                             m2 = sphere_mass(r2, s.materials[b].density);
                const double m_star = m1 * m2 / (m1 + m2);
                out << "  " << s.materials[a].name << " r=" << g(r1) << " / " << s.materials[b].name
                    << " r=" << g(r2) << ": K_n = " << g(kn) << " N/m, K_t = " << g(kt)
                    << " N/m, D_n = " << g(c.normal_damping * std::sqrt(m_star * kn))
                    << " N s/m, D_t = " << g(c.tangential_damping * std::sqrt(m_star * kt))
                    << " N s/m\n";
                if (s.contact.capillary.wet)
                  {
                    // cohesion/capillary.h: F0 = 4 pi R* gamma cos(theta), s_rupt (Lian et al.)
                    const double r_min = std::min(r1, r2);
                    const auto bridge =
                      dem::contact::cohesion::Capillary::bridge(c, rs, r_min);
                    out << "    liquid bridge: F0 = " << g(bridge.force_at_touch)
                        << " N at touch (" << g(bridge.force_at_touch / (std::min(m1, m2) * 9.81))
                        << " x the smaller sphere's weight at 9.81 m/s^2), V = "
                        << g(c.capillary_volume * r_min * r_min * r_min)
                        << " m^3, rupture distance " << g(bridge.rupture) << " m ("
                        << g(bridge.rupture / r_min) << " x r_min)\n";
                  }
              }
        }
    if (s.walls.n_walls() > 0)
      out << "walls\n";
    for (unsigned w = 0; w < s.walls.n_walls(); ++w)
      {
        const dem::WallCommon &wall = s.walls.common(w);
        for (std::size_t m = 0; m < range.size(); ++m)
          {
            if (!range[m].present())
              continue;
            const auto c = dem::make_coefficients(
                s.contact, wall.coupling, s.materials[m],
                wall.material >= 0 ? &s.materials[std::size_t(wall.material)] : nullptr);
            const double r = range[m].lo;
            double kn, kt, rs;
            stiffness(c, r, r, true, kn, kt, rs);
            const double mass = sphere_mass(r, s.materials[m].density);
            out << "  " << wall.name << " / " << s.materials[m].name << " r=" << g(r)
                << ": K_n = " << g(kn) << " N/m, K_t = " << g(kt)
                << " N/m, D_n = " << g(c.normal_damping * std::sqrt(mass * kn)) << " N s/m\n";
            if (s.contact.capillary.wet) // planes and cylinders: meshes are dry
              {
                const auto bridge = dem::contact::cohesion::Capillary::bridge(c, r, r);
                out << "    liquid bridge: F0 = " << g(bridge.force_at_touch) << " N at touch ("
                    << g(bridge.force_at_touch / (mass * 9.81))
                    << " x the sphere's weight at 9.81 m/s^2), rupture distance " << g(bridge.rupture) << " m\n";
              }
          }
      }

    const double dt = built.options.time_step;
    out << "critical step    " << g(built.critical.limit) << " s (" << built.critical.governing
        << ")\n";
    out << "chosen step      " << g(dt) << " s = " << g(dt / built.critical.limit)
        << " x critical; " << std::llround(std::ceil(scene.time.end_time / dt * (1 - 1e-9)))
        << " steps to t = " << g(scene.time.end_time) << " s\n";
    out << "expected accuracy rebound restitution within " << g(100.0 * built.accuracy.restitution_error)
        << " % at this step (measured error map, README \"Time step\"); within 1 % up to "
        << "Critical fraction " << g(built.accuracy.largest_accurate_fraction)
        << (built.accuracy.creates_energy ? "; this step can create energy" : "") << "\n";

    // memory: particle arrays (5 vectors, 4 scalars, material, id), the stepper's per-particle
    // state (predicted velocities, wall history per wall) and about 8 neighbour entries per
    // particle in a dense packing (two indices, a history vector and a force slot each)
    const double n = double(s.particles.n_particles()) + n_poured;
    const double per_particle = 5 * 24 + 4 * 8 + 4 + 8 + 2 * 24 + 24.0 * s.walls.n_walls() + 8 * 64;
    out << "memory estimate  about " << g(n * per_particle / 1048576.0) << " MiB for "
        << std::llround(n) << " particles (" << g(per_particle) << " bytes each)\n";
    for (const BuiltStructure &built_structure : structures)
      {
        const BuiltStructure *structure = &built_structure;
        const StructureSpec &t = *structure->spec;
        const fem_plugin::ExplicitSolid &solid = *structure->solid;
        const fem_plugin::StableStep &st = solid.stable_step();
        out << "structure        '" << t.name << "' ("
            << (t.model == StructureSpec::Model::deformable ? "deformable" : "rigid mesh wall")
            << "): " << solid.n_cells() << " cells of Q" << solid.degree() << ", "
            << solid.n_dofs() << " dofs, " << solid.n_faces() << " coupled faces on "
            << solid.n_nodes() << " nodes, "
            << (t.law == StructureLaw::st_venant_kirchhoff ? "St. Venant-Kirchhoff" : "linear")
            << (t.pretension > 0 ? ", pretension " + g(t.pretension) + " N" : std::string())
            << ", internal force by "
            << (solid.stiffness_operator() == fem_plugin::StiffnessOperator::trilinos_matrix
                  ? "the assembled matrix"
                : solid.stiffness_operator() == fem_plugin::StiffnessOperator::fe_evaluation
                  ? "deal.II's FEEvaluation"
                  : "the batched matrix-free kernel")
            << "\n";
        if (t.mesh_kind == StructureSpec::MeshKind::belt)
          {
            const double centre = t.centre_width > 0 ? t.centre_width : t.belt_width / 3.0;
            out << "belt             " << g(t.belt_length) << " m long, " << g(t.belt_width)
                << " m wide, " << g(t.belt_thickness) << " m thick; "
                << (t.trough_angle > 0 && centre < t.belt_width
                        ? "troughed at " + g(t.trough_angle) + " deg on a " + g(centre) +
                              " m centre roll"
                        : std::string("flat"))
                << "; " << t.idler_positions.size() << " idler station(s)";
            for (std::size_t k = 0; k < t.idler_positions.size(); ++k)
              out << (k == 0 ? " at x = " : ", ") << g(t.idler_positions[k]);
            out << (t.idler_positions.empty() ? "" : " m from the tail end (ids 6 + 3k centre, "
                                                     "7 + 3k and 8 + 3k wings)");
            const Vector3 &d = t.mesh_shift;
            if (d.x != 0 || d.y != 0 || d.z != 0)
              out << "; tail end shifted to (" << g(d.x) << ", " << g(d.y) << ", " << g(d.z)
                  << ") m";
            out << "\n";
          }
        {
          std::string held, rolls;
          for (const SupportSpec &q : t.supports)
            {
              std::string &list = q.roll ? rolls : held;
              list += (list.empty() ? "" : ", ") + std::to_string(q.boundary_id);
            }
          if (!held.empty() || !rolls.empty())
            out << "supports         " << (held.empty() ? "" : "fixed components on ids " + held)
                << (!held.empty() && !rolls.empty() ? "; " : "")
                << (rolls.empty() ? ""
                                  : "rolls (compression only, along each face's normal, k = " +
                                        g(t.roll_stiffness) + " Pa/m) on ids " + rolls)
                << "\n";
        }
        if (t.model == StructureSpec::Model::deformable)
          {
            // the coupled stable step for every size the run will hold
            const coupling::CoupledStableStep c = coupling::coupled_stable_step(
                probe, solid, structure->options.surface, structure->options.surface_material);
            const double own_step = structure->options.structure_step, dt_s = common_step;
            const double dt_d = built.options.time_step;
            const double m = std::max(1.0, std::ceil(dt_s / dt_d * (1.0 - 1e-12)));
            if (own_step > dt_s * (1.0 + 1e-9))
              out << "common step      " << g(dt_s) << " s: another structure asks for less "
                  << "than this one's " << g(own_step) << " s, and all advance together\n";
            out << "structure step   " << g(dt_s) << " s = " << g(dt_s / st.limit)
                << " x its stable step " << g(st.limit) << " s (Lanczos, " << st.n_iterations
                << " products; element wave speed " << g(st.wave_speed)
                << (st.unscaled_limit > 0 ? " s, without the mass scaling)\n" : " s)\n");
            if (st.unscaled_limit > 0)
              out << "mass scaling     added thickness mass " << g(t.added_thickness_mass)
                  << ": stable step " << g(st.limit) << " s against " << g(st.unscaled_limit)
                  << " s without (x" << g(st.limit / st.unscaled_limit) << "); highest mode "
                  << g(st.omega_max) << " rad/s, " << g(st.omega_max * built.critical.limit / 2.0)
                  << " x the stiffest contact's 2/critical step\n";
            for (const std::string &w : mass_scaling_warnings(*structure, built.critical.limit))
              out << "warning: " << w << "\n";
            if (dt_s > c.limit)
              {
                // refused as `demfem run` refuses it
                const std::string entry =
                    structure->section + "/" +
                    (t.time_step > 0 ? "Time step" : "Time step fraction");
                throw InputError(scene_file.string(), source ? source->line_of(entry) : 0, entry,
                                 g(t.time_step > 0 ? t.time_step : t.time_step_fraction),
                                 "the structure step " + g(dt_s) +
                                     " s is above the coupled stable step (" + c.governing + ")",
                                 "a structure step <= " + g(c.limit) + " s");
              }
            out << "coupled step     limit " << g(c.limit) << " s (" << c.governing << ")\n";
            out << "DEM sub-steps    " << g(m) << " of " << g(dt_s / m)
                << " s per structure step (DEM step " << g(dt_d) << " s); "
                << std::llround(std::ceil(scene.time.end_time / dt_s * (1 - 1e-9)))
                << " structure steps to t = " << g(scene.time.end_time) << " s\n";
            // about 14 distributed vectors of the dofs (u, v, a, f_int, f_ext, mass, ...) and
            // the matrix-free data (quadrature-point geometry, about 100 doubles per cell)
            out << "structure memory about "
                << g((14.0 * 8.0 * double(solid.n_dofs()) + 800.0 * double(solid.n_cells()) *
                                                                std::pow(solid.degree() + 1, 3)) /
                     1048576.0)
                << " MiB\n";
          }
      }
    out << "skin             " << g(built.options.skin) << " m\n";
    if (built.scale_number > 0)
      out << "scale number     S_n = " << g(built.scale_number) << " ("
          << scene.coarse_graining.length_name << " / largest radius, eq. 4)\n";
    for (const std::string &w : built.warnings)
      out << "warning: " << w << "\n";
  }
} // namespace app
