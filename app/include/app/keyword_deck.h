#pragma once
/// @file
/// Import of the DES (discrete element sphere) subset of an LS-DYNA keyword deck, with the solid
/// structure of a coupled DES deck (hexahedra, constraints, coupled segments), into an
/// app::Scene, in three layers that can be used and tested one by one:
///
///  1. the tokenizer (`keyword::split_keywords`, `keyword::Card`): keyword blocks, `$` comments,
///     fixed-width and comma-separated cards, blank fields;
///  2. the reader (`keyword::read_keyword_deck`): the cards of each supported keyword, by the
///     LS-DYNA manual's field names, with their defaults, ranges and cross-references checked;
///  3. the conversion (`keyword::to_scene`, `import_keyword_deck`): the deck as a demfem scene.
///
/// Every problem in the deck is an app::InputError naming the file, the line, the keyword and
/// field (e.g. "*CONTROL_DISCRETE_ELEMENT NDAMP"), the value as written and the valid range.
/// Keywords and fields demfem does not support are listed in the warnings (with their line),
/// never dropped silently.
///
/// The supported keywords, with the choices made where LS-DYNA's behaviour is not one demfem has,
/// are listed in the documentation of read_keyword_deck().

#include <app/input_error.h>
#include <app/scene.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace app
{
  /**
   * The hexahedral mesh of a deck's `*ELEMENT_SOLID`, as the structure's `Mesh/File` will hold
   * it: vertices numbered from 0 in the order of their `*NODE` ids, cells with the LS-DYNA (and
   * Gmsh) corner order N1..N8 (N1-N4 one face, counter-clockwise seen from N5-N8), and the
   * boundary faces that carry a nonzero boundary id (a support or a coupled surface). Every
   * other boundary face has boundary id 0 (free), every cell material id 0.
   */
  struct StructureMesh
  {
    std::vector<std::array<double, 3>> vertices;   ///< [m]
    std::vector<long> vertex_node_ids;             ///< the *NODE id of each vertex
    std::vector<std::array<std::size_t, 8>> cells; ///< vertex indices N1..N8
    std::vector<long> cell_element_ids;            ///< the *ELEMENT_SOLID EID of each cell
    std::vector<unsigned int> cell_material_ids;   ///< all 0: one material per structure
    std::vector<std::array<std::size_t, 4>> faces; ///< labelled boundary faces
    std::vector<unsigned int> face_boundary_ids;   ///< > 0, one per face
    bool operator==(const StructureMesh &) const = default;
  };

  /// The mesh as a Gmsh 2.2 ASCII file (hexahedra of physical tag = material id, quadrangles
  /// of physical tag = boundary id), which deal.II's GridIn::read_msh reads with both ids.
  std::string gmsh_text(const StructureMesh &mesh);

  /// What import_keyword_deck() gives: the scene and what the reader could not carry over.
  struct KeywordImport
  {
    Scene scene;
    /// One line each, "<file>:<line>: <what was not imported and why>", in deck order.
    std::vector<std::string> warnings;
    /// The structure's mesh when the deck has `*ELEMENT_SOLID` (then scene.structures[0] has
    /// `Mesh/Kind = file` and must be written with write_imported_scene()).
    std::optional<StructureMesh> structure_mesh;
  };

  /**
   * Writes an imported scene to `scene_file` and, when it has a structure, its mesh beside it as
   * `<scene stem>.structure.msh` (the scene's `Mesh/File` is set to that name, relative to the
   * scene). Each file is written whole or not at all (write_file_atomically), the mesh first.
   * Returns the mesh file written, or an empty path.
   */
  std::filesystem::path write_imported_scene(KeywordImport &imported,
                                             const std::filesystem::path &scene_file);

  /**
   * Reads the LS-DYNA keyword deck `deck` and turns it into a scene (see
   * keyword::read_keyword_deck() for the keywords read and keyword::to_scene() for the mapping).
   * Throws InputError for a missing or unreadable file and for every error in the deck.
   */
  KeywordImport import_keyword_deck(const std::filesystem::path &deck);

  /// The same from a stream; `file_name` is only used in messages (for tests and fuzzing).
  KeywordImport import_keyword_deck(std::istream &deck, const std::string &file_name);

  namespace keyword
  {
    // ---- 1. tokenizer ------------------------------------------------------------------------

    /// Columns of a standard (not LONG) keyword card. A fixed-format card may not put text past
    /// them; comma-separated cards have no column limit.
    inline constexpr std::size_t card_columns = 80;

    /// One data line of a keyword block, as written (trailing CR removed).
    struct CardLine
    {
      std::size_t line = 0; ///< 1-based line number in the file
      std::string text;
    };

    /**
     * A keyword line and the data lines that follow it up to the next keyword. Comment lines
     * (`$` in column 1) are removed; blank lines are kept, because LS-DYNA reads a blank line as
     * a card whose fields all take their defaults.
     */
    struct KeywordBlock
    {
      std::string keyword;   ///< upper case, with the `*`, e.g. "*MAT_ELASTIC_TITLE"
      std::string arguments; ///< whatever follows the keyword on its line, trimmed
      std::size_t line = 0;  ///< line of the keyword
      std::vector<CardLine> cards;
    };

    /**
     * Splits a deck into keyword blocks, in file order. The deck must begin (after comments and
     * blank lines) with `*KEYWORD`; reading stops at `*END` (later lines are not read, as in
     * LS-DYNA), or at the end of the file. Throws InputError for data before `*KEYWORD`.
     */
    std::vector<KeywordBlock> split_keywords(std::istream &deck, const std::string &file_name);

    /// One field of a card layout: its manual name and width in columns (fixed format).
    struct Field
    {
      std::string_view name;
      std::size_t width;
    };

    /**
     * The fields of one card line, split by a layout.
     *
     * A line that contains a comma is free format: fields are separated by commas, a missing or
     * empty field is blank, surrounding spaces and tabs are ignored. Any other line is fixed
     * format: field k occupies the columns the layout gives it (a line ending early leaves the
     * remaining fields blank; a tab is refused, because its column is ambiguous; text past the
     * last field or past column 80 is refused, because LS-DYNA would not read it).
     *
     * Numbers follow Fortran's list of forms: integers `[+-]digits`; reals also `1.5`, `.5`,
     * `5.`, `1.5e3`, `1.5E+3`, `1.5D3` and `1.5+3` (exponent letter left out after a decimal
     * point). A blank field takes the default the caller passes; a blank field without a
     * default is an error ("required").
     */
    class Card
    {
    public:
      /// @param file, keyword for messages; `layout` must outlive the card.
      Card(std::string file, std::string keyword, const CardLine &line,
           std::span<const Field> layout);

      std::size_t n_fields() const { return values_.size(); }
      std::size_t line() const { return line_; }
      bool free_format() const { return free_format_; }
      /// True when field i is blank (it then takes its default).
      bool is_blank(const std::size_t i) const { return values_.at(i).empty(); }
      /// The text of field i, trimmed ("" when blank).
      const std::string &text(const std::size_t i) const { return values_.at(i); }

      /// Field i as a real; `default_value` when blank (std::nullopt: the field is required).
      double real(const std::size_t i, const std::optional<double> default_value) const;
      /// Field i as an integer; `default_value` when blank (std::nullopt: required).
      long integer(const std::size_t i, const std::optional<long> default_value) const;

      /// "*KEYWORD FIELD", the parameter name used in messages.
      std::string parameter(const std::size_t i) const;
      /// An InputError about field i with its text as the value.
      InputError error(const std::size_t i, const std::string &problem,
                       const std::string &valid_range = {}) const;

    private:
      std::string file_, keyword_;
      std::size_t line_;
      std::span<const Field> layout_;
      std::vector<std::string> values_;
      std::vector<std::size_t> first_column_; ///< 1-based, fixed format only
      bool free_format_ = false;
    };

    /// Parses a real in the forms Card accepts; std::nullopt if `text` is not one (or not finite).
    std::optional<double> parse_real(std::string_view text);
    /// Parses an integer `[+-]digits` that fits a long; std::nullopt otherwise.
    std::optional<long> parse_integer(std::string_view text);

    // ---- 2. reader ---------------------------------------------------------------------------

    /// `*NODE`: NID (8 columns), X Y Z (16 each), TC RC (8 each).
    struct DeckNode
    {
      long id = 0;
      std::array<double, 3> x{};
      std::size_t line = 0;
    };

    /// `*ELEMENT_DISCRETE_SPHERE{_VOLUME}`: NID PID MASS INERTIA RADIUS (10 columns each), and
    /// NID2 in columns 71–80 (spheres on every node NID..NID2 with the same data).
    struct DeckSphere
    {
      long node = 0;
      long part = 0;
      double mass = 0.0;    ///< MASS as written (0 when blank); with _VOLUME: the volume
      double inertia = 0.0; ///< INERTIA as written (0 when blank); with _VOLUME: 8/15 π r⁵
      double radius = 0.0;
      bool volume = false; ///< the _VOLUME option: MASS, INERTIA given for ρ = 1
      std::size_t line = 0;
    };

    /// `*PART`: the heading line, then PID SECID MID EOSID HGID GRAV ADPOPT TMID.
    struct DeckPart
    {
      long id = 0;
      std::string heading;
      long section = 0;
      long material = 0;
      std::size_t line = 0;
    };

    /// `*MAT_ELASTIC` (`*MAT_001`): MID RO E PR DA DB K.
    struct DeckMaterial
    {
      long id = 0;
      std::string title; ///< the _TITLE line, or empty
      double density = 0.0;
      double young_modulus = 0.0;
      double poisson_ratio = 0.0;
      std::size_t line = 0;
    };

    /// `*SECTION_<type>`: only its id is used (a discrete sphere takes nothing from a section),
    /// and for `*SECTION_SOLID` (SECID ELFORM AET) the element formulation.
    struct DeckSection
    {
      long id = 0;
      std::string keyword;
      long elform = 0; ///< `*SECTION_SOLID` ELFORM (default 1); 0 for other sections
      std::size_t line = 0;
    };

    /// `*ELEMENT_SOLID`: EID PID N1 ... N8 (8 columns each) on one card, or EID PID on a first
    /// card and N1 ... N8 on a second (the two-card form).
    struct DeckSolid
    {
      long id = 0;
      long part = 0;
      std::array<long, 8> nodes{};
      std::size_t line = 0; ///< of the card with the nodes
    };

    /// `*SET_NODE_LIST` (`*SET_NODE`): SID DA1 DA2 DA3 DA4 SOLVER, then NID1 ... NID8 per card.
    struct DeckNodeSet
    {
      long id = 0;
      std::vector<long> nodes;
      std::size_t line = 0;
    };

    /// `*SET_SEGMENT`: SID DA1 DA2 DA3 DA4 SOLVER, then one segment N1 N2 N3 N4 A1 ... A4 per
    /// card.
    struct DeckSegmentSet
    {
      long id = 0;
      std::vector<std::array<long, 4>> segments; ///< N4 = N3 for a triangle
      std::vector<std::size_t> segment_lines;
      std::size_t line = 0;
    };

    /// `*BOUNDARY_SPC_SET` (NSID CID DOFX DOFY DOFZ DOFRX DOFRY DOFRZ) or `*BOUNDARY_SPC_NODE`
    /// (NID and the same fields).
    struct DeckSpc
    {
      bool is_set = true;          ///< NSID (a node set) or NID (one node)
      long id = 0;                 ///< NSID or NID
      std::array<bool, 3> fixed{}; ///< DOFX DOFY DOFZ
      std::size_t line = 0;
    };

    /// `*CONTROL_DISCRETE_ELEMENT`, card 1 (NDAMP TDAMP FRIC FRICR NORMK SHEARK CAP MXNSC) and
    /// the optional card 2 (GAMMA CAPVOL CAPANG). Defaults as in the LS-DYNA manual, except
    /// SHEARK (see read_keyword_deck()).
    struct DeckDiscreteElementControl
    {
      double ndamp = 0.0;
      double tdamp = 0.0;
      double fric = 0.0;
      double fricr = 0.0;
      double normk = 0.01;
      double sheark = 2.0 / 7.0;
      long cap = 0;
      long mxnsc = 0;
      double gamma = 0.0;
      double capvol = 0.0;
      double capang = 0.0;
      std::size_t line = 0; ///< 0: the keyword is not in the deck (all defaults)
    };

    /// `*DEFINE_DE_TO_SURFACE_COUPLING`: SLAVE MASTER STYPE MTYPE, then FRICS FRICD DAMP BSORT
    /// LCVX LCVY LCVZ WEARC.
    struct DeckSurfaceCoupling
    {
      long slave = 0;
      long master = 0;
      long slave_type = 0;  ///< STYPE: 0 node set, 1 node, 2 part set, 3 part
      long master_type = 0; ///< MTYPE: 0 part set, 1 part, 2 segment set (see read_keyword_deck)
      double frics = 0.0;   ///< Coulomb friction against the surface
      double fricd = 0.0;   ///< rolling friction against the surface (the manual's name)
      double damp = 0.0;    ///< fraction of critical damping against the surface
      std::string title;
      std::size_t line = 0;
    };

    /// `*DEFINE_CURVE`: LCID SIDR SFA SFO OFFA OFFO DATTYP, then points A O (20 columns each).
    struct DeckCurve
    {
      long id = 0;
      double sfa = 1.0, sfo = 1.0, offa = 0.0, offo = 0.0;
      std::vector<std::array<double, 2>> points; ///< (abscissa, ordinate) as written
      std::vector<std::size_t> point_lines;      ///< line of each point
      std::string title;
      std::size_t line = 0;

      /// Ordinate at point k with the card's scale and offset: SFO·(O_k + OFFO).
      double value(const std::size_t k) const { return sfo * (points[k][1] + offo); }
    };

    /// `*LOAD_BODY_Z`: LCID SF LCIDDR XC YC ZC CID.
    struct DeckBodyLoad
    {
      long curve = 0;
      double scale = 1.0;
      std::size_t line = 0;
    };

    /// `*CONTROL_TERMINATION`: ENDTIM ENDCYC DTMIN ENDENG ENDMAS NOSOL.
    struct DeckTermination
    {
      double end_time = 0.0;
      std::size_t line = 0;
    };

    /// `*CONTROL_TIMESTEP`: DTINIT TSSFAC ISDO TSLIMT DT2MS LCTM ERODE MS1ST.
    struct DeckTimeStep
    {
      double dtinit = 0.0;
      double tssfac = 0.9;
      std::size_t line = 0;
    };

    /// `*DATABASE_BINARY_D3PLOT` (DT LCDT BEAM NPLTC PSETID) or `*DATABASE_GLSTAT` (DT BINARY
    /// LCUR IOOPT): the output interval DT.
    struct DeckOutputInterval
    {
      double dt = 0.0;
      std::size_t line = 0;
    };

    /// `*ELEMENT_SHELL`: EID PID N1 N2 N3 N4 (8 columns each; N5–N8 must be blank). A shell
    /// part coupled to the spheres becomes a wall.
    struct DeckShell
    {
      long id = 0;
      long part = 0;
      std::array<long, 4> nodes{}; ///< N3 = N4 for a triangle
      std::size_t line = 0;
    };

    /// `*MAT_RIGID` (`*MAT_020`): MID RO E PR ..., then CMO CON1 CON2. demfem walls are fixed,
    /// which is CMO = 1, CON1 = 7, CON2 = 7.
    struct DeckRigidMaterial
    {
      long id = 0;
      std::string title;
      double density = 0.0, young_modulus = 0.0, poisson_ratio = 0.0;
      long cmo = 0, con1 = 0, con2 = 0;
      std::size_t line = 0;
    };

    /// Everything read from a deck, by keyword, in deck order, before conversion.
    struct KeywordDeck
    {
      std::string file;
      std::string title; ///< `*TITLE`, or empty
      std::vector<DeckNode> nodes;
      std::vector<DeckSphere> spheres;
      std::vector<DeckPart> parts;
      std::vector<DeckMaterial> materials;
      std::vector<DeckSection> sections;
      DeckDiscreteElementControl discrete_element;
      std::vector<DeckSurfaceCoupling> surface_couplings;
      std::vector<DeckCurve> curves;
      std::optional<DeckBodyLoad> body_load_z;
      std::optional<DeckTermination> termination;
      std::optional<DeckTimeStep> time_step;
      std::optional<DeckOutputInterval> d3plot; ///< `*DATABASE_BINARY_D3PLOT`
      std::optional<DeckOutputInterval> glstat; ///< `*DATABASE_GLSTAT`
      std::vector<DeckShell> shells;
      std::vector<DeckRigidMaterial> rigid_materials;
      std::vector<DeckSolid> solids;
      std::vector<DeckNodeSet> node_sets;
      std::vector<DeckSegmentSet> segment_sets;
      std::vector<DeckSpc> spcs;
      std::vector<std::string> warnings;
    };

    /**
     * Reads the keyword blocks of a deck into a KeywordDeck, checking every field's type and
     * range and every reference (sphere → node, sphere → part, part → material, load → curve).
     *
     * Keywords read (names case-insensitive; `_TITLE` adds a title line where LS-DYNA has it):
     * `*KEYWORD`, `*TITLE`, `*NODE`, `*ELEMENT_DISCRETE_SPHERE`,
     * `*ELEMENT_DISCRETE_SPHERE_VOLUME`, `*PART`, `*MAT_ELASTIC` (`*MAT_001`),
     * `*SECTION_<any>` (id only), `*CONTROL_DISCRETE_ELEMENT`, `*DEFINE_DE_TO_SURFACE_COUPLING`,
     * `*DEFINE_CURVE`, `*LOAD_BODY_Z`, `*CONTROL_TERMINATION`,
     * `*CONTROL_TIMESTEP`, `*ELEMENT_SHELL`, `*MAT_RIGID` (`*MAT_020`),
     * `*DATABASE_BINARY_D3PLOT`, `*DATABASE_GLSTAT`, `*END`; for a solid structure
     * `*ELEMENT_SOLID`, `*SECTION_SOLID` (SECID ELFORM), `*SET_NODE_LIST` (`*SET_NODE`),
     * `*BOUNDARY_SPC_SET`, `*BOUNDARY_SPC_NODE`, `*SET_SEGMENT`. Any other keyword is a warning;
     * `*ELEMENT_SOLID_<option>`, `*ELEMENT_SHELL_<option>` and `*ELEMENT_TSHELL` are refused.
     *
     * Solid structures (the choices where LS-DYNA and demfem differ; see to_scene()):
     * - `*ELEMENT_SOLID`: 8-node hexahedra only, on one card (EID PID N1-N8) or two (EID PID,
     *   then N1-N10 with N9 = N10 = 0). A repeated node (a tetrahedron, pyramid or pentahedron
     *   written as a degenerate hex) and a hexahedron whose Jacobian is not positive at every
     *   corner and the centre (inverted: N1-N4 clockwise seen from N5-N8, or flat) are refused
     *   with the element id and line.
     * - `*ELEMENT_SHELL` of a `*MAT_ELASTIC` part (a deformable shell) is refused: demfem's
     *   structures are solids (mesh the plate with hexahedra) and its walls rigid (a `*MAT_RIGID`
     *   shell part, coupled, is still a rectangle wall).
     * - `*SECTION_SOLID` ELFORM 1, 2, -1, -2 (0 means 1) is accepted with a warning that it is not
     *   carried over: the structure uses FE_Q of degree `Degree` (imported as 1: the deck's 8
     *   nodes, full Gauss integration, no hourglass modes); other ELFORM values are refused.
     * - `*MAT_ELASTIC` of the solid parts: RO > 0, E > 0, -1 < PR < 0.5; all solid parts must
     *   share one material (the structure has one).
     * - `*BOUNDARY_SPC_SET` NSID CID DOFX DOFY DOFZ DOFRX DOFRY DOFRZ and `*BOUNDARY_SPC_NODE`
     *   NID ...: CID = 0 only, DOFs 0 or 1; DOFRX-DOFRZ = 1 is a warning (a solid's nodes have no
     *   rotations). demfem holds boundary faces, not nodes (see to_scene()).
     * - `*DEFINE_DE_TO_SURFACE_COUPLING` with MTYPE = 2: MASTER is a `*SET_SEGMENT` of faces of
     *   the solid (unsure: the manual versions we know list MTYPE 0 part set and 1 part only;
     *   demfem reads 2 as a segment set, the surface a DES deck couples to solids). SLAVE,
     *   STYPE = 3 and FRICS FRICD DAMP as for a rigid wall.
     * - Units: as everywhere in the import, the deck's numbers are taken as SI (m, kg, s, N, Pa).
     *
     * Defaults, from the LS-DYNA manual as we know it; where we are unsure it says so:
     * - `*CONTROL_DISCRETE_ELEMENT`: NDAMP = TDAMP = FRIC = FRICR = 0, NORMK = 0.01, CAP = 0,
     *   GAMMA = CAPVOL = CAPANG = 0. SHEARK = 2/7: the value the paper suggests; some
     *   versions of the manual list a default of 0 (unsure which LS-DYNA applies; 0 would be
     *   refused by demfem, whose tangential spring needs SHEARK > 0).
     * - `*ELEMENT_DISCRETE_SPHERE`: MASS and INERTIA have no default in LS-DYNA; a blank (or 0)
     *   MASS/INERTIA is accepted here and means "from eq. (2)" (a demfem convenience).
     * - `*DEFINE_DE_TO_SURFACE_COUPLING`: FRICS, FRICD, DAMP default to 0 (unsure: the manual
     *   gives no default); STYPE = MTYPE = 0, which demfem refuses (it needs STYPE = 3, a part
     *   of spheres, and MTYPE = 1, a part of shells).
     * - `*DEFINE_CURVE`: SFA = SFO = 1 (0 also means 1), OFFA = OFFO = 0.
     * - `*LOAD_BODY_Z`: SF = 1. `*CONTROL_TIMESTEP`: TSSFAC = 0.9 (0 also means 0.9).
     */
    KeywordDeck read_keyword_deck(std::istream &deck, const std::string &file_name);

    /**
     * The scene of a deck and the warnings of everything the scene cannot carry:
     * - each `*MAT_ELASTIC` used by spheres is a material (named by its title, else
     *   "material <MID>"); the spheres of each part are one list insertion (named by the part
     *   heading), at their node positions, at rest; MASS and INERTIA, when given, must match
     *   eq. (2) to 0.1 %, because demfem computes them;
     * - `*CONTROL_DISCRETE_ELEMENT` is the linear LS-DYNA law with every field of both cards
     *   (force sign: demfem's default, repulsive only, as the paper does not say); FRICR keeps
     *   its LS-DYNA meaning, eq. (9) M_r = r·FRICR·F_n with each sphere's own radius, which is
     *   demfem's default `Rolling radius = particle` (no conversion);
     * - a part coupled by `*DEFINE_DE_TO_SURFACE_COUPLING` must be one planar rectangular
     *   `*ELEMENT_SHELL` and becomes a fixed rectangle wall with NDAMP = DAMP, FRIC = FRICS,
     *   FRICR = FRICD, and TDAMP, NORMK, SHEARK of the particle card;
     * - gravity is −SF·curve along z for a constant curve (zero without `*LOAD_BODY_Z`);
     * - end time ENDTIM; Δt = TSSFAC × demfem's critical step (0.9 without
     *   `*CONTROL_TIMESTEP`); VTU and diagnostics intervals from the D3PLOT and GLSTAT DT.
     * - the `*ELEMENT_SOLID` of the deck are Structure 1 (named by the heading of its first
     *   part), `Model = deformable`, `Mesh/Kind = file` with the mesh in
     *   KeywordImport::structure_mesh (vertices in `*NODE` id order, material id 0), `Degree =
     *   1`, `Law = linear`, E, PR, RO of the parts' `*MAT_ELASTIC`; the scene's gravity acts on it;
     * - supports: a node's fixed components are the union of its SPC cards'; a boundary face (a
     *   face of one hexahedron) whose four nodes all have fixed components is held in the
     *   components all four share, one boundary id (from 1) per distinct set of components, one
     *   `Supports` item each. A `*BOUNDARY_SPC_SET` card (or the `*BOUNDARY_SPC_NODE` cards of
     *   one set of DOFs together) whose nodes hold no boundary face is refused; nodes of a card
     *   on no face it holds are left free, with a warning that counts them. (With Degree = 1 a
     *   held face fixes exactly its four nodes; with Degree = 2 also the face's inner dofs);
     * - each segment set coupled with MTYPE = 2 gets the next boundary id, listed in `Coupled
     *   boundaries`; its segments must be boundary faces of the hexahedra, in any node order
     *   (the segment's normal is not used: the coupled side is the solid's outside); an inner
     *   face, a triangle, a face that is not one, or a face already held by a support is refused
     *   with its line; all such couplings must have the same FRICS FRICD DAMP, which become the
     *   structure's Coupling as for a rigid wall (NDAMP = DAMP, FRIC = FRICS, FRICR = FRICD,
     *   TDAMP, NORMK, SHEARK of the particle card; no surface material: eq. (5) in its rigid
     *   limit). Every other boundary face has id 0 (free).
     * Throws InputError where the deck describes something demfem cannot run this way (a
     * time-varying body load, a mass that contradicts eq. (2), a coupled surface that is not one
     * rectangle, spheres of rigid material, no end time, solids of several materials or of a
     * rigid one, constraints outside a solid).
     */
    KeywordImport to_scene(const KeywordDeck &deck);
  } // namespace keyword
} // namespace app
