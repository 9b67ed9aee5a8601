// Bad keyword decks: each is the valid deck below with one change, and each message must name
// the file, the line, the keyword and field, the value and the valid range.
#include <app/keyword_deck.h>

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace
{
  // A valid deck: two spheres over a rigid floor, gravity, the paper's card. Line numbers are
  // 1-based indices into this list and appear in the expected messages.
  const std::vector<std::string> valid_deck = {
      /*  1 */ "*KEYWORD",
      /*  2 */ "*CONTROL_TERMINATION",
      /*  3 */ "       0.5",
      /*  4 */ "*CONTROL_TIMESTEP",
      /*  5 */ "       0.0       0.1",
      /*  6 */ "*CONTROL_DISCRETE_ELEMENT",
      /*  7 */ "     0.700     0.400      0.41     0.001      0.01    0.0029         0         0",
      /*  8 */ "      26.4      0.66      10.0",
      /*  9 */ "*PART",
      /* 10 */ "spheres",
      /* 11 */ "         1         0         1",
      /* 12 */ "*MAT_ELASTIC",
      /* 13 */ "         1    2650.0     5.0E9      0.25",
      /* 14 */ "*ELEMENT_DISCRETE_SPHERE",
      /* 15 */ "         1         1                          0.05",
      /* 16 */ "         2         1  1.387537.001387537      0.05",
      /* 17 */ "*NODE",
      /* 18 */ "       1             0.0             0.0            0.05",
      /* 19 */ "       2             0.0             0.0            0.20",
      /* 20 */ "      11            -0.5            -0.5             0.0",
      /* 21 */ "      12             0.5            -0.5             0.0",
      /* 22 */ "      13             0.5             0.5             0.0",
      /* 23 */ "      14            -0.5             0.5             0.0",
      /* 24 */ "*PART",
      /* 25 */ "floor",
      /* 26 */ "         2         0         2",
      /* 27 */ "*MAT_RIGID",
      /* 28 */ "         2    7850.0   2.0E+11       0.3",
      /* 29 */ "       1.0         7         7",
      /* 30 */ "",
      /* 31 */ "*ELEMENT_SHELL",
      /* 32 */ "       1       2      11      12      13      14",
      /* 33 */ "*DEFINE_DE_TO_SURFACE_COUPLING",
      /* 34 */ "         1         2         3         1",
      /* 35 */ "      0.41     0.001       0.7",
      /* 36 */ "*LOAD_BODY_Z",
      /* 37 */ "         1      9.81",
      /* 38 */ "*DEFINE_CURVE",
      /* 39 */ "         1",
      /* 40 */ "                 0.0                 1.0",
      /* 41 */ "                10.0                 1.0",
      /* 42 */ "*END",
  };

  /// The valid deck with line `line` (1-based) replaced by `text` (several lines allowed, or
  /// none to delete it).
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

  std::string import_message(const std::string &deck)
  {
    std::istringstream in(deck);
    try
      {
        app::import_keyword_deck(in, "bad.k");
      }
    catch (const app::InputError &e)
      {
        return e.what();
      }
    return "(no error)";
  }

  TEST(KeywordBadInput, TheBaseDeckIsValid)
  {
    std::istringstream in(deck_with(0, ""));
    const app::KeywordImport imported = app::import_keyword_deck(in, "bad.k");
    EXPECT_TRUE(imported.warnings.empty());
    EXPECT_EQ(imported.scene.planes.size(), 1u);
    ASSERT_EQ(imported.scene.insertions.size(), 1u);
    EXPECT_EQ(imported.scene.insertions[0].particles.size(), 2u);
    EXPECT_EQ(imported.scene.gravity.z, -9.81);
  }

  struct BadDeck
  {
    const char *what;
    std::size_t line;           ///< line to replace
    std::string text;           ///< its replacement
    std::string expected;       ///< the full message
    std::size_t n_replaced = 1; ///< lines replaced from `line` on
  };

  class KeywordBadDeck : public testing::TestWithParam<BadDeck>
  {
  };

  TEST_P(KeywordBadDeck, MessageNamesFileLineFieldValueAndRange)
  {
    const BadDeck &b = GetParam();
    EXPECT_EQ(import_message(deck_with(b.line, b.text, b.n_replaced)), b.expected) << b.what;
  }

  const BadDeck bad_decks[] = {
      {"NDAMP above 1", 7,
       "     1.500     0.400      0.41     0.001      0.01    0.0029         0         0",
       "bad.k:7: *CONTROL_DISCRETE_ELEMENT NDAMP = 1.500: out of range; valid: 0 <= NDAMP <= 1"},
      {"non-numeric FRIC", 7,
       "     0.700     0.400      high     0.001      0.01    0.0029         0         0",
       "bad.k:7: *CONTROL_DISCRETE_ELEMENT FRIC = high: not a finite number in columns 21-30; "
       "valid: a real such as 1.5, -2e-3 or 4.0D+2"},
      {"SHEARK zero", 7,
       "     0.700     0.400      0.41     0.001      0.01       0.0         0         0",
       "bad.k:7: *CONTROL_DISCRETE_ELEMENT SHEARK = 0.0: out of range; valid: 0 < SHEARK <= 1"},
      {"CAP neither dry nor wet", 7,
       "     0.700     0.400      0.41     0.001      0.01    0.0029         2         0",
       "bad.k:7: *CONTROL_DISCRETE_ELEMENT CAP = 2: out of range; valid: 0 (dry) or 1 (wet)"},
      {"CAPANG above 90 degrees", 8, "      26.4      0.66     120.0",
       "bad.k:8: *CONTROL_DISCRETE_ELEMENT CAPANG = 120.0: out of range; valid: 0 <= CAPANG <= 90 "
       "(degrees)"},
      {"sphere on a missing node", 15, "         7         1                          0.05",
       "bad.k:15: *ELEMENT_DISCRETE_SPHERE NID = 7: no *NODE with this id; valid: the id of a node "
       "of the deck"},
      {"sphere in a missing part", 15, "         1         9                          0.05",
       "bad.k:15: *ELEMENT_DISCRETE_SPHERE PID = 9: no *PART with this id; valid: the id of a part "
       "of the deck"},
      {"truncated sphere card (no RADIUS)", 15, "         1         1",
       "bad.k:15: *ELEMENT_DISCRETE_SPHERE RADIUS: blank, but the field has no default (a "
       "truncated card?); valid: a number"},
      {"negative radius", 15, "         1         1                         -0.05",
       "bad.k:15: *ELEMENT_DISCRETE_SPHERE RADIUS = -0.05: a sphere needs a positive radius; "
       "valid: > 0"},
      {"MASS against eq. (2)", 16, "         2         1       2.0.001387537      0.05",
       "bad.k:16: *ELEMENT_DISCRETE_SPHERE MASS = 2: demfem takes the mass from eq. (2), M = 4/3 "
       "pi r^3 rho = 1.387537 with RO = 2650 of material 1; valid: blank, 0, or within 0.1 % of "
       "1.387537"},
      {"truncated keyword (*MAT_ELASTIC without its card)", 13, "",
       "bad.k:12: *MAT_ELASTIC card 1: missing: the keyword ends before this card (truncated "
       "keyword); valid: a card with MID RO E PR DA DB K"},
      {"Poisson ratio 0.5", 13, "         1    2650.0     5.0E9       0.5",
       "bad.k:13: *MAT_ELASTIC PR = 0.5: out of range; valid: -1 < PR < 0.5"},
      {"part with a missing material", 11, "         1         0         5",
       "bad.k:11: *PART MID = 5: no *MAT_ELASTIC or *MAT_RIGID with this id; valid: the id of a "
       "material of the deck"},
      {"duplicate node id", 19, "       1             0.0             0.0            0.20",
       "bad.k:19: *NODE NID = 1: node 1 is already defined at line 18; valid: an id not used by "
       "another node"},
      {"text past column 80", 18,
       "       1             0.0             0.0            0.05                        9",
       "bad.k:18: *NODE card = 9: text at column 81, past the card's 72 columns (LS-DYNA would not "
       "read it); valid: fields in columns 1-72, or comma-separated fields"},
      {"tab in a fixed-format card", 18, "       1\t0.0\t0.0\t0.05",
       "bad.k:18: *NODE card = 1?0.0?0.0?0.05: tab character at column 9: fixed-width fields "
       "are counted in columns, so a tab is ambiguous; valid: spaces, or commas between fields"},
      {"too many free-format fields", 18, "1, 0.0, 0.0, 0.05, 0, 0, 7",
       "bad.k:18: *NODE card = 7: more comma-separated fields than the card has (6); valid: at "
       "most "
       "6 fields"},
      {"integer field with a decimal point", 11, "       1.0         0         1",
       "bad.k:11: *PART PID = 1.0: not an integer in columns 1-10; valid: an integer such as 12 or "
       "-3"},
      {"time-varying gravity", 41, "                10.0                 2.0",
       "bad.k:41: *DEFINE_CURVE O = 2: curve 1 of *LOAD_BODY_Z varies in time; demfem's gravity "
       "is constant; valid: every ordinate equal to the first, 1"},
      {"curve abscissas not increasing", 41, "                 0.0                 1.0",
       "bad.k:41: *DEFINE_CURVE A = 0.0: abscissas must increase; valid: > 0"},
      {"gravity curve that overflows", 39,
       "         1         0       1.0   1.0E300       0.0   1.0E300",
       "bad.k:39: *DEFINE_CURVE SFO = 1e+300: SFO x (O + OFFO) overflows for the first point; "
       "valid: scale and offset whose product is a finite number"},
      {"body load on a missing curve", 37, "         3      9.81",
       "bad.k:37: *LOAD_BODY_Z LCID = 3: no *DEFINE_CURVE with this id; valid: the id of a curve "
       "of "
       "the deck"},
      {"no *CONTROL_TERMINATION", 2, "$ (no *CONTROL_TERMINATION)",
       "bad.k: *CONTROL_TERMINATION ENDTIM: the deck has no *CONTROL_TERMINATION, so the run has "
       "no "
       "end time; valid: ENDTIM > 0",
       2},
      {"a constraint on a sphere (demfem's spheres are free)", 42,
       "*BOUNDARY_SPC_NODE\n         1         0         1         1         1\n*END",
       "bad.k:43: *BOUNDARY_SPC_NODE NID = 1: the deck has no *ELEMENT_SOLID: demfem's "
       "constraints hold the faces of a solid structure (spheres are free, walls fixed); valid: a "
       "node set of *ELEMENT_SOLID nodes"},
      {"a deformable shell as the coupled surface", 27,
       "*MAT_ELASTIC\n         2    7850.0   "
       "2.0E+11       0.3",
       "bad.k:30: *ELEMENT_SHELL PID = 2: shell element 1 is in a part of *MAT_ELASTIC 2: "
       "deformable shells are not supported (demfem's structures are solids); valid: mesh a "
       "deformable plate with *ELEMENT_SOLID hexahedra (two or more through its thickness), or "
       "give a fixed wall a *MAT_RIGID part",
       4},
      {"end time zero", 3, "       0.0",
       "bad.k:3: *CONTROL_TERMINATION ENDTIM = 0.0: the run must end at a positive time; valid: "
       "ENDTIM > 0"},
      {"mass scaling", 5, "       0.0       0.1                         -1e-6",
       "bad.k:5: *CONTROL_TIMESTEP DT2MS = -1e-6: mass scaling is not supported; valid: 0"},
      {"TSSFAC above 1", 5, "       0.0       1.5",
       "bad.k:5: *CONTROL_TIMESTEP TSSFAC = 1.5: out of range; valid: 0 < TSSFAC <= 1"},
      {"long format", 1, "*KEYWORD LONG=Y",
       "bad.k:1: *KEYWORD = LONG=Y: the long (20-column) format is not supported; valid: *KEYWORD "
       "without LONG=, i.e. the standard 80-column format"},
      {"coupled shell that is not a rectangle", 23,
       "      14            -0.4             0.5             0.0",
       "bad.k:32: *ELEMENT_SHELL N1-N4 = 11 12 13 14: the shell is not a planar rectangle (edges "
       "N1N2 and N1N4 must be perpendicular and N3 = N2 + N4 - N1, to 1e-9 of its size); valid: a "
       "4-node planar rectangle"},
      {"shell on a missing node", 32, "       1       2      11      12      13      15",
       "bad.k:32: *ELEMENT_SHELL N4 = 15: no *NODE with this id; valid: the id of a node of the "
       "deck"},
      {"coupling to a part without spheres", 34, "         2         2         3         1",
       "bad.k:34: *DEFINE_DE_TO_SURFACE_COUPLING SLAVE = 2: the part has no discrete spheres; "
       "valid: the id of a part of *ELEMENT_DISCRETE_SPHERE"},
      {"coupling of a node set", 34, "         1         2         0         1",
       "bad.k:34: *DEFINE_DE_TO_SURFACE_COUPLING STYPE = 0: only a part of spheres can be coupled "
       "(node sets, nodes and part sets are not supported); valid: 3 (SLAVE is a part id)"},
      {"wall DAMP above 1", 35, "      0.41     0.001       1.7",
       "bad.k:35: *DEFINE_DE_TO_SURFACE_COUPLING DAMP = 1.7: out of range; valid: 0 <= DAMP <= 1"},
      {"truncated coupling (no card 2)", 35, "",
       "bad.k:34: *DEFINE_DE_TO_SURFACE_COUPLING card 2: missing: the keyword ends before this "
       "card "
       "(truncated keyword); valid: a card with FRICS FRICD DAMP BSORT LCVX LCVY LCVZ WEARC"},
      {"spheres of rigid material", 11, "         1         0         2",
       "bad.k:11: *PART MID = 2: the part has discrete spheres, whose material must be "
       "*MAT_ELASTIC "
       "(it is *MAT_RIGID); valid: the id of a *MAT_ELASTIC"},
      {"second *CONTROL_DISCRETE_ELEMENT", 9, "*CONTROL_DISCRETE_ELEMENT\n\n*PART",
       "bad.k:9: *CONTROL_DISCRETE_ELEMENT: given twice (first at line 6); valid: one "
       "*CONTROL_DISCRETE_ELEMENT per deck"},
      {"data before *KEYWORD", 1, "1.0\n*KEYWORD",
       "bad.k:1: card = 1.0: data before the first keyword; valid: a deck begins with *KEYWORD"},
  };

  INSTANTIATE_TEST_SUITE_P(Table, KeywordBadDeck, testing::ValuesIn(bad_decks));

  std::vector<std::string> import_warnings(const std::string &deck)
  {
    std::istringstream in(deck);
    return app::import_keyword_deck(in, "bad.k").warnings;
  }

  TEST(KeywordBadInput, WhatCannotBeCarriedOverIsAWarning)
  {
    // an unsupported keyword, with its name and line
    EXPECT_EQ(import_warnings(deck_with(42, "*CONTACT_AUTOMATIC_SINGLE_SURFACE\n         1\n*END")),
              std::vector<std::string>{
                  "bad.k:42: *CONTACT_AUTOMATIC_SINGLE_SURFACE is not supported by demfem's "
                  "keyword import; its 1 line(s) are not read"});
    // a rigid body LS-DYNA would move, which demfem keeps fixed
    EXPECT_EQ(import_warnings(deck_with(29, "       0.0         0         0")),
              std::vector<std::string>{
                  "bad.k:28: *MAT_RIGID 2 does not fix the body (CMO = 1, CON1 = 7, CON2 = 7); "
                  "LS-DYNA would move it, demfem's wall is fixed"});
    // a field that is set but not imported
    EXPECT_EQ(import_warnings(deck_with(5, "       0.0       0.1         1")),
              std::vector<std::string>{"bad.k:5: *CONTROL_TIMESTEP ISDO = 1 ignored: shell, "
                                       "limit, curve and erosion options of the time step do not "
                                       "apply to demfem"});
  }

  TEST(KeywordBadInput, MissingFile)
  {
    try
      {
        app::import_keyword_deck(std::filesystem::path("/nonexistent/deck.k"));
        FAIL() << "no error";
      }
    catch (const app::InputError &e)
      {
        EXPECT_STREQ(e.what(), "/nonexistent/deck.k: cannot open the keyword deck; valid: a "
                               "readable file");
        EXPECT_EQ(e.line(), 0u);
      }
  }

  TEST(KeywordBadInput, ErrorCarriesItsParts)
  {
    // The structured parts of the error, for callers that format their own message.
    std::istringstream in(deck_with(7, "     0.700    -0.400"));
    try
      {
        app::import_keyword_deck(in, "bad.k");
        FAIL() << "no error";
      }
    catch (const app::InputError &e)
      {
        EXPECT_EQ(e.file(), "bad.k");
        EXPECT_EQ(e.line(), 7u);
        EXPECT_EQ(e.parameter(), "*CONTROL_DISCRETE_ELEMENT TDAMP");
        EXPECT_EQ(e.value(), "-0.400");
        EXPECT_EQ(e.valid_range(), "0 <= TDAMP <= 1");
      }
  }
} // namespace
