// ExplicitSolid::save_state() / load_state(): a solid restored from a state continues bitwise
// as the one that saved it (the coupled runs' restarts rest on it).

#include "solid_fixtures.h"

#include <fem_plugin/explicit_solid.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <vector>

TEST(SolidState, RestoredSolidContinuesBitwise)
{
  for (const auto law : {fem_plugin::ElasticLaw::linear, fem_plugin::ElasticLaw::st_venant_kirchhoff})
    for (const unsigned int degree : {1u, 2u})
      {
        fem_plugin::SolidParameters p =
            fem_plugin::testing::box(dem::Vec3(0.2, 0.1, 0.01), {4, 2, 1}, degree, 1e8, 0.3, 1000);
        p.dirichlet = {{0, fem_plugin::DirichletKind::fixed, {true, true, true}, {}}};
        p.materials[0].law = law;
        p.rayleigh_mass = 50.0;
        p.body_acceleration = dem::Vec3(0, 0, -9.81);
        p.coupled_boundaries = {5};
        fem_plugin::ExplicitSolid a(p), b(p);
        std::vector<dem::Vec3> load(a.n_nodes());
        auto load_at = [&](const unsigned long n) {
          for (std::size_t i = 0; i < load.size(); ++i)
            load[i] = dem::Vec3(0.1 * std::sin(0.1 * double(n + i)), 0.0, -1.0 - 0.01 * double(i));
          return load;
        };
        const double dt = 0.9 * a.stable_time_step();
        for (unsigned long n = 0; n < 40; ++n)
          {
            a.set_node_loads(load_at(n));
            a.advance(dt);
          }
        b.load_state(a.save_state());
        for (unsigned long n = 40; n < 80; ++n)
          for (fem_plugin::ExplicitSolid *s : {&a, &b})
            {
              s->set_node_loads(load_at(n));
              s->advance(dt);
            }
        std::vector<dem::Vec3> xa(a.n_nodes()), xb(b.n_nodes()), va(a.n_nodes()), vb(b.n_nodes());
        a.node_positions(xa);
        b.node_positions(xb);
        a.node_velocities(va);
        b.node_velocities(vb);
        for (std::size_t i = 0; i < xa.size(); ++i)
          {
            ASSERT_EQ(xa[i], xb[i]) << "node " << i << ", degree " << degree;
            ASSERT_EQ(va[i], vb[i]) << "node " << i << ", degree " << degree;
          }
        EXPECT_EQ(a.time(), b.time());
        EXPECT_EQ(a.energies().balance(), b.energies().balance());
        EXPECT_EQ(a.reaction(0), b.reaction(0));
        EXPECT_EQ(a.save_state(), b.save_state());
      }
}

TEST(SolidState, StateOfAnotherSolidIsRefused)
{
  fem_plugin::SolidParameters p = fem_plugin::testing::box(dem::Vec3(0.2, 0.1, 0.01), {4, 2, 1}, 1, 1e8, 0.3, 1000);
  p.coupled_boundaries = {5};
  fem_plugin::ExplicitSolid a(p);
  p.mesh.subdivisions = {5, 2, 1};
  fem_plugin::ExplicitSolid b(p);
  EXPECT_THROW(b.load_state(a.save_state()), dem::InvalidParameter);
  EXPECT_THROW(b.load_state("garbage"), dem::InvalidParameter);
}
