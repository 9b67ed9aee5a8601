// The neighbour list against brute force, and the carry-over of contact history through
// rebuilds and Z-curve re-sorting.
#include <dem/neighbor/neighbor_list.h>
#include <dem/particles/particle_store.h>
#include <dem/materials/material.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace
{
  const dem::Material material{"m", 1e7, 0.3, 1000.0};

  enum class Sizes
  {
    bimodal,    ///< a few spheres of 20 r_min among many of r_min
    log_uniform ///< radii log-uniform in [r_min, 20 r_min]
  };

  /// Random positions in a cube (overlaps allowed), radii spanning 1:20.
  dem::ParticleStore random_packing(const unsigned seed, const Sizes sizes, const bool some_fixed)
  {
    std::mt19937_64 rng(seed);
    const double r_min = 1e-3;
    const double box = sizes == Sizes::bimodal ? 0.05 : 0.12; // mean volume fraction 0.2 / 0.4
    std::uniform_real_distribution<double> pos(0.0, box), unit(0.0, 1.0);
    dem::ParticleStore p;
    const int n = 2500;
    for (int k = 0; k < n; ++k)
      {
        double r = r_min;
        if (sizes == Sizes::bimodal)
          r = k % 250 == 0 ? 20.0 * r_min : r_min; // 10 large spheres
        else
          r = r_min * std::pow(20.0, unit(rng));
        p.add(dem::Vec3(pos(rng), pos(rng), pos(rng)), r, 0, material);
      }
    if (some_fixed)
      for (dem::Index i = 0; i < p.n_particles(); i += 7)
        p.fix(i);
    return p;
  }

  using Pair = std::pair<dem::Index, dem::Index>; // (smaller slot, larger slot)

  /// Every pair with |x_i − x_j| < r_i + r_j + skin, except pairs of two fixed particles: O(N²).
  std::set<Pair> brute_force(const dem::ParticleStore &p, const double skin)
  {
    std::set<Pair> out;
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      for (dem::Index j = i + 1; j < p.n_particles(); ++j)
        {
          if (p.inverse_mass[i] == 0.0 && p.inverse_mass[j] == 0.0)
            continue;
          const double cut = p.radius[i] + p.radius[j] + skin;
          if ((p.position[i] - p.position[j]).squaredNorm() < cut * cut)
            out.insert({i, j});
        }
    return out;
  }

  void check_list(const dem::ParticleStore &p, const double skin, const char *what)
  {
    SCOPED_TRACE(what);
    dem::NeighborList list;
    list.build(p, skin, 1);
    const dem::Index n = p.n_particles();
    ASSERT_EQ(list.n_rows(), n);
    ASSERT_EQ(list.row_start.size(), std::size_t(n) + 1);
    ASSERT_EQ(list.row_start.back(), list.n_entries());

    // every entry is owned by the larger sphere (equal radii: the lower stable id), each pair of
    // the brute-force search appears exactly once, and a row's partners ascend in stable id
    std::set<Pair> found;
    std::vector<dem::Index> row_of(list.n_entries());
    for (dem::Index i = 0; i < n; ++i)
      for (std::size_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
        {
          const dem::Index j = list.neighbor[k];
          row_of[k] = i;
          ASSERT_LT(j, n);
          EXPECT_TRUE(p.radius[j] < p.radius[i] || (p.radius[j] == p.radius[i] && p.id[j] > p.id[i]))
            << "entry (" << i << ", " << j << ") not owned by the larger sphere";
          if (k > list.row_start[i])
            {
              EXPECT_LT(p.id[list.neighbor[k - 1]], p.id[j]) << "row " << i << " not in id order";
            }
          const bool inserted = found.insert({std::min(i, j), std::max(i, j)}).second;
          EXPECT_TRUE(inserted) << "pair (" << i << ", " << j << ") listed twice";
        }
    const std::set<Pair> expected = brute_force(p, skin);
    EXPECT_EQ(found.size(), list.n_entries());
    EXPECT_EQ(found, expected) << "list has " << found.size() << " pairs, brute force "
                               << expected.size();
    std::printf("%s, skin %.4g: %zu entries = brute force %zu\n", what, skin, list.n_entries(),
                expected.size());

    // the transpose: for every p, the entries whose neighbour is p, in ascending stable id of
    // their row's particle, each once
    ASSERT_EQ(list.column_start.size(), std::size_t(n) + 1);
    ASSERT_EQ(list.column_entry.size(), list.n_entries());
    EXPECT_EQ(list.column_start.front(), 0u);
    EXPECT_EQ(list.column_start.back(), list.n_entries());
    std::vector<int> seen(list.n_entries(), 0);
    for (dem::Index q = 0; q < n; ++q)
      for (std::size_t s = list.column_start[q]; s < list.column_start[q + 1]; ++s)
        {
          const std::size_t k = list.column_entry[s];
          ASSERT_LT(k, list.n_entries());
          EXPECT_EQ(list.neighbor[k], q);
          if (s > list.column_start[q])
            {
              EXPECT_LT(p.id[row_of[list.column_entry[s - 1]]], p.id[row_of[k]]); // id order
            }
          ++seen[k];
        }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));

    // the same list on two threads
    dem::NeighborList two;
    two.build(p, skin, 2);
    EXPECT_EQ(two.row_start, list.row_start);
    EXPECT_EQ(two.neighbor, list.neighbor);
    EXPECT_EQ(two.column_start, list.column_start);
    EXPECT_EQ(two.column_entry, list.column_entry);
  }
} // namespace

// Exactly the brute-force pairs (each once, owned by the larger sphere), for radii 1:20.
TEST(NeighborList, MatchesBruteForceForPolydisperseRandomPackings)
{
  for (const unsigned seed : {1u, 2u, 3u})
    {
      const dem::ParticleStore bimodal = random_packing(seed, Sizes::bimodal, seed == 3);
      check_list(bimodal, 2e-4, "bimodal 1:20");   // 0.1 × the smallest diameter
      check_list(bimodal, 5e-3, "bimodal 1:20");   // 2.5 × the smallest diameter
      // slots no longer in id order (equal radii: ownership and order follow the ids)
      dem::ParticleStore reversed = bimodal;
      std::vector<dem::Index> order(reversed.n_particles());
      for (dem::Index k = 0; k < reversed.n_particles(); ++k)
        order[k] = reversed.n_particles() - 1 - k;
      reversed.permute(order);
      check_list(reversed, 2e-4, "bimodal 1:20, slots reversed");
      const dem::ParticleStore spread = random_packing(seed, Sizes::log_uniform, seed == 2);
      check_list(spread, 2e-4, "log-uniform 1:20");
      check_list(spread, 5e-3, "log-uniform 1:20");
    }
}

// The same list after re-sorting along the Z-curve: same pairs in terms of stable ids.
TEST(NeighborList, SpaceFillingOrderIsAPermutationAndKeepsThePairs)
{
  dem::ParticleStore p = random_packing(4, Sizes::log_uniform, false);
  const double skin = 2e-4;
  auto pairs_by_id = [&](const dem::ParticleStore &q) {
    std::set<std::pair<dem::ParticleId, dem::ParticleId>> out;
    dem::NeighborList list;
    list.build(q, skin, 1);
    for (dem::Index i = 0; i < q.n_particles(); ++i)
      for (std::size_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
        {
          const dem::ParticleId a = q.id[i], b = q.id[list.neighbor[k]];
          out.insert({std::min(a, b), std::max(a, b)});
        }
    return out;
  };
  const auto before = pairs_by_id(p);
  const std::vector<dem::Index> order =
    dem::NeighborList::space_filling_order(p, dem::grid_cell_size(p, skin));
  std::vector<dem::Index> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (dem::Index k = 0; k < sorted.size(); ++k)
    ASSERT_EQ(sorted[k], k); // a permutation
  p.permute(order);
  EXPECT_EQ(pairs_by_id(p), before);
}

namespace
{
  /// How the free spheres whose contacts are watched are held.
  enum class Support
  {
    /// four separate pairs: a free sphere B perched on a fixed sphere A along (1,−1,1)/√3, held
    /// by friction and rolling resistance under a gravity along −(1,−1,1)/√3 tilted by 5°
    /// (tan 5° = 0.09 < μ_r R*/r = 0.2, < μ = 0.5). B has a single contact, so its force and
    /// torque sums do not depend on the order of the gathering: runs are bitwise comparable.
    perches,
    /// a free sphere resting on three fixed feet (normals 37° off vertical), gravity along −z
    /// tilted by 8°, friction only. B has three contacts: a different gathering order after
    /// re-sorting changes the sums by round-off.
    tripod
  };

  /// The supported spheres plus, away from them, 40 free spheres drifting perpendicular to the
  /// gravity axis in separate lanes (no contacts) at different speeds: with a small skin they
  /// trigger thousands of rebuilds and reshuffle the Z-curve order of every particle, the
  /// supported ones included.
  struct Scene
  {
    dem::System s;
    std::unique_ptr<dem::Stepper> stepper;
    std::vector<dem::ParticleId> watched; ///< the free supported spheres
    dem::Vec3 axis;                       ///< mean direction of gravity
    double tilt;                          ///< angle of gravity from `axis`
  };

  void make_scene(Scene &sc, const Support support, const double skin)
  {
    dem::System &s = sc.s;
    const unsigned m = s.add_material({"glass", 1e7, 0.3, 2500.0});
    s.contact.particle.normk = -1e5;
    s.contact.particle.ndamp = 0.5;
    s.contact.particle.tdamp = 0.5;
    s.contact.particle.fric = 0.5;
    const double r = 0.01;
    if (support == Support::perches)
      {
        s.contact.particle.fricr = 0.4;
        sc.axis = -dem::Vec3(1, -1, 1).normalized(); // mixed signs: Z-curve order of A, B varies
        sc.tilt = 5.0 * M_PI / 180.0;
        for (int k = 0; k < 4; ++k)
          {
            const dem::Vec3 foot(0.07 * k, 0.0, 0.003 * k);
            s.particles.fix(s.add_particle(foot, r, m));
            const dem::Index top = s.add_particle(foot - (2.0 * r - 1e-6) * sc.axis, r, m);
            sc.watched.push_back(s.particles.id[top]);
          }
      }
    else
      {
        s.contact.particle.fricr = 0.0;
        sc.axis = -dem::Vec3::UnitZ();
        sc.tilt = 8.0 * M_PI / 180.0;
        const double c = 0.012; // feet on a circle of radius c: normals 37° off vertical
        for (int k = 0; k < 3; ++k)
          {
            const double a = 2.0 * M_PI * k / 3.0;
            s.particles.fix(s.add_particle(dem::Vec3(c * std::cos(a), c * std::sin(a), 0.0), r, m));
          }
        const dem::Index top = s.add_particle(dem::Vec3(0, 0, std::sqrt(4 * r * r - c * c) + 1e-5), r, m);
        sc.watched.push_back(s.particles.id[top]);
      }
    // The drifters fall too: they start "below" every supported sphere along the gravity axis
    // (axis coordinate ≥ 0.04 m, the others' ≤ 0.01 m) and drift perpendicular to it, so they
    // only move away.
    const dem::Vec3 e_d = sc.axis.unitOrthogonal(), e_l = sc.axis.cross(e_d);
    for (int k = 0; k < 40; ++k)
      {
        const dem::Vec3 x = (0.04 + 0.03 * (k / 8)) * sc.axis + 0.03 * (k % 8) * e_l +
                            0.05 * (k % 5) * e_d; // lanes 0.03 m apart: no contacts
        const double speed = (k % 2 ? 1.0 : -1.0) * (0.3 + 0.05 * k);
        s.add_particle(x, r, m, speed * e_d);
      }
    dem::StepperOptions o;
    o.time_step_fraction = 0.1;
    o.skin = skin;
    o.n_threads = 1;
    sc.stepper = dem::make_stepper(s, o);
  }

  /// Gravity at time t: 9.81 m/s², `tilt` away from `axis`, precessing about it at 10 rad/s, so
  /// that the tangential springs keep changing direction and length.
  dem::Vec3 gravity(const Scene &sc, const double t)
  {
    const dem::Vec3 e1 = sc.axis.unitOrthogonal(), e2 = sc.axis.cross(e1);
    const double a = 10.0 * t;
    return 9.81 * (std::cos(sc.tilt) * sc.axis +
                   std::sin(sc.tilt) * (std::cos(a) * e1 + std::sin(a) * e2));
  }

  using Key = std::pair<dem::ParticleId, dem::ParticleId>;

  /// Pair contacts by (smaller id, larger id), force and history seen from the smaller id;
  /// `owner_is_larger` records which of the two is i (owns the entry) in the stepper's list.
  std::map<Key, dem::PairContactRecord> canonical_contacts(const dem::Stepper &stepper,
                                                           std::map<Key, bool> *owner_is_larger = nullptr)
  {
    std::map<Key, dem::PairContactRecord> out;
    for (dem::PairContactRecord c : stepper.pair_contacts())
      {
        const bool flipped = c.id_i > c.id_j;
        if (flipped)
          {
            std::swap(c.id_i, c.id_j);
            c.force_on_i = -c.force_on_i;
            c.tangential_history = -c.tangential_history;
          }
        out[{c.id_i, c.id_j}] = c;
        if (owner_is_larger)
          (*owner_is_larger)[{c.id_i, c.id_j}] = flipped;
      }
    return out;
  }

  struct Comparison
  {
    unsigned long rebuilds_often = 0, rebuilds_never = 0;
    int orientation_changes = 0, contacts_checked = 0;
    double largest_history = 0.0;
    // largest differences: force relative to |F|, history and position relative to r,
    // velocity [m/s], angular velocity [rad/s]
    double force = 0.0, history = 0.0, position = 0.0, velocity = 0.0, angular_velocity = 0.0;
    bool bitwise = true;
  };

  /// Runs the scene with a small skin (rebuilt every few steps) and with a skin so large that it
  /// is never rebuilt, side by side, and compares the watched contacts every 500 steps.
  Comparison compare_runs(const Support support, const unsigned long n_steps)
  {
    Scene often, never;
    make_scene(often, support, 1e-3);
    make_scene(never, support, 10.0); // > twice the longest drift: never rebuilt
    EXPECT_EQ(often.stepper->time_step(), never.stepper->time_step());
    const double r = 0.01;
    Comparison cmp;
    std::map<Key, bool> previous_orientation;
    for (unsigned long k = 0; k < n_steps; ++k)
      {
        often.s.gravity = gravity(often, often.s.time);
        never.s.gravity = gravity(never, never.s.time);
        often.stepper->step();
        never.stepper->step();
        if (k % 500 != 499)
          continue;
        std::map<Key, bool> orientation;
        const auto a = canonical_contacts(*often.stepper, &orientation);
        const auto b = canonical_contacts(*never.stepper);
        for (const auto &[key, o] : orientation)
          if (previous_orientation.count(key) && previous_orientation[key] != o)
            ++cmp.orientation_changes;
        previous_orientation = orientation;
        EXPECT_EQ(a.size(), support == Support::perches ? 4u : 3u) << "every B on its feet";
        EXPECT_EQ(a.size(), b.size());
        for (const auto &[key, ca] : a)
          {
            if (!b.count(key))
              {
                ADD_FAILURE() << "contact " << key.first << "-" << key.second << " only in one run";
                continue;
              }
            const dem::PairContactRecord &cb = b.at(key);
            cmp.bitwise = cmp.bitwise && ca.force_on_i == cb.force_on_i &&
                          ca.tangential_history == cb.tangential_history &&
                          ca.overlap == cb.overlap;
            cmp.force = std::max(cmp.force, (ca.force_on_i - cb.force_on_i).norm() / cb.force_on_i.norm());
            cmp.history = std::max(cmp.history, (ca.tangential_history - cb.tangential_history).norm() / r);
            cmp.largest_history = std::max(cmp.largest_history, cb.tangential_history.norm());
            ++cmp.contacts_checked;
          }
        for (const dem::ParticleId id : often.watched)
          {
            const dem::ParticleStore &pa = often.s.particles, &pb = never.s.particles;
            const dem::Index ia = pa.slot_of(id), ib = pb.slot_of(id);
            cmp.bitwise = cmp.bitwise && pa.position[ia] == pb.position[ib] &&
                          pa.velocity[ia] == pb.velocity[ib] &&
                          pa.angular_velocity[ia] == pb.angular_velocity[ib];
            cmp.position = std::max(cmp.position, (pa.position[ia] - pb.position[ib]).norm() / r);
            cmp.velocity = std::max(cmp.velocity, (pa.velocity[ia] - pb.velocity[ib]).norm());
            cmp.angular_velocity = std::max(
              cmp.angular_velocity, (pa.angular_velocity[ia] - pb.angular_velocity[ib]).norm());
          }
      }
    cmp.rebuilds_often = often.stepper->phase_times().n_rebuilds;
    cmp.rebuilds_never = never.stepper->phase_times().n_rebuilds;
    std::printf("%s: %lu rebuilds vs %lu, %d i/j orientation changes over %d checked contacts, "
                "largest |xi| %.3g m, bitwise %s; largest differences: force %.2e |F|, "
                "history %.2e r, position %.2e r, velocity %.2e m/s, angular velocity %.2e rad/s\n",
                support == Support::perches ? "perches" : "tripod", cmp.rebuilds_often,
                cmp.rebuilds_never, cmp.orientation_changes, cmp.contacts_checked,
                cmp.largest_history, cmp.bitwise ? "yes" : "no", cmp.force, cmp.history,
                cmp.position, cmp.velocity, cmp.angular_velocity);
    return cmp;
  }
} // namespace

// Contact history carried through rebuilds and re-sorting, single-contact spheres: the run with a
// small skin (thousands of rebuilds, slots reshuffled) is bitwise identical to the run whose list
// is built once. A pair keeps its i/j orientation for life whatever the slots (the larger sphere,
// for equal radii the lower stable id, owns it), so no history changes sign. A lost or zeroed
// history would differ by up to |ξ| (≈ 3e-5 r here).
TEST(NeighborList, ContactHistorySurvivesRebuildsBitwise)
{
  const Comparison c = compare_runs(Support::perches, 20000);
  EXPECT_GT(c.rebuilds_often, 1000u);  // many rebuilds and re-sorts
  EXPECT_EQ(c.rebuilds_never, 1u);     // only the initial build
  EXPECT_EQ(c.orientation_changes, 0); // the orientation does not depend on the slots
  EXPECT_GT(c.largest_history, 1e-8);  // the springs are loaded
  EXPECT_TRUE(c.bitwise);
  EXPECT_EQ(c.force, 0.0);
  EXPECT_EQ(c.history, 0.0);
}

// The same with a sphere in three contacts at once. The gathering sums a particle's contact forces
// over its partners in ascending stable id, whatever the slots, so the run with thousands of
// rebuilds and re-sorts is bitwise the run built once (before the id order, the sum's order
// followed the slots and the runs differed by round-off, 5e-11 of the force). A lost history
// would differ by |ξ| ≈ 4e-5 r.
TEST(NeighborList, ContactHistorySurvivesRebuildsWithSeveralContacts)
{
  const Comparison c = compare_runs(Support::tripod, 20000);
  EXPECT_GT(c.rebuilds_often, 1000u);
  EXPECT_EQ(c.rebuilds_never, 1u);
  EXPECT_EQ(c.orientation_changes, 0);
  EXPECT_GT(c.largest_history, 1e-8);
  EXPECT_TRUE(c.bitwise);
  EXPECT_EQ(c.force, 0.0);
  EXPECT_EQ(c.history, 0.0);
}
