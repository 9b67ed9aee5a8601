// The reader of LS-DYNA keyword decks: the cards of each supported keyword, by the manual's
// field names, with defaults, ranges and references checked. See app/keyword_deck.h.
#include <app/keyword_deck.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>

namespace app::keyword
{
  namespace
  {
    // ---- card layouts (LS-DYNA manual names; widths in columns) ------------------------------
    constexpr std::array<Field, 6> node_layout{
        {{"NID", 8}, {"X", 16}, {"Y", 16}, {"Z", 16}, {"TC", 8}, {"RC", 8}}};
    constexpr std::array<Field, 8> sphere_layout{{{"NID", 10},
                                                  {"PID", 10},
                                                  {"MASS", 10},
                                                  {"INERTIA", 10},
                                                  {"RADIUS", 10},
                                                  {"(unused)", 10},
                                                  {"(unused)", 10},
                                                  {"NID2", 10}}};
    constexpr std::array<Field, 10> shell_layout{{{"EID", 8},
                                                  {"PID", 8},
                                                  {"N1", 8},
                                                  {"N2", 8},
                                                  {"N3", 8},
                                                  {"N4", 8},
                                                  {"N5", 8},
                                                  {"N6", 8},
                                                  {"N7", 8},
                                                  {"N8", 8}}};
    constexpr std::array<Field, 10> solid_layout{{{"EID", 8},
                                                  {"PID", 8},
                                                  {"N1", 8},
                                                  {"N2", 8},
                                                  {"N3", 8},
                                                  {"N4", 8},
                                                  {"N5", 8},
                                                  {"N6", 8},
                                                  {"N7", 8},
                                                  {"N8", 8}}};
    constexpr std::array<Field, 2> solid_layout_1{{{"EID", 8}, {"PID", 8}}};
    constexpr std::array<Field, 10> solid_layout_2{{{"N1", 8},
                                                    {"N2", 8},
                                                    {"N3", 8},
                                                    {"N4", 8},
                                                    {"N5", 8},
                                                    {"N6", 8},
                                                    {"N7", 8},
                                                    {"N8", 8},
                                                    {"N9", 8},
                                                    {"N10", 8}}};
    constexpr std::array<Field, 6> set_layout_1{
        {{"SID", 10}, {"DA1", 10}, {"DA2", 10}, {"DA3", 10}, {"DA4", 10}, {"SOLVER", 10}}};
    constexpr std::array<Field, 8> node_list_layout{{{"NID1", 10},
                                                     {"NID2", 10},
                                                     {"NID3", 10},
                                                     {"NID4", 10},
                                                     {"NID5", 10},
                                                     {"NID6", 10},
                                                     {"NID7", 10},
                                                     {"NID8", 10}}};
    constexpr std::array<Field, 8> segment_layout{{{"N1", 10},
                                                   {"N2", 10},
                                                   {"N3", 10},
                                                   {"N4", 10},
                                                   {"A1", 10},
                                                   {"A2", 10},
                                                   {"A3", 10},
                                                   {"A4", 10}}};
    constexpr std::array<Field, 8> spc_set_layout{{{"NSID", 10},
                                                   {"CID", 10},
                                                   {"DOFX", 10},
                                                   {"DOFY", 10},
                                                   {"DOFZ", 10},
                                                   {"DOFRX", 10},
                                                   {"DOFRY", 10},
                                                   {"DOFRZ", 10}}};
    constexpr std::array<Field, 8> spc_node_layout{{{"NID", 10},
                                                    {"CID", 10},
                                                    {"DOFX", 10},
                                                    {"DOFY", 10},
                                                    {"DOFZ", 10},
                                                    {"DOFRX", 10},
                                                    {"DOFRY", 10},
                                                    {"DOFRZ", 10}}};
    constexpr std::array<Field, 8> section_solid_layout{{{"SECID", 10},
                                                         {"ELFORM", 10},
                                                         {"AET", 10},
                                                         {"(unused)", 10},
                                                         {"(unused)", 10},
                                                         {"(unused)", 10},
                                                         {"COHOFF", 10},
                                                         {"GASKETT", 10}}};
    constexpr std::array<Field, 8> part_layout{{{"PID", 10},
                                                {"SECID", 10},
                                                {"MID", 10},
                                                {"EOSID", 10},
                                                {"HGID", 10},
                                                {"GRAV", 10},
                                                {"ADPOPT", 10},
                                                {"TMID", 10}}};
    constexpr std::array<Field, 7> elastic_layout{
        {{"MID", 10}, {"RO", 10}, {"E", 10}, {"PR", 10}, {"DA", 10}, {"DB", 10}, {"K", 10}}};
    constexpr std::array<Field, 8> rigid_layout_1{{{"MID", 10},
                                                   {"RO", 10},
                                                   {"E", 10},
                                                   {"PR", 10},
                                                   {"N", 10},
                                                   {"COUPLE", 10},
                                                   {"M", 10},
                                                   {"ALIAS", 10}}};
    constexpr std::array<Field, 3> rigid_layout_2{{{"CMO", 10}, {"CON1", 10}, {"CON2", 10}}};
    constexpr std::array<Field, 6> rigid_layout_3{
        {{"LCO or A1", 10}, {"A2", 10}, {"A3", 10}, {"V1", 10}, {"V2", 10}, {"V3", 10}}};
    constexpr std::array<Field, 8> section_layout{{{"SECID", 10},
                                                   {"field 2", 10},
                                                   {"field 3", 10},
                                                   {"field 4", 10},
                                                   {"field 5", 10},
                                                   {"field 6", 10},
                                                   {"field 7", 10},
                                                   {"field 8", 10}}};
    constexpr std::array<Field, 8> discrete_layout_1{{{"NDAMP", 10},
                                                      {"TDAMP", 10},
                                                      {"FRIC", 10},
                                                      {"FRICR", 10},
                                                      {"NORMK", 10},
                                                      {"SHEARK", 10},
                                                      {"CAP", 10},
                                                      {"MXNSC", 10}}};
    constexpr std::array<Field, 8> discrete_layout_2{{{"GAMMA", 10},
                                                      {"CAPVOL", 10},
                                                      {"CAPANG", 10},
                                                      {"GAP", 10},
                                                      {"(unused)", 10},
                                                      {"IGNORE", 10},
                                                      {"NBUF", 10},
                                                      {"PARALLEL", 10}}};
    constexpr std::array<Field, 4> coupling_layout_1{
        {{"SLAVE", 10}, {"MASTER", 10}, {"STYPE", 10}, {"MTYPE", 10}}};
    constexpr std::array<Field, 8> coupling_layout_2{{{"FRICS", 10},
                                                      {"FRICD", 10},
                                                      {"DAMP", 10},
                                                      {"BSORT", 10},
                                                      {"LCVX", 10},
                                                      {"LCVY", 10},
                                                      {"LCVZ", 10},
                                                      {"WEARC", 10}}};
    constexpr std::array<Field, 8> curve_layout{{{"LCID", 10},
                                                 {"SIDR", 10},
                                                 {"SFA", 10},
                                                 {"SFO", 10},
                                                 {"OFFA", 10},
                                                 {"OFFO", 10},
                                                 {"DATTYP", 10},
                                                 {"LCINT", 10}}};
    constexpr std::array<Field, 2> curve_point_layout{{{"A", 20}, {"O", 20}}};
    constexpr std::array<Field, 7> body_load_layout{{{"LCID", 10},
                                                     {"SF", 10},
                                                     {"LCIDDR", 10},
                                                     {"XC", 10},
                                                     {"YC", 10},
                                                     {"ZC", 10},
                                                     {"CID", 10}}};
    constexpr std::array<Field, 6> termination_layout{{{"ENDTIM", 10},
                                                       {"ENDCYC", 10},
                                                       {"DTMIN", 10},
                                                       {"ENDENG", 10},
                                                       {"ENDMAS", 10},
                                                       {"NOSOL", 10}}};
    constexpr std::array<Field, 8> timestep_layout{{{"DTINIT", 10},
                                                    {"TSSFAC", 10},
                                                    {"ISDO", 10},
                                                    {"TSLIMT", 10},
                                                    {"DT2MS", 10},
                                                    {"LCTM", 10},
                                                    {"ERODE", 10},
                                                    {"MS1ST", 10}}};
    constexpr std::array<Field, 5> d3plot_layout{
        {{"DT", 10}, {"LCDT", 10}, {"BEAM", 10}, {"NPLTC", 10}, {"PSETID", 10}}};
    constexpr std::array<Field, 4> glstat_layout{
        {{"DT", 10}, {"BINARY", 10}, {"LCUR", 10}, {"IOOPT", 10}}};

    std::string format_number(const double x)
    {
      std::ostringstream s;
      s.precision(6);
      s << x;
      return s.str();
    }

    /// Reads one deck: one method per keyword, each consuming its block's cards.
    class DeckReader
    {
    public:
      explicit DeckReader(const std::string &file) { deck_.file = file; }

      KeywordDeck read(std::istream &in)
      {
        for (const KeywordBlock &block : split_keywords(in, deck_.file))
          read_block(block);
        check_references();
        return std::move(deck_);
      }

    private:
      KeywordDeck deck_;
      // where each id was defined, to refuse duplicates with both lines
      std::map<long, std::size_t> node_lines_, part_lines_, material_lines_, curve_lines_,
          section_lines_, shell_lines_, solid_lines_, node_set_lines_, segment_set_lines_;
      /// node ids referenced by sets and constraints: (id, line, "*KEYWORD FIELD")
      struct NodeRef
      {
        long node;
        std::size_t line;
        std::string parameter;
      };
      std::vector<NodeRef> node_refs_;
      /// sphere cards with the last node of their NID..NID2 range, expanded once all nodes are read
      std::vector<std::pair<DeckSphere, long>> sphere_cards_;
      std::size_t discrete_element_line_ = 0;

      void warn(const std::size_t line, const std::string &message)
      {
        // line 0: the warning is about the deck as a whole
        deck_.warnings.push_back(
            deck_.file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message);
      }

      /// The title line of a keyword that has one, or empty.
      std::string title_of(const KeywordBlock &block, std::size_t &next)
      {
        if (next >= block.cards.size())
          throw InputError(deck_.file, block.line, block.keyword + " title", "",
                           "the title line is missing (truncated keyword)",
                           "a title line, then the cards");
        std::string title = block.cards[next++].text;
        while (!title.empty() && (title.back() == ' ' || title.back() == '\t'))
          title.pop_back();
        std::size_t start = 0;
        while (start < title.size() && (title[start] == ' ' || title[start] == '\t'))
          ++start;
        title = title.substr(start);
        if (title.size() > keyword::card_columns)
          {
            warn(block.cards[next - 1].line,
                 block.keyword + " title cut to its first 80 characters, as LS-DYNA reads it");
            title.resize(keyword::card_columns);
          }
        return title;
      }

      /// The next card of a block, or an error naming what is missing.
      Card next_card(const KeywordBlock &block, std::size_t &next, std::span<const Field> layout,
                     const std::string &which)
      {
        if (next >= block.cards.size())
          {
            std::string fields;
            for (const Field &f : layout)
              if (f.name.front() != '(')
                {
                  if (!fields.empty())
                    fields += ' ';
                  fields += f.name;
                }
            throw InputError(deck_.file, block.cards.empty() ? block.line : block.cards.back().line,
                             block.keyword + " " + which, "",
                             "missing: the keyword ends before this card (truncated keyword)",
                             "a card with " + fields);
          }
        return Card(deck_.file, block.keyword, block.cards[next++], layout);
      }

      /// Warns once per card line for each field that is set but not supported.
      void warn_unsupported_fields(const Card &card, std::initializer_list<std::size_t> fields,
                                   const std::string &why)
      {
        for (const std::size_t i : fields)
          if (!card.is_blank(i) && card.text(i) != "0" && card.text(i) != "0.0" &&
              card.text(i) != "0." && card.text(i) != ".0")
            warn(card.line(), card.parameter(i) + " = " + card.text(i) + " ignored: " + why);
      }

      void warn_extra_cards(const KeywordBlock &block, const std::size_t next,
                            const std::string &what)
      {
        if (next < block.cards.size())
          warn(block.cards[next].line, block.keyword + ": " +
                                           std::to_string(block.cards.size() - next) +
                                           " further card(s) ignored (" + what + ")");
      }

      void define_id(std::map<long, std::size_t> &lines, const Card &card, const std::size_t i,
                     const long id, const std::string &what)
      {
        if (id <= 0)
          throw card.error(i, what + " ids are positive", "> 0");
        const auto [it, inserted] = lines.emplace(id, card.line());
        if (!inserted)
          throw card.error(i,
                           what + " " + std::to_string(id) + " is already defined at line " +
                               std::to_string(it->second),
                           "an id not used by another " + what);
      }

      static void require_range(const Card &card, const std::size_t i, const double value,
                                const double lo, const double hi, const std::string &range)
      {
        if (!(value >= lo && value <= hi))
          throw card.error(i, "out of range", range);
      }

      void read_block(const KeywordBlock &block)
      {
        const std::string &k = block.keyword;
        if (k.size() > 1 && (k.back() == '+' || k.back() == '-'))
          throw InputError(deck_.file, block.line, "keyword", k,
                           "the '+' / '-' suffix (long or standard format per keyword) is not "
                           "supported",
                           "the keyword without suffix, in the standard 80-column format");
        if (k == "*KEYWORD")
          return read_keyword(block);
        if (!block.arguments.empty())
          warn(block.line, "text after " + k + " ignored: \"" + block.arguments + "\"");
        if (k == "*TITLE")
          {
            std::size_t next = 0;
            deck_.title = title_of(block, next);
            return warn_extra_cards(block, next, "*TITLE has one line");
          }
        if (k == "*NODE")
          return read_nodes(block);
        if (k == "*ELEMENT_DISCRETE_SPHERE" || k == "*ELEMENT_DISCRETE_SPHERE_VOLUME")
          return read_spheres(block, k.ends_with("_VOLUME"));
        if (k == "*ELEMENT_SHELL")
          return read_shells(block);
        if (k == "*ELEMENT_SOLID")
          return read_solids(block);
        if (k.starts_with("*ELEMENT_SOLID_") || k.starts_with("*ELEMENT_TSHELL") ||
            k.starts_with("*ELEMENT_SHELL_"))
          throw InputError(deck_.file, block.line, "keyword", k,
                           "this element option is not supported by demfem's keyword import",
                           "*ELEMENT_SOLID (8-node hexahedra; the structure is a deal.II solid)");
        if (k == "*SET_NODE_LIST" || k == "*SET_NODE_LIST_TITLE" || k == "*SET_NODE" ||
            k == "*SET_NODE_TITLE")
          return read_node_set(block, k.ends_with("_TITLE"));
        if (k == "*SET_SEGMENT" || k == "*SET_SEGMENT_TITLE")
          return read_segment_set(block, k.ends_with("_TITLE"));
        if (k == "*BOUNDARY_SPC_SET" || k == "*BOUNDARY_SPC_NODE")
          return read_spc(block, k == "*BOUNDARY_SPC_SET");
        if (k == "*PART")
          return read_part(block);
        if (k == "*MAT_ELASTIC" || k == "*MAT_ELASTIC_TITLE" || k == "*MAT_001" ||
            k == "*MAT_001_TITLE")
          return read_elastic(block, k.ends_with("_TITLE"));
        if (k == "*MAT_RIGID" || k == "*MAT_RIGID_TITLE" || k == "*MAT_020" ||
            k == "*MAT_020_TITLE")
          return read_rigid(block, k.ends_with("_TITLE"));
        if (k.starts_with("*SECTION_"))
          return read_section(block, k.ends_with("_TITLE"));
        if (k == "*CONTROL_DISCRETE_ELEMENT")
          return read_discrete_element(block);
        if (k == "*DEFINE_DE_TO_SURFACE_COUPLING" || k == "*DEFINE_DE_TO_SURFACE_COUPLING_TITLE")
          return read_coupling(block, k.ends_with("_TITLE"));
        if (k == "*DEFINE_CURVE" || k == "*DEFINE_CURVE_TITLE")
          return read_curve(block, k.ends_with("_TITLE"));
        if (k == "*LOAD_BODY_Z")
          return read_body_load(block);
        if (k == "*CONTROL_TERMINATION")
          return read_termination(block);
        if (k == "*CONTROL_TIMESTEP")
          return read_timestep(block);
        if (k == "*DATABASE_BINARY_D3PLOT")
          return read_output_interval(block, d3plot_layout, deck_.d3plot,
                                      "demfem writes VTU snapshots every DT only");
        if (k == "*DATABASE_GLSTAT")
          return read_output_interval(block, glstat_layout, deck_.glstat,
                                      "demfem writes diagnostics.csv every DT only");
        warn(block.line, k + " is not supported by demfem's keyword import; its " +
                             std::to_string(block.cards.size()) + " line(s) are not read");
      }

      void read_keyword(const KeywordBlock &block)
      {
        // *KEYWORD may carry a memory size (ignored: demfem sizes itself) or LONG=..., which
        // switches every card to 20-column fields.
        std::string upper = block.arguments;
        for (char &c : upper)
          c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        if (upper.find("LONG") != std::string::npos)
          throw InputError(deck_.file, block.line, "*KEYWORD", block.arguments,
                           "the long (20-column) format is not supported",
                           "*KEYWORD without LONG=, i.e. the standard 80-column format");
        if (!block.cards.empty())
          warn(block.cards.front().line,
               "*KEYWORD: " + std::to_string(block.cards.size()) + " line(s) ignored");
      }

      void read_nodes(const KeywordBlock &block)
      {
        for (std::size_t next = 0; next < block.cards.size();)
          {
            const Card c = next_card(block, next, node_layout, "card");
            DeckNode node;
            node.id = c.integer(0, std::nullopt);
            define_id(node_lines_, c, 0, node.id, "node");
            for (std::size_t d = 0; d < 3; ++d)
              node.x[d] = c.real(1 + d, 0.0);
            warn_unsupported_fields(c, {4, 5},
                                    "nodal constraints (TC, RC) are not imported; demfem walls "
                                    "are fixed and spheres are free");
            node.line = c.line();
            deck_.nodes.push_back(node);
          }
      }

      void read_spheres(const KeywordBlock &block, const bool volume)
      {
        for (std::size_t next = 0; next < block.cards.size();)
          {
            const Card c = next_card(block, next, sphere_layout, "card");
            DeckSphere s;
            s.node = c.integer(0, std::nullopt);
            s.part = c.integer(1, std::nullopt);
            s.mass = c.real(2, 0.0);
            s.inertia = c.real(3, 0.0);
            s.radius = c.real(4, std::nullopt);
            s.volume = volume;
            s.line = c.line();
            if (s.mass < 0.0)
              throw c.error(2, "negative", ">= 0 (blank or 0: from eq. (2))");
            if (s.inertia < 0.0)
              throw c.error(3, "negative", ">= 0 (blank or 0: from eq. (2))");
            if (!(s.radius > 0.0))
              throw c.error(4, "a sphere needs a positive radius", "> 0");
            warn_unsupported_fields(c, {5, 6}, "unused field");
            const long last = c.integer(7, 0);
            if (last != 0 && last < s.node)
              throw c.error(7, "the node range NID..NID2 is empty",
                            "0 (one sphere) or >= NID = " + std::to_string(s.node));
            sphere_cards_.push_back({s, std::max(last, s.node)});
          }
      }

      void read_shells(const KeywordBlock &block)
      {
        for (std::size_t next = 0; next < block.cards.size();)
          {
            const Card c = next_card(block, next, shell_layout, "card");
            DeckShell s;
            s.id = c.integer(0, std::nullopt);
            define_id(shell_lines_, c, 0, s.id, "shell element");
            s.part = c.integer(1, std::nullopt);
            for (std::size_t k = 0; k < 4; ++k)
              s.nodes[k] = c.integer(2 + k, k == 3 ? std::optional<long>(0) : std::nullopt);
            if (s.nodes[3] == 0)
              s.nodes[3] = s.nodes[2]; // LS-DYNA: a triangle repeats N3 (blank N4 is the same)
            for (std::size_t k = 6; k < 10; ++k)
              if (!c.is_blank(k) && c.integer(k, 0) != 0)
                throw c.error(k, "higher-order shells are not supported", "blank or 0");
            s.line = c.line();
            deck_.shells.push_back(s);
          }
      }

      void read_solids(const KeywordBlock &block)
      {
        for (std::size_t next = 0; next < block.cards.size();)
          {
            const Card c = next_card(block, next, solid_layout, "card");
            DeckSolid e;
            e.id = c.integer(0, std::nullopt);
            define_id(solid_lines_, c, 0, e.id, "solid element");
            e.part = c.integer(1, std::nullopt);
            bool nodes_blank = true;
            for (std::size_t k = 2; k < 10; ++k)
              nodes_blank = nodes_blank && c.is_blank(k);
            if (nodes_blank)
              {
                // the two-card form: EID PID, then N1 ... N10 on the next card
                const Card n = next_card(block, next, solid_layout_2, "card 2 (N1-N10)");
                for (std::size_t k = 0; k < 8; ++k)
                  e.nodes[k] = n.integer(k, std::nullopt);
                for (std::size_t k = 8; k < 10; ++k)
                  if (n.integer(k, 0) != 0)
                    throw n.error(k, "10-node tetrahedra are not supported",
                                  "blank or 0 (8-node hexahedra)");
                e.line = n.line();
              }
            else
              {
                for (std::size_t k = 0; k < 8; ++k)
                  e.nodes[k] = c.integer(2 + k, std::nullopt);
                e.line = c.line();
              }
            deck_.solids.push_back(e);
          }
      }

      /// A set's card 1 (SID DA1-DA4 SOLVER): the id; the attributes are not used.
      long read_set_header(const KeywordBlock &block, std::size_t &next,
                           std::map<long, std::size_t> &lines, const std::string &what,
                           std::size_t &line)
      {
        const Card c = next_card(block, next, set_layout_1, "card 1");
        const long id = c.integer(0, std::nullopt);
        define_id(lines, c, 0, id, what);
        warn_unsupported_fields(c, {1, 2, 3, 4}, "set attributes are not used by demfem");
        if (!c.is_blank(5) && c.text(5) != "MECH")
          throw c.error(5, "only the mechanical solver is imported", "blank or MECH");
        line = c.line();
        return id;
      }

      void read_node_set(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        if (titled)
          title_of(block, next);
        DeckNodeSet set;
        set.id = read_set_header(block, next, node_set_lines_, "node set", set.line);
        while (next < block.cards.size())
          {
            const Card c = next_card(block, next, node_list_layout, "NID card");
            for (std::size_t k = 0; k < 8; ++k)
              {
                const long n = c.integer(k, 0);
                if (n < 0)
                  throw c.error(k, "node ids are positive", "> 0, or blank/0 for none");
                if (n == 0)
                  continue;
                node_refs_.push_back({n, c.line(), c.parameter(k)});
                set.nodes.push_back(n);
              }
          }
        if (set.nodes.empty())
          throw InputError(deck_.file, set.line, block.keyword + " SID", std::to_string(set.id),
                           "the node set has no nodes", "cards of NID1-NID8 after card 1");
        deck_.node_sets.push_back(set);
      }

      void read_segment_set(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        if (titled)
          title_of(block, next);
        DeckSegmentSet set;
        set.id = read_set_header(block, next, segment_set_lines_, "segment set", set.line);
        while (next < block.cards.size())
          {
            const Card c = next_card(block, next, segment_layout, "segment card");
            std::array<long, 4> seg{};
            for (std::size_t k = 0; k < 4; ++k)
              {
                seg[k] = c.integer(k, k == 3 ? std::optional<long>(0) : std::nullopt);
                if (seg[k] < 0 || (seg[k] == 0 && k < 3))
                  throw c.error(k, "node ids are positive",
                                k == 3 ? "> 0 (blank: a triangle)" : "> 0");
              }
            if (seg[3] == 0)
              seg[3] = seg[2]; // a triangle, as for shells
            for (std::size_t k = 0; k < 4; ++k)
              node_refs_.push_back({seg[k], c.line(), c.parameter(k)});
            warn_unsupported_fields(c, {4, 5, 6, 7}, "segment attributes are not used by demfem");
            set.segments.push_back(seg);
            set.segment_lines.push_back(c.line());
          }
        if (set.segments.empty())
          throw InputError(deck_.file, set.line, block.keyword + " SID", std::to_string(set.id),
                           "the segment set has no segments", "cards of N1-N4 after card 1");
        deck_.segment_sets.push_back(set);
      }

      void read_spc(const KeywordBlock &block, const bool is_set)
      {
        for (std::size_t next = 0; next < block.cards.size();)
          {
            const Card c = next_card(block, next,
                                     is_set ? std::span<const Field>(spc_set_layout)
                                            : std::span<const Field>(spc_node_layout),
                                     "card");
            DeckSpc spc;
            spc.is_set = is_set;
            spc.id = c.integer(0, std::nullopt);
            if (spc.id <= 0)
              throw c.error(0, is_set ? "node set ids are positive" : "node ids are positive",
                            "> 0");
            if (c.integer(1, 0) != 0)
              throw c.error(1, "local coordinate systems are not supported", "0 (global)");
            for (std::size_t d = 0; d < 6; ++d)
              {
                const long dof = c.integer(2 + d, 0);
                if (dof != 0 && dof != 1)
                  throw c.error(2 + d, "out of range", "0 (free) or 1 (constrained)");
                if (d < 3)
                  spc.fixed[d] = dof == 1;
                else if (dof == 1)
                  warn(c.line(), c.parameter(2 + d) +
                                     " = 1 ignored: the nodes of solid elements have no "
                                     "rotations, a rotational constraint is meaningless for "
                                     "them");
              }
            if (!(spc.fixed[0] || spc.fixed[1] || spc.fixed[2]))
              warn(c.line(), block.keyword + " " + std::to_string(spc.id) +
                                 ": DOFX = DOFY = DOFZ = 0 constrains nothing");
            spc.line = c.line();
            if (!is_set)
              node_refs_.push_back({spc.id, c.line(), c.parameter(0)});
            deck_.spcs.push_back(spc);
          }
      }

      void read_part(const KeywordBlock &block)
      {
        // *PART is a heading line and one card, repeated.
        for (std::size_t next = 0; next < block.cards.size();)
          {
            DeckPart p;
            p.heading = title_of(block, next);
            const Card c = next_card(block, next, part_layout, "card 2");
            p.id = c.integer(0, std::nullopt);
            define_id(part_lines_, c, 0, p.id, "part");
            p.section = c.integer(1, 0);
            p.material = c.integer(2, std::nullopt);
            warn_unsupported_fields(c, {3, 4, 5, 6, 7},
                                    "equation of state, hourglass, gravity, adaptivity and "
                                    "thermal options do not apply to demfem spheres and walls");
            p.line = c.line();
            deck_.parts.push_back(p);
          }
      }

      void read_elastic(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        DeckMaterial m;
        if (titled)
          m.title = title_of(block, next);
        const Card c = next_card(block, next, elastic_layout, "card 1");
        m.id = c.integer(0, std::nullopt);
        define_id(material_lines_, c, 0, m.id, "material");
        m.density = c.real(1, std::nullopt);
        m.young_modulus = c.real(2, std::nullopt);
        m.poisson_ratio = c.real(3, 0.0);
        if (!(m.density > 0.0))
          throw c.error(1, "out of range", "RO > 0");
        if (!(m.young_modulus > 0.0))
          throw c.error(2, "out of range", "E > 0");
        if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
          throw c.error(3, "out of range", "-1 < PR < 0.5");
        warn_unsupported_fields(c, {4, 5, 6},
                                "beam damping (DA, DB) and the fluid bulk modulus (K) do not "
                                "apply to spheres");
        m.line = c.line();
        deck_.materials.push_back(m);
        warn_extra_cards(block, next, "*MAT_ELASTIC has one card");
      }

      void read_rigid(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        DeckRigidMaterial m;
        if (titled)
          m.title = title_of(block, next);
        const Card c1 = next_card(block, next, rigid_layout_1, "card 1");
        m.id = c1.integer(0, std::nullopt);
        define_id(material_lines_, c1, 0, m.id, "material");
        m.density = c1.real(1, std::nullopt);
        m.young_modulus = c1.real(2, std::nullopt);
        m.poisson_ratio = c1.real(3, 0.0);
        if (!(m.density > 0.0))
          throw c1.error(1, "out of range", "RO > 0");
        if (!(m.young_modulus > 0.0))
          throw c1.error(2, "out of range", "E > 0");
        if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
          throw c1.error(3, "out of range", "-1 < PR < 0.5");
        warn_unsupported_fields(c1, {4, 5, 6, 7}, "rigid-body coupling options are not imported");
        m.line = c1.line();
        // LS-DYNA needs cards 2 and 3; a deck cut after card 1 is accepted as "no constraints".
        if (next < block.cards.size())
          {
            const Card c2 = next_card(block, next, rigid_layout_2, "card 2");
            // the manual gives CMO, CON1, CON2 as reals (1.0, 7.0); they are codes
            for (std::size_t i = 0; i < 3; ++i)
              {
                const double code = c2.real(i, 0.0);
                if (code != std::floor(code) || std::abs(code) > 1e6)
                  throw c2.error(i, "not an integer code", "an integer code such as 1 or 7");
                (i == 0 ? m.cmo : i == 1 ? m.con1 : m.con2) = static_cast<long>(code);
              }
          }
        if (next < block.cards.size())
          {
            const Card c3 = next_card(block, next, rigid_layout_3, "card 3");
            warn_unsupported_fields(c3, {0, 1, 2, 3, 4, 5}, "local axes of a rigid body");
          }
        deck_.rigid_materials.push_back(m);
        warn_extra_cards(block, next, "*MAT_RIGID has three cards");
      }

      void read_section(const KeywordBlock &block, const bool titled)
      {
        // Sections carry element formulations: nothing a sphere or a rigid wall needs. Only the
        // id is read, so that *PART references can be checked; the rest is not parsed because
        // its layout depends on the section type.
        std::size_t next = 0;
        if (titled)
          title_of(block, next);
        const bool solid =
            block.keyword == "*SECTION_SOLID" || block.keyword == "*SECTION_SOLID_TITLE";
        const Card c = next_card(block, next,
                                 solid ? std::span<const Field>(section_solid_layout)
                                       : std::span<const Field>(section_layout),
                                 "card 1");
        DeckSection s;
        s.id = c.integer(0, std::nullopt);
        define_id(section_lines_, c, 0, s.id, "section");
        s.keyword = block.keyword;
        if (solid)
          {
            s.elform = c.integer(1, 1);
            if (s.elform == 0) // the manual: 0 means the default
              s.elform = 1;
            warn_unsupported_fields(c, {2, 6, 7},
                                    "ambient element type, cohesive and gasket options do not "
                                    "apply to demfem's solid");
          }
        s.line = c.line();
        deck_.sections.push_back(s);
      }

      void read_discrete_element(const KeywordBlock &block)
      {
        if (discrete_element_line_ != 0)
          throw InputError(deck_.file, block.line, "*CONTROL_DISCRETE_ELEMENT", "",
                           "given twice (first at line " + std::to_string(discrete_element_line_) +
                               ")",
                           "one *CONTROL_DISCRETE_ELEMENT per deck");
        discrete_element_line_ = block.line;
        DeckDiscreteElementControl &d = deck_.discrete_element;
        std::size_t next = 0;
        const Card c1 = next_card(block, next, discrete_layout_1, "card 1");
        d.ndamp = c1.real(0, 0.0);
        require_range(c1, 0, d.ndamp, 0.0, 1.0, "0 <= NDAMP <= 1");
        d.tdamp = c1.real(1, 0.0);
        require_range(c1, 1, d.tdamp, 0.0, 1.0, "0 <= TDAMP <= 1");
        d.fric = c1.real(2, 0.0);
        require_range(c1, 2, d.fric, 0.0, 1e300, "FRIC >= 0");
        d.fricr = c1.real(3, 0.0);
        require_range(c1, 3, d.fricr, 0.0, 1e300, "FRICR >= 0");
        d.normk = c1.real(4, 0.01);
        if (d.normk == 0.0)
          throw c1.error(4, "zero stiffness",
                         "NORMK > 0 (scale of eq. 5) or NORMK < 0 (|NORMK| = K_n in N/m)");
        d.sheark = c1.real(5, 2.0 / 7.0);
        require_range(c1, 5, d.sheark, 1e-300, 1.0, "0 < SHEARK <= 1");
        d.cap = c1.integer(6, 0);
        if (d.cap != 0 && d.cap != 1)
          throw c1.error(6, "out of range", "0 (dry) or 1 (wet)");
        d.mxnsc = c1.integer(7, 0);
        if (d.mxnsc < 0 || d.mxnsc > 1'000'000)
          throw c1.error(7, "out of range", "0 <= MXNSC <= 1000000");
        d.line = c1.line();
        if (next < block.cards.size())
          {
            const Card c2 = next_card(block, next, discrete_layout_2, "card 2");
            d.gamma = c2.real(0, 0.0);
            require_range(c2, 0, d.gamma, 0.0, 1e300, "GAMMA >= 0");
            d.capvol = c2.real(1, 0.0);
            require_range(c2, 1, d.capvol, 0.0, 1e300, "CAPVOL >= 0");
            d.capang = c2.real(2, 0.0);
            require_range(c2, 2, d.capang, 0.0, 90.0, "0 <= CAPANG <= 90 (degrees)");
            warn_unsupported_fields(c2, {3, 4, 5, 6, 7},
                                    "newer *CONTROL_DISCRETE_ELEMENT fields are not imported");
          }
        warn_extra_cards(block, next,
                         "cards 3 and later of *CONTROL_DISCRETE_ELEMENT (LNORM, FRICD, thermal, "
                         "soft constraint ...) are not imported");
      }

      void read_coupling(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        DeckSurfaceCoupling s;
        if (titled)
          s.title = title_of(block, next);
        const Card c1 = next_card(block, next, coupling_layout_1, "card 1");
        s.slave = c1.integer(0, std::nullopt);
        s.master = c1.integer(1, std::nullopt);
        s.slave_type = c1.integer(2, 0);
        s.master_type = c1.integer(3, 0);
        if (s.slave_type != 3)
          throw c1.error(2,
                         "only a part of spheres can be coupled (node sets, nodes and part "
                         "sets are not supported)",
                         "3 (SLAVE is a part id)");
        if (s.master_type != 1 && s.master_type != 2)
          throw c1.error(3,
                         "only a shell part or a segment set of solids can be the surface "
                         "(part sets are not supported)",
                         "1 (MASTER is a part of one rigid shell) or 2 (MASTER is a "
                         "*SET_SEGMENT of solid faces)");
        s.line = c1.line();
        const Card c2 = next_card(block, next, coupling_layout_2, "card 2");
        s.frics = c2.real(0, 0.0);
        require_range(c2, 0, s.frics, 0.0, 1e300, "FRICS >= 0");
        s.fricd = c2.real(1, 0.0);
        require_range(c2, 1, s.fricd, 0.0, 1e300, "FRICD (rolling friction) >= 0");
        s.damp = c2.real(2, 0.0);
        require_range(c2, 2, s.damp, 0.0, 1.0, "0 <= DAMP <= 1");
        warn_unsupported_fields(c2, {3}, "demfem's neighbour search needs no bucket-sort period");
        for (const std::size_t i : {4u, 5u, 6u})
          if (c2.integer(i, 0) != 0)
            throw c2.error(i, "surface velocity curves are not supported", "0");
        warn_unsupported_fields(c2, {7}, "wear is not modelled");
        deck_.surface_couplings.push_back(s);
        warn_extra_cards(block, next,
                         "wear parameters and SFP/SFT/BT/DT of cards 3 and 4 are not imported");
      }

      void read_curve(const KeywordBlock &block, const bool titled)
      {
        std::size_t next = 0;
        DeckCurve curve;
        if (titled)
          curve.title = title_of(block, next);
        const Card c = next_card(block, next, curve_layout, "card 1");
        curve.id = c.integer(0, std::nullopt);
        define_id(curve_lines_, c, 0, curve.id, "curve");
        curve.sfa = c.real(2, 1.0);
        curve.sfo = c.real(3, 1.0);
        if (curve.sfa == 0.0) // the manual: 0 means 1
          curve.sfa = 1.0;
        if (curve.sfo == 0.0)
          curve.sfo = 1.0;
        curve.offa = c.real(4, 0.0);
        curve.offo = c.real(5, 0.0);
        warn_unsupported_fields(c, {1, 6, 7},
                                "dynamic relaxation, data type and discretisation options "
                                "do not apply");
        curve.line = c.line();
        while (next < block.cards.size())
          {
            const Card p = next_card(block, next, curve_point_layout, "point");
            const double a = p.real(0, 0.0), o = p.real(1, 0.0);
            if (!curve.points.empty() && !(a > curve.points.back()[0]))
              throw p.error(0, "abscissas must increase",
                            "> " + format_number(curve.points.back()[0]));
            curve.points.push_back({a, o});
            curve.point_lines.push_back(p.line());
          }
        if (curve.points.empty())
          throw InputError(deck_.file, c.line(), block.keyword + " A", "",
                           "the curve has no points (truncated keyword)",
                           "at least one card A O after card 1");
        deck_.curves.push_back(curve);
      }

      void read_body_load(const KeywordBlock &block)
      {
        if (deck_.body_load_z)
          throw InputError(deck_.file, block.line, block.keyword, "",
                           "given twice (first at line " + std::to_string(deck_.body_load_z->line) +
                               ")",
                           "one *LOAD_BODY_Z per deck");
        std::size_t next = 0;
        const Card c = next_card(block, next, body_load_layout, "card 1");
        DeckBodyLoad load;
        load.curve = c.integer(0, std::nullopt);
        load.scale = c.real(1, 1.0);
        warn_unsupported_fields(c, {2}, "demfem has no dynamic relaxation phase");
        warn_unsupported_fields(c, {3, 4, 5},
                                "the centre of a body load only matters for rotations");
        if (c.integer(6, 0) != 0)
          throw c.error(6, "local coordinate systems are not supported", "0 (global)");
        load.line = c.line();
        deck_.body_load_z = load;
        warn_extra_cards(block, next, "*LOAD_BODY_Z has one card");
      }

      void read_termination(const KeywordBlock &block)
      {
        if (deck_.termination)
          throw InputError(deck_.file, block.line, block.keyword, "",
                           "given twice (first at line " + std::to_string(deck_.termination->line) +
                               ")",
                           "one *CONTROL_TERMINATION per deck");
        std::size_t next = 0;
        const Card c = next_card(block, next, termination_layout, "card 1");
        DeckTermination t;
        t.end_time = c.real(0, 0.0);
        if (!(t.end_time > 0.0))
          throw c.error(0, "the run must end at a positive time", "ENDTIM > 0");
        warn_unsupported_fields(c, {1, 2, 3, 4, 5},
                                "demfem ends a run at ENDTIM only (no cycle, step, energy or "
                                "mass criteria)");
        t.line = c.line();
        deck_.termination = t;
        warn_extra_cards(block, next, "*CONTROL_TERMINATION has one card");
      }

      void read_timestep(const KeywordBlock &block)
      {
        if (deck_.time_step)
          throw InputError(deck_.file, block.line, block.keyword, "",
                           "given twice (first at line " + std::to_string(deck_.time_step->line) +
                               ")",
                           "one *CONTROL_TIMESTEP per deck");
        std::size_t next = 0;
        const Card c = next_card(block, next, timestep_layout, "card 1");
        DeckTimeStep t;
        t.dtinit = c.real(0, 0.0);
        if (t.dtinit < 0.0)
          throw c.error(0, "negative", "DTINIT >= 0 (0: LS-DYNA chooses)");
        t.tssfac = c.real(1, 0.9);
        if (t.tssfac == 0.0) // the manual: 0 means the default
          t.tssfac = 0.9;
        require_range(c, 1, t.tssfac, 1e-300, 1.0, "0 < TSSFAC <= 1");
        if (c.real(4, 0.0) != 0.0)
          throw c.error(4, "mass scaling is not supported", "0");
        warn_unsupported_fields(c, {2, 3, 5, 6, 7},
                                "shell, limit, curve and erosion options of the time step do "
                                "not apply to demfem");
        if (t.dtinit != 0.0)
          warn(c.line(), "*CONTROL_TIMESTEP DTINIT = " + c.text(0) +
                             " ignored: demfem takes every step as TSSFAC x its critical step");
        t.line = c.line();
        deck_.time_step = t;
        warn_extra_cards(block, next, "card 2 of *CONTROL_TIMESTEP is not imported");
      }

      void read_output_interval(const KeywordBlock &block, std::span<const Field> layout,
                                std::optional<DeckOutputInterval> &interval, const std::string &why)
      {
        if (interval)
          throw InputError(deck_.file, block.line, block.keyword, "",
                           "given twice (first at line " + std::to_string(interval->line) + ")",
                           "one " + block.keyword + " per deck");
        std::size_t next = 0;
        const Card c = next_card(block, next, layout, "card 1");
        DeckOutputInterval out;
        out.dt = c.real(0, 0.0);
        if (out.dt < 0.0)
          throw c.error(0, "negative output interval", "DT >= 0 (0: no output)");
        if (layout.size() == 5)
          warn_unsupported_fields(c, {1, 2, 3, 4}, why);
        else
          warn_unsupported_fields(c, {1, 2, 3}, why);
        out.line = c.line();
        interval = out;
        warn_extra_cards(block, next, "only card 1 (DT) is imported");
      }

      void check_references()
      {
        const std::string &f = deck_.file;
        // NID2 > NID: a sphere on every node whose id lies in [NID, NID2] (so the range is
        // bounded by the nodes of the deck, whatever NID2 says).
        std::map<long, std::size_t> sphere_of_node; // node -> line of its sphere card
        for (const auto &[card, last] : sphere_cards_)
          {
            if (!node_lines_.count(card.node))
              throw InputError(f, card.line, "*ELEMENT_DISCRETE_SPHERE NID",
                               std::to_string(card.node), "no *NODE with this id",
                               "the id of a node of the deck");
            if (!part_lines_.count(card.part))
              throw InputError(f, card.line, "*ELEMENT_DISCRETE_SPHERE PID",
                               std::to_string(card.part), "no *PART with this id",
                               "the id of a part of the deck");
            for (auto n = node_lines_.lower_bound(card.node);
                 n != node_lines_.end() && n->first <= last; ++n)
              {
                const auto [it, inserted] = sphere_of_node.emplace(n->first, card.line);
                if (!inserted)
                  throw InputError(
                      f, card.line, "*ELEMENT_DISCRETE_SPHERE NID", std::to_string(n->first),
                      "this node already carries the sphere of line " + std::to_string(it->second),
                      "one sphere per node");
                DeckSphere one = card;
                one.node = n->first;
                deck_.spheres.push_back(one);
              }
          }
        for (const DeckShell &s : deck_.shells)
          {
            for (std::size_t k = 0; k < 4; ++k)
              if (!node_lines_.count(s.nodes[k]))
                throw InputError(f, s.line, "*ELEMENT_SHELL N" + std::to_string(k + 1),
                                 std::to_string(s.nodes[k]), "no *NODE with this id",
                                 "the id of a node of the deck");
            if (!part_lines_.count(s.part))
              throw InputError(f, s.line, "*ELEMENT_SHELL PID", std::to_string(s.part),
                               "no *PART with this id", "the id of a part of the deck");
          }
        for (const DeckSolid &e : deck_.solids)
          {
            for (std::size_t k = 0; k < 8; ++k)
              if (!node_lines_.count(e.nodes[k]))
                throw InputError(f, e.line, "*ELEMENT_SOLID N" + std::to_string(k + 1),
                                 std::to_string(e.nodes[k]),
                                 "no *NODE with this id (element " + std::to_string(e.id) + ")",
                                 "the id of a node of the deck");
            if (!part_lines_.count(e.part))
              throw InputError(f, e.line, "*ELEMENT_SOLID PID", std::to_string(e.part),
                               "no *PART with this id (element " + std::to_string(e.id) + ")",
                               "the id of a part of the deck");
          }
        for (const NodeRef &r : node_refs_)
          if (!node_lines_.count(r.node))
            throw InputError(f, r.line, r.parameter, std::to_string(r.node),
                             "no *NODE with this id", "the id of a node of the deck");
        for (const DeckSpc &s : deck_.spcs)
          if (s.is_set && !node_set_lines_.count(s.id))
            throw InputError(f, s.line, "*BOUNDARY_SPC_SET NSID", std::to_string(s.id),
                             "no *SET_NODE_LIST with this id", "the id of a node set of the deck");
        // a deformable shell: demfem's structures are solids, its walls rigid
        {
          std::set<long> elastic_ids;
          for (const DeckMaterial &m : deck_.materials)
            elastic_ids.insert(m.id);
          std::map<long, const DeckPart *> part_of;
          for (const DeckPart &p : deck_.parts)
            part_of[p.id] = &p;
          for (const DeckShell &s : deck_.shells)
            if (elastic_ids.count(part_of.at(s.part)->material))
              throw InputError(
                  f, s.line, "*ELEMENT_SHELL PID", std::to_string(s.part),
                  "shell element " + std::to_string(s.id) + " is in a part of *MAT_ELASTIC " +
                      std::to_string(part_of.at(s.part)->material) +
                      ": deformable shells are not supported (demfem's structures are solids)",
                  "mesh a deformable plate with *ELEMENT_SOLID hexahedra (two or more through "
                  "its thickness), or give a fixed wall a *MAT_RIGID part");
        }
        for (const DeckPart &p : deck_.parts)
          {
            if (!material_lines_.count(p.material))
              throw InputError(f, p.line, "*PART MID", std::to_string(p.material),
                               "no *MAT_ELASTIC or *MAT_RIGID with this id",
                               "the id of a material of the deck");
            if (p.section != 0 && !section_lines_.count(p.section))
              warn(p.line, "*PART " + std::to_string(p.id) +
                               " SECID = " + std::to_string(p.section) +
                               " is not defined; demfem needs nothing from a section");
          }
        for (const DeckSurfaceCoupling &s : deck_.surface_couplings)
          {
            if (!part_lines_.count(s.slave))
              throw InputError(f, s.line, "*DEFINE_DE_TO_SURFACE_COUPLING SLAVE",
                               std::to_string(s.slave), "no *PART with this id",
                               "the id of a part of spheres");
            if (s.master_type == 1 && !part_lines_.count(s.master))
              throw InputError(f, s.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                               std::to_string(s.master), "no *PART with this id (MTYPE = 1)",
                               "the id of a part of shells");
            if (s.master_type == 2 && !segment_set_lines_.count(s.master))
              throw InputError(f, s.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                               std::to_string(s.master), "no *SET_SEGMENT with this id (MTYPE = 2)",
                               "the id of a segment set of the deck");
          }
        if (deck_.body_load_z && !curve_lines_.count(deck_.body_load_z->curve))
          throw InputError(f, deck_.body_load_z->line, "*LOAD_BODY_Z LCID",
                           std::to_string(deck_.body_load_z->curve),
                           "no *DEFINE_CURVE with this id", "the id of a curve of the deck");
      }
    };
  } // namespace

  KeywordDeck read_keyword_deck(std::istream &deck, const std::string &file_name)
  {
    return DeckReader(file_name).read(deck);
  }
} // namespace app::keyword

namespace app
{
  KeywordImport import_keyword_deck(std::istream &deck, const std::string &file_name)
  {
    return keyword::to_scene(keyword::read_keyword_deck(deck, file_name));
  }

  KeywordImport import_keyword_deck(const std::filesystem::path &deck)
  {
    std::ifstream in(deck, std::ios::binary);
    if (!in)
      throw InputError(deck.string(), 0, "", "", "cannot open the keyword deck", "a readable file");
    return import_keyword_deck(in, deck.string());
  }
} // namespace app
