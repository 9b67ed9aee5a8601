// Checkpoints restart bitwise: a run of N steps equals a run of k steps, a checkpoint, a fresh
// System + Stepper built from the same scene, a restore, and N − k more steps — positions,
// velocities, angular velocities, wall loads and the energy tally to the last bit. The scene has
// friction and rolling friction against particles, an infinite plane with a conveyor surface
// velocity, bounded side planes and a moving mesh wall, and neighbour rebuilds after the
// checkpoint. Run for the 6-DOF linear law, the 3-DOF linear law and Hertz–Mindlin. Then every
// refusal (missing file, not a checkpoint, wrong version, truncated, corrupt, another scene,
// another stepper) is checked with its message.
#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

namespace
{
  namespace fs = std::filesystem;

  enum class Law
  {
    linear_6dof, ///< linear LS-DYNA law with friction and rolling friction
    linear_3dof, ///< linear law, frictionless: no rotations
    hertz_6dof   ///< Hertz–Mindlin with friction and rolling friction
  };

  struct Scene
  {
    dem::System system;
    std::unique_ptr<dem::Stepper> stepper;
  };

  constexpr double radius = 2e-3, box = 0.03; // [m]

  /// 64 spheres falling into a box: floor with a conveyor surface velocity, two bounded side
  /// planes (y = 0 and y = box), an infinite plane x = 0, and a mesh wall near x = box moving
  /// towards the particles.
  std::unique_ptr<Scene> make_scene(const Law law, const unsigned int n_threads = 1,
                                    const double dt_fraction = 0.1,
                                    const dem::EnergyTracking energy = dem::EnergyTracking::on)
  {
    auto sc = std::make_unique<Scene>();
    dem::System &s = sc->system;
    const unsigned m = s.add_material({"grain", 1e7, 0.3, 2500.0});
    s.gravity = dem::Vec3(0, 0, -9.81);
    s.contact.normal =
      law == Law::hertz_6dof ? dem::NormalModel::hertz : dem::NormalModel::linear_lsdyna;
    dem::InteractionParameters card;
    card.ndamp = 0.3;
    card.tdamp = 0.3;
    card.normk = -2000.0;
    card.restitution = 0.5;
    if (law != Law::linear_3dof)
      {
        card.fric = 0.4;
        card.fricr = 0.05;
      }
    s.contact.particle = card;

    auto floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    floor.name = "conveyor";
    floor.surface_velocity = dem::Vec3(0.05, 0.0, 0.0);
    floor.coupling = card;
    s.walls.planes.push_back(floor);
    auto back = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitX());
    back.name = "back";
    back.coupling = card;
    s.walls.planes.push_back(back);
    for (const double y : {0.0, box})
      {
        auto side = dem::PlaneWall::rectangle(dem::Vec3(0.5 * box, y, 0.5 * box),
                                              dem::Vec3::UnitX(), dem::Vec3::UnitZ(), 0.5 * box,
                                              0.5 * box);
        side.name = y == 0.0 ? "left" : "right";
        side.coupling = card;
        s.walls.planes.push_back(side);
      }
    // mesh wall x = box: a 3 × 3 grid of nodes, 8 triangles, moving in −x
    dem::MeshWall mesh;
    mesh.name = "plate";
    mesh.coupling = card;
    mesh.velocity = dem::Vec3(-0.02, 0, 0);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        mesh.node_position.emplace_back(box, 0.5 * box * j, 0.5 * box * k);
    for (std::uint32_t k = 0; k < 2; ++k)
      for (std::uint32_t j = 0; j < 2; ++j)
        {
          const std::uint32_t a = 3 * k + j, b = a + 1, c = a + 4, d = a + 3;
          mesh.faces.push_back({{a, b, c, 0}, 3, -1});
          mesh.faces.push_back({{a, c, d, 0}, 3, -1});
        }
    s.walls.meshes.push_back(mesh);

    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          {
            const dem::Vec3 x(0.006 + 0.0055 * i, 0.006 + 0.006 * j, 0.003 + 0.0045 * k);
            const dem::Index p =
              s.add_particle(x, radius * (0.9 + 0.05 * ((i + j + k) % 3)), m,
                             dem::Vec3(0.4 + u(rng), u(rng), u(rng)));
            s.particles.angular_velocity[p] = dem::Vec3(u(rng), u(rng), u(rng)) * 100.0;
          }
    dem::StepperOptions o;
    o.time_step_fraction = dt_fraction;
    o.n_threads = n_threads;
    o.energy = energy;
    sc->stepper = dem::make_stepper(s, o);
    return sc;
  }

  bool same_bits(const double a, const double b)
  {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  }

  ::testing::AssertionResult same_bits(const dem::Vec3 &a, const dem::Vec3 &b)
  {
    if (same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]))
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "(" << a.transpose() << ") differs from (" << b.transpose() << ") by "
           << (a - b).norm();
  }

  /// Every particle (slot order, ids), wall load, mesh node load and the energy tally agree bit
  /// for bit.
  void expect_bitwise_equal(const Scene &a, const Scene &b)
  {
    const dem::ParticleStore &p = a.system.particles, &q = b.system.particles;
    ASSERT_EQ(p.n_particles(), q.n_particles());
    EXPECT_TRUE(same_bits(a.system.time, b.system.time));
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      {
        ASSERT_EQ(p.id[i], q.id[i]) << "slot " << i;
        EXPECT_TRUE(same_bits(p.position[i], q.position[i])) << "position of particle " << p.id[i];
        EXPECT_TRUE(same_bits(p.velocity[i], q.velocity[i])) << "velocity of particle " << p.id[i];
        EXPECT_TRUE(same_bits(p.angular_velocity[i], q.angular_velocity[i]))
          << "angular velocity of particle " << p.id[i];
      }
    for (unsigned int w = 0; w < a.system.walls.n_walls(); ++w)
      {
        EXPECT_TRUE(same_bits(a.system.walls.common(w).force, b.system.walls.common(w).force))
          << "force on wall " << a.system.walls.common(w).name;
        EXPECT_TRUE(same_bits(a.system.walls.common(w).torque, b.system.walls.common(w).torque));
      }
    const auto &la = a.system.walls.meshes[0].node_load, &lb = b.system.walls.meshes[0].node_load;
    ASSERT_EQ(la.size(), lb.size());
    for (std::size_t k = 0; k < la.size(); ++k)
      EXPECT_TRUE(same_bits(la[k], lb[k])) << "mesh node " << k;
    const dem::EnergyTally &ta = a.stepper->energy_tally(), &tb = b.stepper->energy_tally();
    for (const auto field : {&dem::EnergyTally::normal_damping, &dem::EnergyTally::tangential_damping,
                             &dem::EnergyTally::friction, &dem::EnergyTally::rolling_friction,
                             &dem::EnergyTally::wall_work, &dem::EnergyTally::mesh_wall_work})
      EXPECT_TRUE(same_bits(ta.*field, tb.*field)) << ta.*field << " vs " << tb.*field;
    EXPECT_EQ(a.stepper->n_steps(), b.stepper->n_steps());
    EXPECT_EQ(a.stepper->n_contacts(), b.stepper->n_contacts());
    EXPECT_TRUE(same_bits(a.stepper->contact_elastic_energy(), b.stepper->contact_elastic_energy()));
  }

  /// A file name in a directory of this test's own (tests run in parallel processes).
  std::string temp_path(const demfem_test::UniqueDir &dir, const std::string &name)
  {
    return (dir / name).string();
  }

  struct RestartCase
  {
    Law law;
    const char *name;
  };

  class Restart : public ::testing::TestWithParam<RestartCase>
  {};
} // namespace

TEST_P(Restart, ContinuesBitwise)
{
  constexpr unsigned long n_total = 3200;
  const Law law = GetParam().law;

  // the uninterrupted run; it must exercise the mesh wall, the planes and neighbour rebuilds.
  // The checkpoint goes at the first hundredth step from 1200 on where pairs, the floor and the
  // mesh wall are all in contact, so that live history of every kind crosses the restart.
  auto reference = make_scene(law);
  unsigned long n_first = 0;
  for (unsigned long s = 0; s < n_total; s += 100)
    {
      reference->stepper->step(100);
      const dem::System &sys = reference->system;
      if (n_first == 0 && s + 100 >= 1200 && reference->stepper->n_contacts() > 0 &&
          sys.walls.meshes[0].force.norm() > 0.0 && sys.walls.planes[0].force.norm() > 0.0)
        n_first = s + 100;
    }
  ASSERT_GT(n_first, 0u) << "no step with pair, floor and mesh contacts at once";
  ASSERT_LT(n_first, n_total - 500);
  EXPECT_EQ(reference->stepper->rotational(), law != Law::linear_3dof);

  // k steps, checkpoint, then on in the same objects: writing must not perturb the run
  const demfem_test::UniqueDir dir;
  const std::string path = temp_path(dir, GetParam().name);
  auto first = make_scene(law);
  first->stepper->step(n_first);
  const unsigned long rebuilds_at_checkpoint = first->stepper->phase_times().n_rebuilds;
  // the checkpoint must hold live history of every kind: pairs, a plane and the mesh wall
  EXPECT_GT(first->stepper->n_contacts(), 0u);
  EXPECT_GT(first->system.walls.planes[0].force.norm(), 0.0);
  EXPECT_GT(first->system.walls.meshes[0].force.norm(), 0.0);
  const double time_at_checkpoint = first->system.time;
  dem::write_checkpoint(path, first->system, *first->stepper, "frame 12");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  first->stepper->step(n_total - n_first);
  expect_bitwise_equal(*reference, *first);

  // a fresh scene, restored
  auto restored = make_scene(law);
  EXPECT_EQ(dem::read_checkpoint(path, restored->system, *restored->stepper), "frame 12");
  EXPECT_EQ(restored->stepper->n_steps(), n_first);
  EXPECT_TRUE(same_bits(restored->system.time, time_at_checkpoint));
  restored->stepper->step(n_total - n_first);
  EXPECT_GT(restored->stepper->phase_times().n_rebuilds, rebuilds_at_checkpoint + 2)
    << "the test needs neighbour rebuilds after the restart";
  expect_bitwise_equal(*reference, *restored);

  const dem::CheckpointInfo info = dem::read_checkpoint_info(path);
  EXPECT_EQ(info.format_version, dem::checkpoint_format_version);
  EXPECT_EQ(info.n_particles, 64u);
  EXPECT_TRUE(same_bits(info.time, time_at_checkpoint));
  EXPECT_EQ(info.user_data, "frame 12");
  EXPECT_EQ(info.scene_fingerprint, dem::scene_fingerprint(restored->system));
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Laws, Restart,
                         ::testing::Values(RestartCase{Law::linear_6dof, "linear_6dof"},
                                           RestartCase{Law::linear_3dof, "linear_3dof"},
                                           RestartCase{Law::hertz_6dof, "hertz_6dof"}),
                         [](const auto &info) { return std::string(info.param.name); });

// A checkpoint taken before the first step restores to a stepper that initialises itself on its
// first step, exactly like the original, even into a stepper that has run already.
TEST(Checkpoint, BeforeTheFirstStep)
{
  const demfem_test::UniqueDir dir;
  const std::string path = temp_path(dir, "unstarted");
  auto a = make_scene(Law::linear_6dof);
  dem::write_checkpoint(path, a->system, *a->stepper);
  auto b = make_scene(Law::linear_6dof);
  b->stepper->step(1700); // contacts with pairs, planes and the mesh, to be forgotten
  EXPECT_EQ(dem::read_checkpoint(path, b->system, *b->stepper), "");
  a->stepper->step(500);
  b->stepper->step(500);
  expect_bitwise_equal(*a, *b);
  fs::remove(path);
}

namespace
{
  /// Runs `f` and returns the CheckpointError it throws (fails the test if it throws none).
  template <class F>
  dem::CheckpointError refusal(F &&f)
  {
    try
      {
        f();
      }
    catch (const dem::CheckpointError &e)
      {
        return e;
      }
    ADD_FAILURE() << "no CheckpointError was thrown";
    return dem::CheckpointError(dem::CheckpointError::Reason::io_error, "", "none");
  }

  std::string read_file(const std::string &path)
  {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  }

  void write_file(const std::string &path, const std::string &bytes)
  {
    std::ofstream(path, std::ios::binary) << bytes;
  }

  class Refusal : public ::testing::Test
  {
  protected:
    void SetUp() override
    {
      auto a = make_scene(Law::linear_6dof);
      a->stepper->step(300);
      dem::write_checkpoint(good, a->system, *a->stepper, "user data");
      bytes = read_file(good);
      ASSERT_GT(bytes.size(), 1000u);
      fresh = make_scene(Law::linear_6dof);
    }

    /// Expects reading `path` into a fresh scene to be refused for `reason` with a message that
    /// names the file and contains `words`; the scene must be left untouched.
    void expect_refused(const std::string &path, const dem::CheckpointError::Reason reason,
                        const std::string &words)
    {
      const dem::Vec3 x0 = fresh->system.particles.position[5];
      const dem::CheckpointError e =
        refusal([&] { dem::read_checkpoint(path, fresh->system, *fresh->stepper); });
      EXPECT_EQ(e.reason(), reason) << e.what();
      EXPECT_EQ(e.path(), path);
      const std::string message = e.what();
      EXPECT_NE(message.find("checkpoint '" + path + "'"), std::string::npos) << message;
      EXPECT_NE(message.find(words), std::string::npos) << message;
      EXPECT_TRUE(same_bits(fresh->system.particles.position[5], x0)) << "the scene was modified";
      EXPECT_EQ(fresh->system.time, 0.0);
      std::printf("  refused: %s\n", message.c_str());
      last_message = message;
    }

    /// The whole message of the last expect_refused().
    const std::string &refusal_message() const { return last_message; }

    /// The shortest text that reads back as `v` (how the refusal prints values).
    static std::string shortest(const double v)
    {
      char b[32];
      return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
    }

    const demfem_test::UniqueDir dir; // removed with its files after the test
    const std::string good = temp_path(dir, "good"), bad = temp_path(dir, "bad");
    std::string bytes;
    std::unique_ptr<Scene> fresh;
    std::string last_message;
  };
} // namespace

TEST_F(Refusal, MissingFile)
{
  expect_refused(temp_path(dir, "does_not_exist"), dem::CheckpointError::Reason::io_error,
                 "cannot open it for reading");
}

TEST_F(Refusal, NotACheckpoint)
{
  write_file(bad, "# a scene file, not a checkpoint\n");
  expect_refused(bad, dem::CheckpointError::Reason::not_a_checkpoint,
                 "does not begin with the checkpoint magic");
}

TEST_F(Refusal, WrongVersion)
{
  std::string b = bytes;
  const std::uint32_t version = 99;
  std::memcpy(b.data() + 8, &version, 4);
  write_file(bad, b);
  expect_refused(bad, dem::CheckpointError::Reason::unsupported_version,
                 "format version 99; this build reads version " +
                   std::to_string(dem::checkpoint_format_version));
}

TEST_F(Refusal, TruncatedPayload)
{
  write_file(bad, bytes.substr(0, bytes.size() / 2));
  expect_refused(bad, dem::CheckpointError::Reason::truncated,
                 "the header states a payload of " + std::to_string(bytes.size() - 40) + " bytes");
}

TEST_F(Refusal, TruncatedHeader)
{
  write_file(bad, bytes.substr(0, 20));
  expect_refused(bad, dem::CheckpointError::Reason::truncated, "fewer than the 40-byte header");
  write_file(bad, "");
  expect_refused(bad, dem::CheckpointError::Reason::truncated, "the file has 0 bytes");
}

TEST_F(Refusal, FlippedBit)
{
  for (const std::size_t at : {std::size_t(45), bytes.size() / 2, bytes.size() - 1})
    {
      std::string b = bytes;
      b[at] = static_cast<char>(b[at] ^ 0x10);
      write_file(bad, b);
      expect_refused(bad, dem::CheckpointError::Reason::corrupt, "checksum mismatch");
    }
}

TEST_F(Refusal, TrailingBytes)
{
  write_file(bad, bytes + "xyz");
  expect_refused(bad, dem::CheckpointError::Reason::corrupt,
                 "3 bytes follow the payload the header states");
}

// A checkpoint of another scene names what differs, with both values (it said "another scene"
// and listed counts that could be identical).
TEST_F(Refusal, AnotherScene)
{
  const std::string head = "checkpoint '" + good + "': written for another scene: ";
  // one particle more
  fresh = make_scene(Law::linear_6dof);
  {
    auto other = std::make_unique<Scene>();
    other->system = fresh->system;
    other->system.add_particle(dem::Vec3(0.015, 0.015, 0.025), radius, 0);
    other->stepper = dem::make_stepper(other->system, {.time_step_fraction = 0.1});
    std::swap(fresh, other);
  }
  expect_refused(good, dem::CheckpointError::Reason::scene_mismatch, "");
  EXPECT_EQ(refusal_message(), head + "number of particles: checkpoint 64, scene 65");
  // the same counts, another friction coefficient of the particle contacts
  fresh = make_scene(Law::linear_6dof);
  fresh->system.contact.particle.fric = 0.5;
  expect_refused(good, dem::CheckpointError::Reason::scene_mismatch, "");
  EXPECT_EQ(refusal_message(), head + "Contact/FRIC: checkpoint 0.4, scene 0.5");
  // a wall's coupling and a material: both named, the wall by its index and name
  fresh = make_scene(Law::linear_6dof);
  fresh->system.walls.planes[1].coupling.ndamp = 0.25;
  fresh->system.materials[0].density = 2600.0;
  expect_refused(good, dem::CheckpointError::Reason::scene_mismatch, "");
  EXPECT_EQ(refusal_message(),
            head + "Material 1 ('grain')/Density: checkpoint 2500, scene 2600; Plane wall 2 "
                   "('back')/Coupling/NDAMP: checkpoint 0.3, scene 0.25");
  // a mesh wall's faces
  fresh = make_scene(Law::linear_6dof);
  std::swap(fresh->system.walls.meshes[0].faces[0].nodes[0],
            fresh->system.walls.meshes[0].faces[0].nodes[1]);
  expect_refused(good, dem::CheckpointError::Reason::scene_mismatch, "");
  EXPECT_EQ(refusal_message().rfind(head + "Mesh wall 1 ('plate')/Face connectivity (hash): "
                                           "checkpoint 0x",
                                    0),
            0u)
    << refusal_message();
  // the same entries, one particle of another radius: named by its id
  fresh = make_scene(Law::linear_6dof);
  const double r7 = fresh->system.particles.radius[7];
  fresh->system.particles.radius[7] = 1.01 * r7;
  expect_refused(good, dem::CheckpointError::Reason::scene_mismatch, "");
  char expected[200];
  std::snprintf(expected, sizeof expected, "particle id %llu/radius: checkpoint %s, scene %s",
                static_cast<unsigned long long>(fresh->system.particles.id[7]),
                shortest(r7).c_str(), shortest(1.01 * r7).c_str());
  EXPECT_EQ(refusal_message(), head + expected);
}

TEST_F(Refusal, AnotherStepper)
{
  fresh = make_scene(Law::linear_6dof, 1, 0.05); // Δt halved
  expect_refused(good, dem::CheckpointError::Reason::stepper_mismatch, "time step [s]");
  // the same scene, its stepper: accepted
  fresh = make_scene(Law::linear_6dof);
  EXPECT_EQ(dem::read_checkpoint(good, fresh->system, *fresh->stepper), "user data");
}

TEST_F(Refusal, UnwritableDirectory)
{
  auto a = make_scene(Law::linear_6dof);
  const std::string path = temp_path(dir, "no_such_dir") + "/state.ckp";
  const dem::CheckpointError e =
    refusal([&] { dem::write_checkpoint(path, a->system, *a->stepper); });
  EXPECT_EQ(e.reason(), dem::CheckpointError::Reason::io_error);
  EXPECT_NE(std::string(e.what()).find("cannot create '" + path + ".tmp'"), std::string::npos)
    << e.what();
}
