// Solid structures in keyword decks: *NODE + *ELEMENT_SOLID become the structure's mesh,
// *BOUNDARY_SPC_SET / *BOUNDARY_SPC_NODE its supports on the boundary faces whose nodes are all
// constrained, and a *SET_SEGMENT coupled by *DEFINE_DE_TO_SURFACE_COUPLING (MTYPE = 2) its
// coupled faces. The mesh is checked as written (counts, volumes, outward faces, ids); bad decks
// must name the file, line, keyword and field, value and range. (Reading the written mesh back
// through deal.II and running it: tests/app_coupled/test_keyword_coupled.cpp.)
#include <app/keyword_deck.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h> // WIFEXITED (POSIX)

namespace
{
  // A 0.1 x 0.1 x 0.01 m plate of 2 x 2 x 1 hexahedra (nodes id = 1 + i + 3 j + 9 k at
  // x = 0.05 i, y = 0.05 j, z = 0.01 k), the centre bottom node 5 raised by 2 mm; clamped at
  // x = 0 (node set 1, DOFX-Z), held in z at x = 0.1 (six *BOUNDARY_SPC_NODE); its four top
  // faces coupled to one sphere. Line numbers are 1-based indices into this list.
  const std::vector<std::string> valid_deck = {
      /*  1 */ "*KEYWORD",
      /*  2 */ "*CONTROL_TERMINATION",
      /*  3 */ "0.01",
      /*  4 */ "*CONTROL_DISCRETE_ELEMENT",
      /*  5 */ "0.2, 0.0, 0.0, 0.0, 0.01",
      /*  6 */ "*PART",
      /*  7 */ "spheres",
      /*  8 */ "1, 0, 1",
      /*  9 */ "*MAT_ELASTIC",
      /* 10 */ "1, 7850.0, 2.0E+11, 0.3",
      /* 11 */ "*PART",
      /* 12 */ "plate",
      /* 13 */ "2, 1, 2",
      /* 14 */ "*SECTION_SOLID",
      /* 15 */ "1, 2",
      /* 16 */ "*MAT_ELASTIC",
      /* 17 */ "2, 2700.0, 7.0E+10, 0.33",
      /* 18 */ "*NODE",
      /* 19 */ "1, 0.00, 0.00, 0.00",
      /* 20 */ "2, 0.05, 0.00, 0.00",
      /* 21 */ "3, 0.10, 0.00, 0.00",
      /* 22 */ "4, 0.00, 0.05, 0.00",
      /* 23 */ "5, 0.05, 0.05, 0.002",
      /* 24 */ "6, 0.10, 0.05, 0.00",
      /* 25 */ "7, 0.00, 0.10, 0.00",
      /* 26 */ "8, 0.05, 0.10, 0.00",
      /* 27 */ "9, 0.10, 0.10, 0.00",
      /* 28 */ "10, 0.00, 0.00, 0.01",
      /* 29 */ "11, 0.05, 0.00, 0.01",
      /* 30 */ "12, 0.10, 0.00, 0.01",
      /* 31 */ "13, 0.00, 0.05, 0.01",
      /* 32 */ "14, 0.05, 0.05, 0.01",
      /* 33 */ "15, 0.10, 0.05, 0.01",
      /* 34 */ "16, 0.00, 0.10, 0.01",
      /* 35 */ "17, 0.05, 0.10, 0.01",
      /* 36 */ "18, 0.10, 0.10, 0.01",
      /* 37 */ "100, 0.05, 0.05, 0.02",
      /* 38 */ "*ELEMENT_SOLID",
      /* 39 */ "1, 2, 1, 2, 5, 4, 10, 11, 14, 13",
      /* 40 */ "2, 2, 2, 3, 6, 5, 11, 12, 15, 14",
      /* 41 */ "3, 2, 4, 5, 8, 7, 13, 14, 17, 16",
      /* 42 */ "4, 2, 5, 6, 9, 8, 14, 15, 18, 17",
      /* 43 */ "*SET_NODE_LIST",
      /* 44 */ "1",
      /* 45 */ "1, 4, 7, 10, 13, 16",
      /* 46 */ "*BOUNDARY_SPC_SET",
      /* 47 */ "1, 0, 1, 1, 1",
      /* 48 */ "*BOUNDARY_SPC_NODE",
      /* 49 */ "3, 0, 0, 0, 1",
      /* 50 */ "6, 0, 0, 0, 1",
      /* 51 */ "9, 0, 0, 0, 1",
      /* 52 */ "12, 0, 0, 0, 1",
      /* 53 */ "15, 0, 0, 0, 1",
      /* 54 */ "18, 0, 0, 0, 1",
      /* 55 */ "*SET_SEGMENT",
      /* 56 */ "1",
      /* 57 */ "10, 11, 14, 13",
      /* 58 */ "11, 12, 15, 14",
      /* 59 */ "13, 14, 17, 16",
      /* 60 */ "14, 15, 18, 17",
      /* 61 */ "*DEFINE_DE_TO_SURFACE_COUPLING",
      /* 62 */ "1, 1, 3, 2",
      /* 63 */ "0.1, 0.01, 0.3",
      /* 64 */ "*ELEMENT_DISCRETE_SPHERE",
      /* 65 */ "100, 1, , , 0.005",
      /* 66 */ "*END",
  };

  /// The valid deck with `n_replaced` lines from `line` (1-based) replaced by `text`.
  std::string deck_with(const std::size_t line, const std::string &text,
                        const std::size_t n_replaced = 1)
  {
    std::string out;
    for (std::size_t k = 0; k < valid_deck.size(); ++k)
      {
        if (k + 1 == line && !text.empty())
          out += text + "\n";
        if (k + 1 < line || k + 1 >= line + n_replaced)
          out += valid_deck[k] + "\n";
      }
    return out;
  }

  app::KeywordImport import(const std::string &deck)
  {
    std::istringstream in(deck);
    return app::import_keyword_deck(in, "bad.k");
  }

  std::string import_message(const std::string &deck)
  {
    try
      {
        import(deck);
      }
    catch (const app::InputError &e)
      {
        return e.what();
      }
    return "(no error)";
  }

  using Point = std::array<double, 3>;

  Point minus(const Point &a, const Point &b)
  {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  }
  Point cross(const Point &a, const Point &b)
  {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
  double dot(const Point &a, const Point &b)
  {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  /// Volume of a trilinear hexahedron N1..N8 by 2 x 2 x 2 Gauss points, exact for det J (of
  /// degree 2 in each reference coordinate).
  double hex_volume(const app::StructureMesh &m, const std::size_t cell)
  {
    constexpr double s[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
    const double g = 1.0 / std::sqrt(3.0);
    double volume = 0;
    for (const double xi : {-g, g})
      for (const double eta : {-g, g})
        for (const double zeta : {-g, g})
          {
            Point d[3] = {};
            for (std::size_t a = 0; a < 8; ++a)
              {
                const Point &x = m.vertices[m.cells[cell][a]];
                const double grad[3] = {s[a][0] * (1 + eta * s[a][1]) * (1 + zeta * s[a][2]) / 8,
                                        s[a][1] * (1 + xi * s[a][0]) * (1 + zeta * s[a][2]) / 8,
                                        s[a][2] * (1 + xi * s[a][0]) * (1 + eta * s[a][1]) / 8};
                for (std::size_t r = 0; r < 3; ++r)
                  for (std::size_t c = 0; c < 3; ++c)
                    d[r][c] += x[c] * grad[r];
              }
            volume += dot(d[0], cross(d[1], d[2])); // weights 1
          }
    return volume;
  }

  /// The labelled faces of one boundary id, each as its sorted *NODE ids.
  std::set<std::vector<long>> faces_of(const app::StructureMesh &m, const unsigned int id)
  {
    std::set<std::vector<long>> out;
    for (std::size_t f = 0; f < m.faces.size(); ++f)
      if (m.face_boundary_ids[f] == id)
        {
          std::vector<long> nodes;
          for (const std::size_t v : m.faces[f])
            nodes.push_back(m.vertex_node_ids[v]);
          std::sort(nodes.begin(), nodes.end());
          out.insert(nodes);
        }
    return out;
  }
} // namespace

TEST(KeywordSolids, MeshHasTheDecksNodesElementsAndVolumes)
{
  const app::KeywordImport imported = import(deck_with(0, ""));
  ASSERT_TRUE(imported.structure_mesh);
  const app::StructureMesh &m = *imported.structure_mesh;
  // the 18 nodes of the hexahedra, not the sphere's node 100
  ASSERT_EQ(m.vertices.size(), 18u);
  for (std::size_t v = 0; v < 18; ++v)
    EXPECT_EQ(m.vertex_node_ids[v], static_cast<long>(v + 1));
  EXPECT_EQ(m.vertices[4], (Point{0.05, 0.05, 0.002}));
  ASSERT_EQ(m.cells.size(), 4u);
  EXPECT_EQ(m.cell_element_ids, (std::vector<long>{1, 2, 3, 4}));
  EXPECT_EQ(m.cell_material_ids, (std::vector<unsigned int>{0, 0, 0, 0}));
  // element 2 = nodes 2 3 6 5 11 12 15 14, as vertex indices in the deck's order
  EXPECT_EQ(m.cells[1], (std::array<std::size_t, 8>{1, 2, 5, 4, 10, 11, 14, 13}));
  // raising node 5 by 2 mm takes 2 mm x A/4 from each of the four bilinear bottom faces
  // (A = 0.05^2): every cell holds 0.05^2 x 0.01 - 0.002 x 0.05^2 / 4 = 2.375e-5 m^3
  double total = 0;
  for (std::size_t c = 0; c < 4; ++c)
    {
      EXPECT_NEAR(hex_volume(m, c), 2.375e-5, 1e-18) << "cell " << c;
      total += hex_volume(m, c);
    }
  EXPECT_NEAR(total, 9.5e-5, 1e-17);
}

TEST(KeywordSolids, SupportsAndCoupledSegmentsGetTheirFaces)
{
  const app::KeywordImport imported = import(deck_with(0, ""));
  const app::StructureMesh &m = *imported.structure_mesh;
  // node set 1 (x = 0, DOFX-Z) holds the two faces x = 0; the *BOUNDARY_SPC_NODE of z (x = 0.1)
  // the two faces x = 0.1; the segment set the four top faces
  EXPECT_EQ(faces_of(m, 1), (std::set<std::vector<long>>{{1, 4, 10, 13}, {4, 7, 13, 16}}));
  EXPECT_EQ(faces_of(m, 2), (std::set<std::vector<long>>{{3, 6, 12, 15}, {6, 9, 15, 18}}));
  EXPECT_EQ(faces_of(m, 3),
            (std::set<std::vector<long>>{
                {10, 11, 13, 14}, {11, 12, 14, 15}, {13, 14, 16, 17}, {14, 15, 17, 18}}));
  EXPECT_EQ(m.faces.size(), 8u); // the other 8 boundary faces are free: id 0, not written
  // every written face runs counter-clockwise seen from outside: its normal points away from its
  // cell's centre (the centre of all nodes here lies inside every cell's bounding box)
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    {
      const auto &q = m.faces[f];
      const Point n = cross(minus(m.vertices[q[2]], m.vertices[q[0]]),
                            minus(m.vertices[q[3]], m.vertices[q[1]]));
      Point centre{}, cell_centre{0.05, 0.05, 0.005};
      for (const std::size_t v : q)
        for (std::size_t d = 0; d < 3; ++d)
          centre[d] += 0.25 * m.vertices[v][d];
      EXPECT_GT(dot(n, minus(centre, cell_centre)), 0.0) << "face " << f;
    }
  ASSERT_EQ(imported.scene.structures.size(), 1u);
  const app::StructureSpec &s = imported.scene.structures[0];
  EXPECT_EQ(s.name, "plate");
  EXPECT_EQ(s.mesh_kind, app::StructureSpec::MeshKind::file);
  EXPECT_EQ(s.mesh_file, "bad.structure.msh");
  EXPECT_EQ(s.degree, 1u);
  EXPECT_EQ(s.young_modulus, 7e10);
  EXPECT_EQ(s.poisson_ratio, 0.33);
  EXPECT_EQ(s.density, 2700.0);
  ASSERT_EQ(s.supports.size(), 2u);
  EXPECT_EQ(s.supports[0], (app::SupportSpec{1, true, true, true, false}));
  EXPECT_EQ(s.supports[1], (app::SupportSpec{2, false, false, true, false}));
  EXPECT_EQ(s.coupled_boundaries, (std::vector<unsigned int>{3}));
  // the coupling as for a rigid wall: DAMP, FRICS, FRICD of the card, TDAMP, NORMK, SHEARK of
  // the particle card
  EXPECT_EQ(s.coupling.ndamp, 0.3);
  EXPECT_EQ(s.coupling.fric, 0.1);
  EXPECT_EQ(s.coupling.fricr, 0.01);
  EXPECT_EQ(s.coupling.tdamp, 0.0);
  EXPECT_EQ(s.coupling.normk, 0.01);
  EXPECT_EQ(s.coupling.sheark, 2.0 / 7.0);
  EXPECT_TRUE(s.material.empty());
  // the sphere is still one
  ASSERT_EQ(imported.scene.insertions.size(), 1u);
  EXPECT_EQ(imported.scene.insertions[0].particles.size(), 1u);
}

TEST(KeywordSolids, WarningsOfTheValidDeck)
{
  const app::KeywordImport imported = import(deck_with(0, ""));
  ASSERT_EQ(imported.warnings.size(), 2u);
  EXPECT_EQ(imported.warnings[0],
            "bad.k:15: *SECTION_SOLID 1 ELFORM = 2 is not carried over: demfem's structure "
            "uses its own finite elements, FE_Q of the scene's Degree (imported as Degree = 1: "
            "trilinear on the deck's 8 nodes, full Gauss integration, no hourglass control); a "
            "plate one or two elements thick is then too stiff in bending (shear locking): set "
            "Degree = 2 in the written scene for such a plate");
  EXPECT_TRUE(imported.warnings[1].starts_with("bad.k: the deck has no *CONTROL_TIMESTEP"));
}

TEST(KeywordSolids, TwoCardElementFormGivesTheSameMesh)
{
  const app::KeywordImport one = import(deck_with(0, ""));
  const app::KeywordImport two =
      import(deck_with(39, "       1       2\n"
                           "       1       2       5       4      10      "
                           "11      14      13"));
  EXPECT_EQ(*one.structure_mesh, *two.structure_mesh);
}

TEST(KeywordSolids, ConstraintsNotOnAHeldFaceAreWarnedWithTheirCount)
{
  // node 2 is constrained with the x = 0 face nodes but lies on no face all of whose nodes are
  // held; a rotational DOF is meaningless on a solid's node
  const app::KeywordImport imported =
      import(deck_with(45, "1, 4, 7, 10, 13, 16, 2\n*BOUNDARY_SPC_NODE\n3, 0, 0, 0, 1, 1", 1));
  std::vector<std::string> expected = {
      "bad.k:47: *BOUNDARY_SPC_NODE DOFRX = 1 ignored: the nodes of solid elements have no "
      "rotations, a rotational constraint is meaningless for them",
      "bad.k:49: *BOUNDARY_SPC_SET NSID 1: 1 of the 7 constrained nodes lie on no boundary face "
      "whose four nodes are all constrained, and are left free (demfem holds faces, not nodes)"};
  std::vector<std::string> got;
  for (const std::string &w : imported.warnings)
    if (w.find("SPC") != std::string::npos)
      got.push_back(w);
  EXPECT_EQ(got, expected);
}

TEST(KeywordSolids, WrittenSceneAndMeshReadBack)
{
  const demfem_test::UniqueDir dir;
  app::KeywordImport imported = import(deck_with(0, ""));
  const std::filesystem::path mesh = app::write_imported_scene(imported, dir / "scene.prm");
  EXPECT_EQ(mesh, dir / "scene.structure.msh");
  std::ostringstream text;
  text << std::ifstream(mesh).rdbuf();
  EXPECT_EQ(text.str(), app::gmsh_text(*imported.structure_mesh));
  // 18 nodes; 8 quadrangles (type 3) and 4 hexahedra (type 5), physical tag first
  EXPECT_NE(text.str().find("$Nodes\n18\n"), std::string::npos);
  EXPECT_NE(text.str().find("$Elements\n12\n"), std::string::npos);
  EXPECT_NE(text.str().find("\n9 5 2 0 0 1 2 5 4 10 11 14 13\n"), std::string::npos);
  const app::Scene back = app::read_scene_file(dir / "scene.prm");
  ASSERT_EQ(back.structures.size(), 1u);
  EXPECT_EQ(back.structures[0].mesh_file, "scene.structure.msh");
  EXPECT_EQ(app::compare(back, imported.scene), "");
  EXPECT_FALSE(std::filesystem::exists(dir / "scene.structure.msh.tmp"));
}

namespace
{
  struct BadDeck
  {
    const char *what;
    std::size_t line;
    std::string text;
    std::string expected;
    std::size_t n_replaced = 1;
  };

  class KeywordBadSolidDeck : public testing::TestWithParam<BadDeck>
  {
  };

  TEST_P(KeywordBadSolidDeck, MessageNamesFileLineFieldValueAndRange)
  {
    const BadDeck &b = GetParam();
    EXPECT_EQ(import_message(deck_with(b.line, b.text, b.n_replaced)), b.expected) << b.what;
  }

  const BadDeck bad_decks[] = {
      {"element on a missing node", 39, "1, 2, 1, 2, 5, 4, 10, 11, 14, 99",
       "bad.k:39: *ELEMENT_SOLID N8 = 99: no *NODE with this id (element 1); valid: the id of a "
       "node of the deck"},
      {"element in a missing part", 40, "2, 7, 2, 3, 6, 5, 11, 12, 15, 14",
       "bad.k:40: *ELEMENT_SOLID PID = 7: no *PART with this id (element 2); valid: the id of a "
       "part of the deck"},
      {"duplicate node id", 20, "1, 0.05, 0.00, 0.00",
       "bad.k:20: *NODE NID = 1: node 1 is already defined at line 19; valid: an id not used by "
       "another node"},
      {"duplicate element id", 40, "1, 2, 2, 3, 6, 5, 11, 12, 15, 14",
       "bad.k:40: *ELEMENT_SOLID EID = 1: solid element 1 is already defined at line 39; valid: "
       "an id not used by another solid element"},
      {"a deformable shell", 64, "*ELEMENT_SHELL\n5, 2, 10, 11, 14, 13\n*ELEMENT_DISCRETE_SPHERE",
       "bad.k:65: *ELEMENT_SHELL PID = 2: shell element 5 is in a part of *MAT_ELASTIC 2: "
       "deformable shells are not supported (demfem's structures are solids); valid: mesh a "
       "deformable plate with *ELEMENT_SOLID hexahedra (two or more through its thickness), or "
       "give a fixed wall a *MAT_RIGID part"},
      {"degenerate hexahedron (a pentahedron: N7 = N8)", 39, "1, 2, 1, 2, 5, 4, 10, 11, 14, 14",
       "bad.k:39: *ELEMENT_SOLID N8 = 14: element 1 repeats node 14 (N7 = N8): a degenerate "
       "hexahedron (tetrahedron, pyramid or pentahedron) is not supported; valid: 8 distinct "
       "nodes (an 8-node hexahedron)"},
      {"inverted hexahedron (N1-N4 clockwise seen from N5-N8)", 39,
       "1, 2, 1, 4, 5, 2, 10, 13, 14, 11",
       "bad.k:39: *ELEMENT_SOLID N1-N8 = 1 4 5 2 10 13 14 11: element 1 is inverted or flat: its "
       "Jacobian at corner N1 (node 1) is -3.125e-06 m^3 per unit reference volume; valid: a "
       "hexahedron with a positive Jacobian everywhere: N1-N4 counter-clockwise seen from "
       "N5-N8, and a convex shape"},
      {"Poisson ratio 0.5", 17, "2, 2700.0, 7.0E+10, 0.5",
       "bad.k:17: *MAT_ELASTIC PR = 0.5: out of range; valid: -1 < PR < 0.5"},
      {"E = 0", 17, "2, 2700.0, 0.0, 0.33",
       "bad.k:17: *MAT_ELASTIC E = 0.0: out of range; valid: E > 0"},
      {"negative RO", 17, "2, -2700.0, 7.0E+10, 0.33",
       "bad.k:17: *MAT_ELASTIC RO = -2700.0: out of range; valid: RO > 0"},
      {"part with no material", 13, "2, 1, 9",
       "bad.k:13: *PART MID = 9: no *MAT_ELASTIC or *MAT_RIGID with this id; valid: the id of a "
       "material of the deck"},
      {"solid part of rigid material", 16, "*MAT_RIGID\n2, 2700.0, 7.0E+10, 0.33",
       "bad.k:13: *PART MID = 2: part 2 has *ELEMENT_SOLID, whose material must be *MAT_ELASTIC "
       "(it is *MAT_RIGID; a rigid solid is not imported); valid: the id of a *MAT_ELASTIC",
       2},
      {"section of a shell for a solid part", 14, "*SECTION_SHELL",
       "bad.k:13: *PART SECID = 1: part 2 has *ELEMENT_SOLID but section 1 is a *SECTION_SHELL; "
       "valid: the id of a *SECTION_SOLID"},
      {"a tetrahedron formulation", 15, "1, 10",
       "bad.k:15: *SECTION_SOLID ELFORM = 10: not an 8-node hexahedron formulation demfem "
       "imports; valid: 1 (constant stress), 2, -1 or -2 (fully integrated)"},
      {"SPC set on no boundary face", 45, "1, 4, 7, 10",
       "bad.k:47: *BOUNDARY_SPC_SET NSID = 1: node set 1 (4 nodes) holds all four nodes of no "
       "boundary face of the *ELEMENT_SOLID mesh; demfem's supports hold boundary faces; valid: "
       "a node set that contains every node of at least one boundary face of the solid"},
      {"SPC on an unknown node set", 47, "5, 0, 1, 1, 1",
       "bad.k:47: *BOUNDARY_SPC_SET NSID = 5: no *SET_NODE_LIST with this id; valid: the id of "
       "a node set of the deck"},
      {"SPC in a local coordinate system", 47, "1, 3, 1, 1, 1",
       "bad.k:47: *BOUNDARY_SPC_SET CID = 3: local coordinate systems are not supported; valid: "
       "0 (global)"},
      {"SPC DOF neither 0 nor 1", 47, "1, 0, 1, 2, 1",
       "bad.k:47: *BOUNDARY_SPC_SET DOFY = 2: out of range; valid: 0 (free) or 1 (constrained)"},
      {"node set on a missing node", 45, "1, 4, 7, 10, 13, 77",
       "bad.k:45: *SET_NODE_LIST NID6 = 77: no *NODE with this id; valid: the id of a node of "
       "the deck"},
      {"a segment that is no face", 57, "10, 11, 15, 13",
       "bad.k:57: *SET_SEGMENT N1-N4 = 10 11 15 13: the segment is no face of any "
       "*ELEMENT_SOLID (segment set 1); valid: the four nodes of a boundary face of a "
       "hexahedron"},
      {"an inner face", 57, "2, 5, 14, 11",
       "bad.k:57: *SET_SEGMENT N1-N4 = 2 5 14 11: the segment is an inner face, between "
       "elements 1 and 2; spheres cannot touch it (segment set 1); valid: the four nodes of a "
       "boundary face of a hexahedron"},
      {"a triangular segment", 57, "10, 11, 14",
       "bad.k:57: *SET_SEGMENT N1-N4 = 10 11 14 14: a triangular segment is no face of a "
       "hexahedron (segment set 1); valid: the four nodes of a boundary face of a hexahedron"},
      {"a coupled face that is also held", 57, "1, 4, 13, 10",
       "bad.k:57: *SET_SEGMENT N1-N4 = 1 4 13 10: the face is also held by a support "
       "(*BOUNDARY_SPC); in demfem a boundary face has one boundary id; valid: a free boundary "
       "face, in one coupled segment set once"},
      {"coupling on an unknown segment set", 62, "1, 7, 3, 2",
       "bad.k:62: *DEFINE_DE_TO_SURFACE_COUPLING MASTER = 7: no *SET_SEGMENT with this id (MTYPE "
       "= 2); valid: the id of a segment set of the deck"},
      {"coupling on the solid part itself", 62, "1, 2, 3, 1",
       "bad.k:62: *DEFINE_DE_TO_SURFACE_COUPLING MASTER = 2: part 2 is a part of *ELEMENT_SOLID; "
       "demfem couples the faces of a solid listed in a segment set; valid: MTYPE = 2 and MASTER "
       "the id of a *SET_SEGMENT of the faces the spheres touch"},
      {"coupling on a part set", 62, "1, 1, 3, 0",
       "bad.k:62: *DEFINE_DE_TO_SURFACE_COUPLING MTYPE = 0: only a shell part or a segment set "
       "of solids can be the surface (part sets are not supported); valid: 1 (MASTER is a part "
       "of one rigid shell) or 2 (MASTER is a *SET_SEGMENT of solid faces)"},
      {"segment on a missing node", 58, "11, 12, 15, 99",
       "bad.k:58: *SET_SEGMENT N4 = 99: no *NODE with this id; valid: the id of a node of the "
       "deck"},
  };

  INSTANTIATE_TEST_SUITE_P(Table, KeywordBadSolidDeck, testing::ValuesIn(bad_decks));
} // namespace

using demfem_test::demfem;

TEST(KeywordSolidsCommand, ImportWritesTheSceneAndItsMeshOrNothing)
{
  const demfem_test::UniqueDir dir;
  const auto deck = dir / "plate.k";
  std::ofstream(deck) << deck_with(0, "");
  std::string err;
  ASSERT_EQ(demfem("import " + deck.string() + " -o " + (dir / "scene.prm").string(), err), 0)
      << err;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "scene.prm"));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "scene.structure.msh"));
  EXPECT_EQ(app::read_scene_file(dir / "scene.prm").structures.at(0).mesh_file,
            "scene.structure.msh");
  // a bad deck: the message, exit status 1, and neither file
  const auto bad = dir / "bad.k";
  std::ofstream(bad) << deck_with(57, "10, 11, 15, 13");
  EXPECT_EQ(demfem("import " + bad.string() + " -o " + (dir / "bad.prm").string(), err), 1);
  EXPECT_NE(err.find(":57: *SET_SEGMENT N1-N4 = 10 11 15 13: the segment is no face"),
            std::string::npos)
      << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.prm"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.structure.msh"));
  // the mesh needs a file beside the scene: standard output and a direct run are refused
  EXPECT_EQ(demfem("import " + deck.string() + " -o -", err), 1);
  EXPECT_EQ(err, "demfem: error: " + deck.string() +
                     ": -o = -: the deck has *ELEMENT_SOLID: its mesh is written beside the scene "
                     "file, so the scene needs a file name; valid: -o <scene>.prm (the mesh goes "
                     "to <scene>.structure.msh)\n");
  EXPECT_EQ(demfem("run " + deck.string(), err), 1);
  EXPECT_EQ(err, "demfem: error: " + deck.string() +
                     ": *ELEMENT_SOLID: a deck with a solid structure is run from its imported "
                     "scene, which has the structure's mesh beside it; valid: demfem import " +
                     deck.string() + " -o <scene>.prm, then demfem run <scene>.prm\n");
}
