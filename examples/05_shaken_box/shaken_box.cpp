// A closed, tilted, shaken box of mesh walls with 2000 particles: none may leave it.
//
//   shaken_box [--output-dir DIR] [--particles N] [--steps N] [--threads N]
//
// The box (side 0.15 m) is one closed, conforming mesh wall: six sides of 5 × 5 cells, three of
// bilinear quads and three of triangles, their nodes merged along the edges and corners. It is
// tilted by 20° about x and shaken along (1, 0, 1)/√2 with amplitude 5 mm at 10 Hz (peak
// acceleration 2 g), a node-wise prescribed motion through coupling::PrescribedMotionPlugin and the
// staggered scheme (one DEM step per structure step). The particles (r = 4 mm, glass) start on a
// lattice inside it and are thrown against every side, edge and corner.
//
// Every 1000 steps the driver counts the particles whose centre is outside the box (in the box's
// own frame) and the largest particle–surface overlap; it writes DIR/shaken_box.csv with these and
// the scheme's diagnostics (surface load, interface energy), and exits with 1 if any particle left.
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace
{
  using dem::Vec3;

  constexpr double side = 0.15;       // box edge [m]
  constexpr unsigned int cells = 5;   // per side and direction
  constexpr double radius = 0.004;    // particle radius [m]
  constexpr double tilt = 20.0;       // about x [deg]
  constexpr double amplitude = 0.005; // [m]
  constexpr double frequency = 10.0;  // [Hz]

  /// The six sides of the cube [−L/2, L/2]³, merged into one closed, conforming mesh.
  dem::MeshWall closed_box()
  {
    dem::MeshWall box;
    box.name = "box";
    const double h = 0.5 * side;
    // (corner, edge_u, edge_v) of each side; quads on three, triangles on the other three
    const Vec3 sides[6][3] = {
        {Vec3(-h, -h, -h), Vec3(side, 0, 0), Vec3(0, side, 0)}, // bottom
        {Vec3(-h, -h, h), Vec3(side, 0, 0), Vec3(0, side, 0)},  // top
        {Vec3(-h, -h, -h), Vec3(side, 0, 0), Vec3(0, 0, side)}, // front
        {Vec3(-h, h, -h), Vec3(side, 0, 0), Vec3(0, 0, side)},  // back
        {Vec3(-h, -h, -h), Vec3(0, side, 0), Vec3(0, 0, side)}, // left
        {Vec3(h, -h, -h), Vec3(0, side, 0), Vec3(0, 0, side)},  // right
    };
    std::int64_t id = 0;
    for (int s = 0; s < 6; ++s)
      {
        using Meshing = coupling::PrescribedMotionPlugin::Meshing;
        const auto grid = coupling::PrescribedMotionPlugin::plane_grid(
            sides[s][0], sides[s][1], sides[s][2], cells, cells,
            s % 2 == 0 ? Meshing::quads : Meshing::triangles);
        const auto offset = static_cast<std::uint32_t>(box.node_position.size());
        for (const Vec3 &x : grid.reference_positions())
          box.node_position.push_back(x);
        for (coupling::SurfaceFace f : grid.face_list())
          {
            for (unsigned int i = 0; i < f.n_nodes; ++i)
              f.nodes[i] += offset;
            box.faces.push_back({f.nodes, f.n_nodes, id++});
          }
      }
    dem::merge_coincident_nodes(box, 1e-9 * side);
    return box;
  }

  struct Options
  {
    std::filesystem::path output_dir = "output/05_shaken_box";
    unsigned int particles = 2000;
    unsigned long steps = 100000;
    unsigned int threads = 0;
  };

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int k = 1; k < argc; ++k)
      {
        const std::string a = argv[k];
        const bool has_value = k + 1 < argc;
        if (a == "--output-dir" && has_value)
          o.output_dir = argv[++k];
        else if (a == "--particles" && has_value)
          o.particles = static_cast<unsigned int>(std::stoul(argv[++k]));
        else if (a == "--steps" && has_value)
          o.steps = std::stoul(argv[++k]);
        else if (a == "--threads" && has_value)
          o.threads = static_cast<unsigned int>(std::stoul(argv[++k]));
        else
          {
            std::cerr << "usage: shaken_box [--output-dir DIR] [--particles N] [--steps N] "
                         "[--threads N]\n";
            std::exit(2);
          }
      }
    return o;
  }
} // namespace

int main(int argc, char **argv)
{
  const Options opt = parse(argc, argv);
  std::filesystem::create_directories(opt.output_dir);

  dem::System s;
  s.add_material({"glass", 1e8, 0.3, 2500.0});
  s.gravity = Vec3(0, 0, -9.81);
  s.contact.particle.ndamp = 0.3;
  s.contact.particle.fric = 0.3;

  // the box's pose: x = R x₀ + A sin(Ω t) e, v = A Ω cos(Ω t) e
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(tilt * std::numbers::pi / 180.0, Vec3::UnitX()).toRotationMatrix();
  const Vec3 e = Vec3(1, 0, 1).normalized();
  const double omega = 2.0 * std::numbers::pi * frequency;

  // particles on a lattice of spacing 2.5 r inside the box, in its frame
  const double spacing = 2.5 * radius;
  const int per_row = static_cast<int>((side - 2.0 * radius) / spacing);
  for (int k = 0; s.particles.n_particles() < opt.particles; ++k)
    for (int j = 0; j < per_row && s.particles.n_particles() < opt.particles; ++j)
      for (int i = 0; i < per_row && s.particles.n_particles() < opt.particles; ++i)
        {
          const Vec3 local =
              Vec3(-0.5 * side, -0.5 * side, -0.5 * side) +
              Vec3(radius + 0.5 * spacing, radius + 0.5 * spacing, radius + 0.5 * spacing) +
              spacing * Vec3(i, j, k);
          if (local.z() > 0.5 * side - radius - 0.5 * spacing)
            {
              std::cerr << "shaken_box: " << opt.particles << " particles do not fit\n";
              return 2;
            }
          s.add_particle(R * local, radius, 0);
        }

  auto box = coupling::PrescribedMotionPlugin::from_mesh(closed_box());
  box.set_deformation(
      [&](const Vec3 &x0, const double t) {
        return Vec3(R * x0 + amplitude * std::sin(omega * t) * e);
      },
      [&](const Vec3 &, const double t) {
        return Vec3(amplitude * omega * std::cos(omega * t) * e);
      });

  dem::StepperOptions o;
  o.time_step_fraction = 0.1;
  o.n_threads = opt.threads;
  coupling::StaggeredOptions so;
  so.surface.ndamp = 0.3;
  so.surface.fric = 0.3;
  so.surface_name = "box";
  try
    {
      coupling::StaggeredScheme scheme(s, box, o, so);
      std::printf("box: %zu nodes, %zu faces; %u particles; Δt = %.3e s (critical %.3e s: %s); "
                  "%lu steps = %.3f s, %.1f shaking periods\n",
                  box.n_nodes(), box.n_faces(), s.particles.n_particles(), scheme.substep(),
                  scheme.stepper().critical_time_step().limit,
                  scheme.stepper().critical_time_step().governing.c_str(), opt.steps,
                  opt.steps * scheme.substep(), opt.steps * scheme.substep() * frequency);

      std::ofstream csv(opt.output_dir / "shaken_box.csv");
      csv << "step,n_outside,largest_overlap_fraction,kinetic_energy,";
      coupling::StaggeredScheme::write_csv_header(csv);
      const auto t0 = std::chrono::steady_clock::now();
      unsigned long worst_outside = 0;
      double worst_overlap = 0.0;
      std::vector<dem::MeshContact> contacts;
      const unsigned long chunk = 1000;
      for (unsigned long done = 0; done < opt.steps;)
        {
          const unsigned long n = std::min(chunk, opt.steps - done);
          scheme.advance(n);
          done += n;
          // in the box frame: R^T (x − A sin(Ω t) e) must lie inside the cube
          const Vec3 shift = amplitude * std::sin(omega * box.time()) * e;
          unsigned long outside = 0;
          double overlap = 0.0;
          for (dem::Index p = 0; p < s.particles.n_particles(); ++p)
            {
              const Vec3 local = R.transpose() * (s.particles.position[p] - shift);
              outside += local.cwiseAbs().maxCoeff() > 0.5 * side;
              scheme.surface().contacts(s.particles.position[p], radius, contacts);
              for (const dem::MeshContact &c : contacts)
                overlap = std::max(overlap, c.overlap / radius);
            }
          worst_outside = std::max(worst_outside, outside);
          worst_overlap = std::max(worst_overlap, overlap);
          csv << done << ',' << outside << ',' << overlap << ',' << s.particles.kinetic_energy()
              << ',';
          scheme.write_csv_row(csv);
          if (done % (opt.steps / 10 < chunk ? chunk : opt.steps / 10 / chunk * chunk) == 0)
            std::printf("step %7lu  t = %.4f s  outside %lu  largest overlap %.3f r  KE %.4e J  "
                        "interface energy error %.3e J\n",
                        done, scheme.time(), outside, overlap, s.particles.kinetic_energy(),
                        scheme.energy().error());
        }
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%lu steps of %u particles in %.1f s (%.2e particle-steps/s); at most %lu "
                  "outside the box, largest overlap %.3f r\n",
                  opt.steps, s.particles.n_particles(), wall,
                  double(opt.steps) * s.particles.n_particles() / wall, worst_outside,
                  worst_overlap);
      if (worst_outside > 0)
        {
          std::printf("FAILED: particles left the box\n");
          return 1;
        }
      std::printf("OK: no particle left the box\n");
    }
  catch (const std::exception &ex)
    {
      std::cerr << "shaken_box: " << ex.what() << '\n';
      return 2;
    }
  return 0;
}
