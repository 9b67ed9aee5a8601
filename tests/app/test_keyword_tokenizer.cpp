// The keyword-deck tokenizer: keyword blocks, `$` comments, fixed (10-column and 8/16 *NODE) and
// comma-separated cards, blank fields taking defaults, long lines, Fortran-style numbers.
#include <app/keyword_deck.h>

#include <gtest/gtest.h>

#include <array>
#include <sstream>
#include <string>

namespace
{
  using app::InputError;
  using app::keyword::Card;
  using app::keyword::CardLine;
  using app::keyword::Field;

  constexpr std::array<Field, 4> four_fields{{{"A", 10}, {"B", 10}, {"C", 10}, {"D", 10}}};

  Card card(const std::string &text)
  {
    return Card("deck.k", "*TEST", CardLine{7, text}, four_fields);
  }

  std::vector<app::keyword::KeywordBlock> blocks(const std::string &text)
  {
    std::istringstream in(text);
    return app::keyword::split_keywords(in, "deck.k");
  }

  app::keyword::KeywordDeck deck(const std::string &text)
  {
    std::istringstream in(text);
    return app::keyword::read_keyword_deck(in, "deck.k");
  }

  /// The message of the InputError `f` throws ("" if it throws none).
  template <typename F> std::string message_of(F &&f)
  {
    try
      {
        f();
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  TEST(KeywordTokenizer, FixedFormatFieldsAreColumns)
  {
    //                  |    A    ||    B    ||    C    ||    D    |
    const Card c = card("         1       2.5-3.000E+02        -4");
    EXPECT_FALSE(c.free_format());
    EXPECT_EQ(c.integer(0, std::nullopt), 1);
    EXPECT_EQ(c.real(1, std::nullopt), 2.5);
    EXPECT_EQ(c.real(2, std::nullopt), -300.0); // no space needed between adjacent fields
    EXPECT_EQ(c.integer(3, std::nullopt), -4);
  }

  TEST(KeywordTokenizer, BlankAndMissingFieldsTakeTheDefault)
  {
    const Card c = card("                 7.0"); // A blank, B = 7.0, C and D past the line end
    EXPECT_TRUE(c.is_blank(0));
    EXPECT_EQ(c.real(0, 0.25), 0.25);
    EXPECT_EQ(c.real(1, 0.25), 7.0);
    EXPECT_TRUE(c.is_blank(2));
    EXPECT_TRUE(c.is_blank(3));
    EXPECT_EQ(c.integer(3, 42), 42);
    // a blank field without a default is an error naming the field
    const std::string m = message_of([&] { c.real(2, std::nullopt); });
    EXPECT_NE(m.find("deck.k:7: *TEST C"), std::string::npos) << m;
    EXPECT_NE(m.find("no default"), std::string::npos) << m;
  }

  TEST(KeywordTokenizer, FreeFormatSplitsAtCommas)
  {
    const Card c = card(" 1 , ,\t3.5e1 ,");
    EXPECT_TRUE(c.free_format());
    EXPECT_EQ(c.integer(0, std::nullopt), 1);
    EXPECT_TRUE(c.is_blank(1)); // empty between two commas: default
    EXPECT_EQ(c.real(1, 9.0), 9.0);
    EXPECT_EQ(c.real(2, std::nullopt), 35.0); // tabs around a free field are whitespace
    EXPECT_TRUE(c.is_blank(3));
    // fields need not respect any column in free format, and a line may be long
    const Card wide = card(std::string(100, ' ') + "5," + std::string(100, ' ') + "6");
    EXPECT_EQ(wide.integer(0, std::nullopt), 5);
    EXPECT_EQ(wide.integer(1, std::nullopt), 6);
  }

  TEST(KeywordTokenizer, FreeFormatRefusesExtraFields)
  {
    const std::string m = message_of([] { card("1,2,3,4,5"); });
    EXPECT_NE(m.find("deck.k:7: *TEST card = 5"), std::string::npos) << m;
    EXPECT_NE(m.find("valid: at most 4 fields"), std::string::npos) << m;
    EXPECT_NO_THROW(card("1,2,3,4,,")); // trailing empty fields are harmless
  }

  TEST(KeywordTokenizer, LongFixedLines)
  {
    // Trailing blanks past column 80 are harmless; text past the card's last field is refused
    // with its column, because LS-DYNA would not read it.
    EXPECT_NO_THROW(card("         1" + std::string(120, ' ')));
    const std::string past_fields = message_of([] { card(std::string(40, ' ') + "     99"); });
    EXPECT_NE(past_fields.find("column 46, past the card's 40 columns"), std::string::npos)
        << past_fields;
    constexpr std::array<Field, 8> eight{
        {{"1", 10}, {"2", 10}, {"3", 10}, {"4", 10}, {"5", 10}, {"6", 10}, {"7", 10}, {"8", 10}}};
    const std::string past_80 = message_of([&] {
      Card("deck.k", "*TEST", CardLine{3, std::string(80, ' ') + "x"}, eight);
    });
    EXPECT_NE(past_80.find("column 81, past the card's 80 columns"), std::string::npos) << past_80;
  }

  TEST(KeywordTokenizer, TabsAreRefusedInFixedFormat)
  {
    const std::string m = message_of([] { card("1\t2.0"); });
    EXPECT_NE(m.find("tab character at column 2"), std::string::npos) << m;
    EXPECT_NE(m.find("valid: spaces, or commas"), std::string::npos) << m;
  }

  TEST(KeywordTokenizer, NonNumericFieldNamesItsColumns)
  {
    const std::string m = message_of([] { card("          abc").real(1, 0.0); });
    EXPECT_NE(m.find("deck.k:7: *TEST B = abc: not a finite number in columns 11-20"),
              std::string::npos)
        << m;
    const std::string i = message_of([] { card("       1.0").integer(0, 0); });
    EXPECT_NE(i.find("*TEST A = 1.0: not an integer in columns 1-10"), std::string::npos) << i;
  }

  TEST(KeywordTokenizer, FortranReals)
  {
    using app::keyword::parse_real;
    EXPECT_EQ(parse_real("1.5"), 1.5);
    EXPECT_EQ(parse_real(".5"), 0.5);
    EXPECT_EQ(parse_real("5."), 5.0);
    EXPECT_EQ(parse_real("+4"), 4.0);
    EXPECT_EQ(parse_real("-2e-3"), -2e-3);
    EXPECT_EQ(parse_real("1.5E+3"), 1500.0);
    EXPECT_EQ(parse_real("1.5D3"), 1500.0);
    EXPECT_EQ(parse_real("1.5d-1"), 0.15);
    EXPECT_EQ(parse_real("1.5+3"), 1500.0); // exponent letter left out
    EXPECT_EQ(parse_real("2.5-2"), 0.025);
    for (const char *bad : {"", ".", "e5", "1e", "1e+", "1..2", "1.2.3", "nan", "inf", "-inf",
                            "0x10", "1,5", "1 2", "1e999", "15-3", "--1", "1.0f", "1.5E3.0"})
      EXPECT_FALSE(parse_real(bad).has_value()) << '"' << bad << '"';
  }

  TEST(KeywordTokenizer, Integers)
  {
    using app::keyword::parse_integer;
    EXPECT_EQ(parse_integer("12"), 12);
    EXPECT_EQ(parse_integer("-3"), -3);
    EXPECT_EQ(parse_integer("+7"), 7);
    for (const char *bad : {"", "-", "+", "1.0", "1e2", "12a", "99999999999999999999", "+-1"})
      EXPECT_FALSE(parse_integer(bad).has_value()) << '"' << bad << '"';
  }

  TEST(KeywordTokenizer, BlocksCommentsAndEnd)
  {
    const auto b = blocks("$ a comment before *KEYWORD\n"
                          "\n"
                          "*KEYWORD\n"
                          "*node\r\n" // keywords are case-insensitive, CRLF is fine
                          "$ a comment inside a block\n"
                          "       1\r\n"
                          "\n" // a blank line is a card of defaults
                          " $ not a comment: '$' counts in column 1 only\n"
                          "*CONTROL_TERMINATION   trailing words\n"
                          "       1.0\n"
                          "*END\n"
                          "anything after *END is not read\n");
    ASSERT_EQ(b.size(), 3u);
    EXPECT_EQ(b[0].keyword, "*KEYWORD");
    EXPECT_EQ(b[1].keyword, "*NODE");
    EXPECT_EQ(b[1].line, 4u);
    ASSERT_EQ(b[1].cards.size(), 3u);
    EXPECT_EQ(b[1].cards[0].line, 6u);
    EXPECT_EQ(b[1].cards[0].text, "       1"); // CR removed
    EXPECT_EQ(b[1].cards[1].text, "");
    EXPECT_EQ(b[1].cards[2].line, 8u);
    EXPECT_EQ(b[2].keyword, "*CONTROL_TERMINATION");
    EXPECT_EQ(b[2].arguments, "trailing words");
  }

  TEST(KeywordTokenizer, DeckMustBeginWithKeyword)
  {
    const std::string data = message_of([] { blocks("$ comment\n  1.0  2.0\n*KEYWORD\n"); });
    EXPECT_NE(data.find("deck.k:2: card = 1.0  2.0: data before the first keyword"),
              std::string::npos)
        << data;
    const std::string other = message_of([] { blocks("*NODE\n1\n"); });
    EXPECT_NE(other.find("deck.k:1: keyword = *NODE: a keyword deck must begin with *KEYWORD"),
              std::string::npos)
        << other;
    EXPECT_NE(message_of([] { blocks("$ only comments\n"); }).find("no *KEYWORD line"),
              std::string::npos);
  }

  TEST(KeywordTokenizer, NodeCardsAreEightAndSixteenColumns)
  {
    // NID fills its 8 columns and X, Y, Z their 16 each, with no blank between them.
    const auto d = deck("*KEYWORD\n"
                        "*NODE\n"
                        "123456781234567.89012345-0.0000000000001 1.0E+01      \n"
                        "       2,  -1.5 ,, 2.5\n" // free format
                        "       3\n");             // coordinates default to 0
    ASSERT_EQ(d.nodes.size(), 3u);
    EXPECT_EQ(d.nodes[0].id, 12345678);
    EXPECT_EQ(d.nodes[0].x[0], 1234567.89012345);
    EXPECT_EQ(d.nodes[0].x[1], -1e-13);
    EXPECT_EQ(d.nodes[0].x[2], 10.0);
    EXPECT_EQ(d.nodes[0].line, 3u);
    EXPECT_EQ(d.nodes[1].x[0], -1.5);
    EXPECT_EQ(d.nodes[1].x[1], 0.0);
    EXPECT_EQ(d.nodes[1].x[2], 2.5);
    EXPECT_EQ(d.nodes[2].x[2], 0.0);
  }

  TEST(KeywordTokenizer, BlankCardTakesTheKeywordDefaults)
  {
    // A blank line as card 1 of *CONTROL_DISCRETE_ELEMENT: every field at its default.
    const auto d = deck("*KEYWORD\n*CONTROL_DISCRETE_ELEMENT\n\n");
    EXPECT_EQ(d.discrete_element.ndamp, 0.0);
    EXPECT_EQ(d.discrete_element.normk, 0.01);
    EXPECT_EQ(d.discrete_element.sheark, 2.0 / 7.0);
    EXPECT_EQ(d.discrete_element.line, 3u);
    // and one field given among blanks
    const auto e =
        deck("*KEYWORD\n*CONTROL_DISCRETE_ELEMENT\n                              0.02\n");
    EXPECT_EQ(e.discrete_element.fricr, 0.02);
    EXPECT_EQ(e.discrete_element.fric, 0.0);
    EXPECT_EQ(e.discrete_element.normk, 0.01);
  }

  TEST(KeywordTokenizer, TitleOptionReadsATitleLine)
  {
    const auto d = deck("*KEYWORD\n"
                        "*MAT_ELASTIC_TITLE\n"
                        "  glass beads  \n"
                        "         7    2500.0    6.0E10      0.23\n");
    ASSERT_EQ(d.materials.size(), 1u);
    EXPECT_EQ(d.materials[0].title, "glass beads");
    EXPECT_EQ(d.materials[0].id, 7);
    EXPECT_EQ(d.materials[0].density, 2500.0);
    EXPECT_EQ(d.materials[0].young_modulus, 6e10);
    EXPECT_EQ(d.materials[0].poisson_ratio, 0.23);
  }

  TEST(KeywordTokenizer, UnsupportedKeywordsAndFieldsAreWarnings)
  {
    const auto d = deck("*KEYWORD\n"
                        "*INITIAL_VELOCITY\n"
                        "         0         0\n"
                        "*NODE\n"
                        "       1             0.0             0.0             0.0       7\n");
    ASSERT_EQ(d.warnings.size(), 2u);
    EXPECT_EQ(d.warnings[0], "deck.k:2: *INITIAL_VELOCITY is not supported by demfem's "
                             "keyword import; its 1 line(s) are not read");
    EXPECT_NE(d.warnings[1].find("deck.k:5: *NODE TC = 7 ignored"), std::string::npos)
        << d.warnings[1];
  }

  TEST(KeywordTokenizer, SphereNodeRange)
  {
    // NID2: one sphere on every node with an id in [NID, NID2].
    const auto d = deck("*KEYWORD\n"
                        "*PART\n\n         1         0         1\n"
                        "*MAT_ELASTIC\n         1    2500.0     1.0E9\n"
                        "*NODE\n       1\n       2\n       5\n       9\n"
                        "*ELEMENT_DISCRETE_SPHERE\n"
                        "         1         1                         0.01                    "
                        "       5\n");
    ASSERT_EQ(d.spheres.size(), 3u);
    EXPECT_EQ(d.spheres[0].node, 1);
    EXPECT_EQ(d.spheres[1].node, 2);
    EXPECT_EQ(d.spheres[2].node, 5);
    EXPECT_EQ(d.spheres[2].radius, 0.01);
  }
} // namespace
