#pragma once
/// @file
/// Mesh walls: a surface of triangles and bilinear quads with moving nodes (a rigid STL drum or
/// hopper, or the surface of a deforming structure), and the sphere–surface contact geometry.
///
/// <h3>Seams: one physical contact counts once</h3>
/// Testing every face on its own double counts wherever a sphere overlaps several faces: twice
/// near an edge, six times over a vertex of six triangles, and — the case that matters for a
/// deforming structure — once per face around a node a particle has pressed into a dimple, where
/// every face has its own closest point in its interior. Taking only the local minima of the
/// distance fixes flat and convex surfaces but not concave ones: there the second face's contact
/// appears with a finite overlap, so the force jumps.
///
/// MeshWall::contacts() therefore uses the Euler-characteristic (inclusion–exclusion) form of the
/// contact. Let δ_σ = r − dist(x, σ) for every face, edge and vertex σ of the surface. For a
/// conforming surface the faces F_i are closed sets, and the part of the surface inside a ball
/// B(x, ρ) has Euler characteristic χ = Σ_S (−1)^{|S|+1} [∩S ∩ B ≠ ∅] over the sets S of faces
/// (nerve theorem; every ∩S is a face, a shared edge, a shared vertex or empty). Grouped by cell:
///   χ = Σ_faces [·] + Σ_edges (1 − k_e) [·] + Σ_vertices (1 − m_v + Σ_{e∋v} (k_e − 1)) [·],
/// with k_e the number of faces on edge e and m_v the number on vertex v: −1 for an interior edge,
/// +1 for an interior vertex, 0 for boundary edges and vertices. The contact is the Euler integral
/// of the penetration, ∫_0^r χ(surface ∩ B(x, r − s)) ds = Σ_σ c_σ δ_σ, and its force
/// Σ_σ c_σ F(δ_σ) n_σ. Terms of different cells at the same point (a face's closest point on its
/// edge and that edge's closest point) cancel, so what remains is one term per critical point of
/// the distance with its Morse sign:
///   - a flat or convex surface: exactly one contact (weight +1), wherever the sphere is, with
///     the analytic plane's overlap and normal (also over an edge or a vertex);
///   - two faces in a concave valley touched on both sides (two separate contact patches): two
///     contacts of weight +1;
///   - a concave valley whose two patches join across the valley line, and a dimple: the face
///     contacts (+1), the valley lines (−1) and the dimple's bottom vertex (+1). The total tends
///     to one contact as the valley flattens, and no term appears or vanishes with a finite
///     overlap: the force is continuous and derives from the potential Σ_σ c_σ U(δ_σ), so a
///     sphere rolling over any seam keeps its energy.
/// The stepper multiplies every force and torque of a contact by MeshContact::weight.
///
/// The mesh must be conforming: faces that touch share their nodes (read_stl() and
/// merge_coincident_nodes() make it so). A seam whose two sides have separate nodes is a
/// boundary on both sides and counts twice.

#include <dem/core/types.h>
#include <dem/walls/walls.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dem
{
  /// A face of a mesh wall: a triangle, or a bilinear quad (nodes in cyclic order, may be
  /// non-planar).
  struct MeshFace
  {
    std::array<std::uint32_t, 4> nodes = {0, 0, 0, 0}; ///< indices into MeshWall::node_position
    unsigned int n_nodes = 3;                          ///< 3 (triangle) or 4 (bilinear quad)
    std::int64_t id = -1; ///< maps back to the owner's own face (the FEM face, the STL facet)
  };

  /**
   * Local coordinates (ξ, η) of a face and its shape functions.
   *
   * - Triangle (nodes 0, 1, 2): x = N_0 x_0 + N_1 x_1 + N_2 x_2 with N = {1 − ξ − η, ξ, η},
   *   ξ, η ≥ 0, ξ + η ≤ 1 (node 0 at (0, 0), node 1 at (1, 0), node 2 at (0, 1)).
   * - Quad (nodes 0..3 in cyclic order): bilinear on the unit square [0, 1]², node 0 at (0, 0),
   *   1 at (1, 0), 2 at (1, 1), 3 at (0, 1):
   *   N = {(1 − ξ)(1 − η), ξ(1 − η), ξη, (1 − ξ)η}.
   */
  struct FacePoint
  {
    double xi = 0.0, eta = 0.0;
    std::array<double, 4> shape = {0.0, 0.0, 0.0, 0.0}; ///< N_i at (ξ, η); sum 1; unused 0
    Vec3 point = Vec3::Zero();    ///< the closest point Σ N_i x_i
    double distance_squared = 0.0; ///< |p − point|²
    bool on_boundary = false;     ///< the point lies on an edge or a vertex of the face
  };

  /// Exact closest point to p on the triangle (a, b, c), its interior, edges and vertices.
  FacePoint closest_point_on_triangle(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c);

  /**
   * Closest point to p on the bilinear patch through x[0..3] (cyclic order).
   *
   * One pass for the faces a sphere meets on a real surface (flat, or warped and distorted by
   * far less than their size): a certificate first bounds the Hessian of f = ½|x(ξ, η) − p|²
   * from below on the whole unit square (σ_min of the Jacobian by Weyl's inequality from the
   * centre's, the warp term r·d by its corner values). When the bound is positive, f is
   * strictly convex on the square, and a single Newton start from the centre, stopped by the
   * certified contraction e' ≤ (L / 2μ) e² once that is below 1e-16, gives the unique minimum;
   * if the iterate leaves the square, the best point of the four straight edges (exact) is the
   * minimum when it satisfies the KKT conditions. For a parallelogram the first step is exact.
   *
   * Otherwise (strongly warped or distorted patches, and the rare cases the certificate does not
   * settle) the general search: the four edges exactly and a projected Newton iteration
   * (Gauss–Newton where the Hessian is not positive definite, backtracking line search) started
   * from the centre and from the best edge point, converged to round-off; the best of these.
   */
  FacePoint closest_point_on_quad(const Vec3 &p, const std::array<Vec3, 4> &x);

  /// One contact of a sphere with a mesh wall (one term of the Euler sum, see the file comment).
  struct MeshContact
  {
    unsigned int face = 0; ///< index into MeshWall::faces (for an edge or vertex: a face on it)
    double xi = 0.0, eta = 0.0; ///< local coordinates of `point` on `face`, see FacePoint
    std::array<double, 4> shape = {0.0, 0.0, 0.0, 0.0}; ///< N_i at `point` (sum 1), unused 0
    Vec3 point = Vec3::Zero();  ///< contact point on the surface [m]
    Vec3 normal = Vec3::UnitZ(); ///< unit, from the surface towards the sphere centre
    double overlap = 0.0;          ///< r − distance(centre, point) [m], > 0
    double effective_radius = 0.0; ///< R* = r: faces are flat
    /// Multiplies every force and torque of the contact: +1 for an ordinary contact; −1 for the
    /// line of a concave valley whose contact patches join across it (and other saddle points
    /// of the distance); other integers only on non-manifold edges.
    int weight = 1;
  };

  /**
   * How MeshWall::contacts() evaluates the Euler sum of the file comment.
   *
   * - `shortcuts`: a static wall answers a sphere over a flat region in one closest point. When
   *   every face within reach is flat and interior — coplanar with its neighbours across all its
   *   edges, none of which is a boundary or non-manifold edge, around vertices whose faces close
   *   to 2π — and all lie in one plane, and the sphere's foot on that plane lies inside exactly
   *   one of them, more than twice the point tolerance from its edges and from every other face,
   *   the sum has exactly one non-zero term, the plane's contact on that face: the vertex and
   *   edge terms cancel the face terms on them (their clusters have Euler weight 0). The result
   *   is the one `full_euler_sum` gives, field for field.
   * - `full_euler_sum`: every face, edge and vertex term, always (the reference the tests compare
   *   the shortcut with).
   */
  enum class ContactSearch
  {
    shortcuts,
    full_euler_sum
  };

  /**
   * A plane standing for a static mesh wall around a point, as certified by
   * MeshWall::certify_flat_region(): the contacts of spheres near that point are those of the
   * plane, located on the faces by a walk from `face`.
   */
  struct FlatRegion
  {
    Vec3 normal = Vec3::UnitZ(); ///< unit normal of the plane (that of its first face)
    double offset = 0.0;         ///< normal·y of the points y of the plane [m]
    std::uint32_t face = 0;      ///< the face holding the foot of the certified point
  };

  /// What MeshWall::contact_on_flat_region() found.
  enum class FlatContact
  {
    none,      ///< the sphere does not touch the surface
    touching,  ///< one contact, the plane's
    unresolved ///< the walk did not end, or the wall moves now: ask contacts()
  };

  /**
   * A wall made of triangles and bilinear quads. Touched from both sides: the normal of every
   * contact points towards the sphere centre.
   *
   * Usage: fill node_position (and node_velocity) and faces; call update_broad_phase(reach)
   * whenever the nodes have moved; then contacts() per particle (thread-safe, const).
   *
   * Motion: with `prescribed_motion` (the default, a rigid wall such as an STL drum), advance()
   * moves all nodes by WallCommon::velocity and angular_velocity about the pivot and sets
   * node_velocity to that rigid velocity; advance(0) initialises node_velocity without moving.
   * Without it, an outside code (the structure the surface belongs to) sets node_position and
   * node_velocity and advance() does nothing.
   */
  struct MeshWall : WallCommon
  {
    std::vector<Vec3> node_position; ///< [m]
    std::vector<Vec3> node_velocity; ///< [m/s]; empty: all nodes at rest
    std::vector<MeshFace> faces;
    bool prescribed_motion = true; ///< advance() moves the nodes rigidly (see the class comment)
    /// Load on every node from the last DEM step [N]: Σ over contacts of N_i(contact point) ×
    /// the force the particles exert on the wall. Sums to `force` up to round-off. Written by
    /// the stepper; read by the coupling.
    std::vector<Vec3> node_load;

    /**
     * Brings the broad phase — a uniform grid over the face bounding boxes, each grown by
     * `reach` plus a skin — up to date with the current node positions. `reach` is the largest
     * sphere radius that will be queried; larger spheres are still answered exactly, only more
     * slowly.
     *
     * Like a Verlet list, the grid stays valid while no node has moved more than the skin since
     * it was built: a call then only measures the largest node displacement since the build,
     * O(n_nodes), and contacts() grows the stored face boxes by it (a refit: a face whose nodes
     * moved by at most d lies within d of its box at the build). Beyond the skin, or when
     * `reach` grows, the grid is rebuilt, O(n_faces). The skin is half the reach for a wall
     * that moves (no prescribed_motion, or a non-zero prescribed velocity) and zero for a static
     * one. The contacts found do not depend on the skin or on when the grid was built: the
     * candidates are a superset of the faces within reach, filtered by the exact distance, in
     * face order.
     *
     * Rebuilds the face adjacency (edges, vertices and their Euler coefficients), after
     * validate(), when the faces have changed since the last call.
     */
    void update_broad_phase(const double reach);

    /**
     * Whether update_broad_phase(reach) has anything to do. False for a wall with
     * prescribed_motion whose nodes advance() has not moved (zero velocity and angular
     * velocity) since the last update with at least this reach, and whose node and face counts
     * are unchanged: a static STL floor then costs nothing per step. Always true for a surface
     * an outside code moves (no prescribed_motion). Code that writes node_position or faces of a
     * prescribed-motion wall between steps calls mark_nodes_moved().
     */
    bool broad_phase_needs_update(const double reach) const;

    /// Declares that node_position or faces were changed outside advance() (see
    /// broad_phase_needs_update()).
    void mark_nodes_moved() { nodes_moved_ = true; }

    /// How many times the broad-phase grid has been built from scratch (a static wall: once).
    std::uint64_t n_broad_phase_builds() const { return n_builds_; }

    /// Largest node speed max_i |node_velocity_i| [m/s] as of the last advance() (prescribed
    /// motion) or update_broad_phase() (a surface an outside code moves); 0 with no node
    /// velocities. The stepper bounds the wall's motion per step by it.
    double max_node_speed() const { return max_node_speed_; }

    /**
     * All contacts of the sphere (x, r) with the surface, seams resolved (see the file comment),
     * in `out` (cleared first), ordered by face. The candidate faces come from the last
     * update_broad_phase(), the geometry from the current node positions: rebuild the broad
     * phase whenever the nodes have moved. Thread-safe (per-thread work space).
     *
     * Closest points of different cells closer than 1e-9 r + 1e-13 |x|_∞ are one point: far
     * above the round-off of the same point reached through two cells (a few ulps of the
     * coordinates), far below anything that changes the force (two distinct critical points
     * that close have overlaps and normals equal to ~1e-9, and merging them keeps the force
     * continuous).
     *
     * `search` chooses between the flat-region shortcut of a static wall and the full sum (see
     * ContactSearch); both give the same contacts.
     */
    void contacts(const Vec3 &x, const double r, std::vector<MeshContact> &out,
                  const ContactSearch search = ContactSearch::shortcuts) const;

    /**
     * Certifies that a static wall is one plane around x: true (with the plane in `out`) when
     * every face whose box lies within `reach` of x is flat and interior (ContactSearch), all
     * lie in one plane (to 1e-12 reach), the foot of x on that plane lies on one of them, and no
     * face of another sheet covers that foot. Then the faces cover the whole disc where the ball
     * of radius `reach` about x meets the plane (no boundary edge is within reach, so the covered
     * part of the disc has no edge inside it), exactly once, and for every sphere (y, r) with
     * |y − x| + r ≤ reach the Euler sum of contacts() has the one term of that plane. False for
     * a wall that moves (no flat regions), far from the wall, or anywhere else. Thread-safe.
     *
     * A neighbour list certifies each particle at its rebuild, with reach r + skin/2 + room,
     * and then calls contact_on_flat_region() each step instead of contacts().
     */
    bool certify_flat_region(const Vec3 &x, const double reach, FlatRegion &out) const;

    /**
     * The contact of the sphere (x, r) with a region certified for a ball that holds the
     * sphere: that of the plane, r − |h| deep at the foot x − h n (h = n·x − offset), with the
     * normal ±n towards x, on the face under the foot (a walk across flat edges from
     * region.face; its shape functions give the nodal loads). It agrees with contacts() to the
     * round-off of the closest point on that face. `unresolved` when the walk does not reach
     * the face in a few dozen steps, or when the wall has no flat regions any more (it moves)
     * (the caller then asks contacts()). Thread-safe, no state.
     */
    FlatContact contact_on_flat_region(const FlatRegion &region, const Vec3 &x, const double r,
                                       MeshContact &out) const;

    /**
     * Whether a face may lie within `distance` of x: false only if none does (the grid and the
     * faces' boxes at the build, grown by the nodes' drift since; no closest point). A neighbour
     * list uses it to skip, until its next rebuild, the particles that cannot reach a static
     * wall. Thread-safe; true before the first update_broad_phase().
     */
    bool may_reach(const Vec3 &x, const double distance) const;

    /**
     * Swept test of a centre against the surface over the last step: the index of a face whose
     * plane the point crossed between x − dt·v (at the start of the step, the face's nodes at
     * node_position − dt·node_velocity) and x (now), at a point inside the face, or −1. The
     * motion of the point and of the nodes is taken as linear over the step; a quad is tested
     * as its two triangles (0, 1, 2) and (0, 2, 3). Only faces within `reach` of x are
     * candidates: reach must bound the displacement of the point relative to the surface over
     * the step. Thread-safe.
     */
    long crossed_face(const Vec3 &x, const Vec3 &v, const double dt, const double reach) const;

    using WallCommon::velocity_at;
    /// Velocity of the surface material at a contact [m/s]: Σ N_i v_i + the tangential part of
    /// surface_velocity (a conveyor belt's surface moving in its own plane).
    Vec3 velocity_at(const MeshContact &c) const;

    /// Moves all nodes rigidly by the prescribed motion over dt and sets node_velocity to the
    /// rigid velocity at the new positions (no-op without `prescribed_motion`).
    void advance(const double dt);

    /// Throws InvalidParameter for a node index out of range, n_nodes not 3 or 4, a degenerate
    /// face (repeated node, zero area, a quad whose nodes are not in cyclic order), non-finite
    /// node positions, or node_velocity neither empty nor one per node.
    void validate() const;

    /// Geometric unit normal of face f at (ξ, η) (right-hand rule in node order).
    Vec3 face_normal(const unsigned int f, const double xi, const double eta) const;

  private:
    /// An edge shared by several faces, seen from its first face.
    struct Edge
    {
      std::uint32_t a, b; ///< node indices, in the order of `face`
      std::uint32_t face; ///< lowest-index face on the edge
      std::uint8_t local; ///< edge a → b is the face's edge `local` (node local → local + 1)
      std::int32_t coefficient; ///< Euler coefficient 1 − k (k faces on the edge)
    };

    void build_topology();
    std::uint64_t topology_checksum() const;
    void face_aabb(const unsigned int f, Vec3 &lo, Vec3 &hi) const;
    /// Candidate faces for a sphere (x, box_reach) from the grid, in ascending order: a cell's
    /// list, or (a sphere larger than the reach) the union of several, built in `out`.
    /// box_reach already includes drift_.
    std::span<const std::uint32_t> candidate_faces(const Vec3 &x, const double box_reach,
                                                   std::vector<std::uint32_t> &out) const;

    // topology (rebuilt when the faces change)
    bool topology_valid_ = false;
    std::uint64_t topology_checksum_ = 0;
    std::size_t topology_n_nodes_ = 0;
    std::vector<Edge> edges_;
    std::vector<std::array<std::uint32_t, 4>> face_edges_; ///< edge index of each local edge
    std::vector<std::int32_t> node_coefficient_;           ///< 1 − m + Σ(k − 1); 0: skip
    std::vector<std::uint32_t> node_face_;                 ///< lowest-index face on the node
    std::vector<std::uint8_t> node_local_;                 ///< local index of the node there
    std::vector<std::uint8_t> face_mask_; ///< bit k: edge k has a coefficient; bit 4 + k: node k

    // broad phase
    bool broad_phase_valid_ = false;
    void build_broad_phase(const double reach);
    double reach_ = 0.0;   ///< reach plus round-off margin, at the last build
    double built_reach_ = 0.0; ///< the `reach` argument of the last build
    double skin_ = 0.0;    ///< face boxes in the grid are grown by reach_ + skin_
    double drift_ = 0.0;   ///< largest node displacement since the last build (<= skin_)
    std::vector<Vec3> x_at_build_; ///< node positions at the last build (moving walls only)
    std::uint64_t n_builds_ = 0;
    bool nodes_moved_ = true; ///< advance() moved nodes, or mark_nodes_moved(), since the update
    double max_node_speed_ = 0.0;
    /// node_velocity holds the rigid velocity of (rigid_velocity_, rigid_omega_, rigid_pivot_)
    bool rigid_velocity_set_ = false;
    Vec3 rigid_velocity_ = Vec3::Zero(), rigid_omega_ = Vec3::Zero(), rigid_pivot_ = Vec3::Zero();
    double cell_size_ = 1.0;
    Vec3 grid_lo_ = Vec3::Zero(), grid_hi_ = Vec3::Zero(); ///< the grown boxes' bounds
    std::array<std::int32_t, 3> n_cells_ = {0, 0, 0};
    std::vector<std::uint32_t> cell_start_; ///< CSR: faces of cell c at [start[c], start[c+1])
    std::vector<std::uint32_t> cell_faces_;
    std::vector<std::array<double, 6>> face_box_; ///< node box of each face at the build (lo, hi)
    std::vector<std::array<std::int32_t, 6>> face_cells_; ///< cell range of each grown box
    std::vector<std::uint32_t> cell_cursor_;               ///< fill position while building

    // flat regions of a static wall (empty for a wall that moves), see ContactSearch
    void build_flat_regions();
    /// The shortcut of ContactSearch::shortcuts over the faces `near` (those within reach):
    /// false if its conditions do not hold, else true with the contact (or none) in `out`.
    bool flat_region_contact(const Vec3 &x, const double r, const double tol,
                             std::span<const std::uint32_t> near,
                             std::vector<MeshContact> &out) const;
    /// Unit normal (right-hand rule in node order) and offset n·x of each planar face.
    std::vector<std::array<double, 4>> face_plane_;
    /// 1: the face is planar, and all its edges and vertices are interior and flat.
    std::vector<std::uint8_t> face_flat_;
    /// The face across each edge from Edge::face (an interior edge), or none (UINT32_MAX); built
    /// with the flat regions.
    std::vector<std::uint32_t> edge_other_face_;
  };

  /// What merge_coincident_nodes() did.
  struct NodeMergeReport
  {
    std::size_t nodes_removed = 0; ///< nodes merged into another one, or used by no face
    std::size_t faces_removed = 0; ///< faces left with a repeated node, hence dropped
  };

  /**
   * Merges nodes closer than `tolerance` (0: bit-identical coordinates) into one, renumbers the
   * faces, drops the faces that collapse (a repeated node) and the nodes no face uses, and
   * renumbers the remaining nodes in their old order (node_velocity follows). Makes a polygon
   * soup (an STL file, separately meshed parts) a conforming surface.
   */
  NodeMergeReport merge_coincident_nodes(MeshWall &wall, const double tolerance);
} // namespace dem
