// examples/02_keyword_deck: the keyword deck imports to exactly the scene of the hand-written
// .prm of the same model, without warnings, and survives the `demfem import -o` round trip.
#include <app/keyword_deck.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace
{
  const std::filesystem::path example_dir =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "02_keyword_deck";

  TEST(KeywordImport, ExampleDeckEqualsHandWrittenScene)
  {
    const app::KeywordImport imported = app::import_keyword_deck(example_dir / "drop_test.k");
    const app::Scene hand_written = app::read_scene_file(example_dir / "drop_test.prm");
    EXPECT_EQ(app::compare(imported.scene, hand_written), "");
    EXPECT_TRUE(imported.scene == hand_written);
  }

  TEST(KeywordImport, ExampleDeckHasNoWarnings)
  {
    // Every keyword and field of the example is one demfem imports: nothing is dropped.
    const app::KeywordImport imported = app::import_keyword_deck(example_dir / "drop_test.k");
    for (const std::string &w : imported.warnings)
      ADD_FAILURE() << w;
  }

  TEST(KeywordImport, ExampleDeckCarriesThePapersCard)
  {
    // The card of the paper: 0.700 0.400 0.41 0.001 0.01 0.0029 0 0 / 26.4 0.66 10.0
    const app::Scene s = app::import_keyword_deck(example_dir / "drop_test.k").scene;
    const app::DiscreteElementControl &c = s.contact.control;
    EXPECT_EQ(c.particle.ndamp, 0.7);
    EXPECT_EQ(c.particle.tdamp, 0.4);
    EXPECT_EQ(c.particle.fric, 0.41);
    EXPECT_EQ(c.particle.fricr, 0.001);
    EXPECT_EQ(c.particle.normk, 0.01);
    EXPECT_EQ(c.particle.sheark, 0.0029);
    EXPECT_EQ(c.cap, 0);
    EXPECT_EQ(c.mxnsc, 0);
    EXPECT_EQ(c.gamma, 26.4);
    EXPECT_EQ(c.capvol, 0.66);
    EXPECT_EQ(c.capang, 10.0);
    ASSERT_EQ(s.insertions.size(), 1u);
    ASSERT_EQ(s.insertions[0].particles.size(), 2u);
    // the 1 m gap between the sphere surfaces of the paper's drop test
    const auto &p = s.insertions[0].particles;
    EXPECT_NEAR(p[1].position.z - p[0].position.z - p[0].radius - p[1].radius, 1.0, 1e-15);
  }

  TEST(KeywordImport, WrittenSceneReadsBackEqual)
  {
    // What `demfem import drop_test.k -o scene.prm` writes is the imported scene.
    const app::Scene imported = app::import_keyword_deck(example_dir / "drop_test.k").scene;
    std::ostringstream prm;
    app::write_scene_file(imported, prm);
    const app::Scene back = app::read_scene_text(prm.str(), "imported.prm");
    EXPECT_EQ(app::compare(imported, back), "");
  }

  TEST(KeywordImport, StreamAndFileEntryPointsAgree)
  {
    std::ostringstream text;
    {
      std::ifstream in(example_dir / "drop_test.k");
      text << in.rdbuf();
    }
    std::istringstream in(text.str());
    const app::KeywordImport from_stream = app::import_keyword_deck(in, "deck.k");
    const app::KeywordImport from_file = app::import_keyword_deck(example_dir / "drop_test.k");
    EXPECT_EQ(app::compare(from_stream.scene, from_file.scene), "");
  }
} // namespace
