#pragma once
/// @file
/// Particle insertion: explicit lists and CSV files, lattices, random non-overlapping fills of a
/// box or a cylinder, and pours from an inlet rectangle during a run; radius distributions.
///
/// This lives in app/, not dem/: it turns a scene description (InsertionSpec, with file names
/// and messages about sections of a scene file) into particle records, which is scene set-up,
/// not contact physics. It depends on dem/ only for the wall geometry it must keep particles
/// clear of, and everything here is plain C++ (no deal.II).
///
/// <h3>Determinism</h3>
/// All randomness comes from Random, a xoshiro256** generator seeded by SplitMix64 from the
/// scene's seed, with its own uniform and normal transforms (the standard library's
/// distributions are implementation-defined), so a seed gives the same particles on every
/// platform and compiler. Its state is four integers, saved in checkpoints.

#include <app/scene.h>

#include <dem/walls/wall_set.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

namespace app
{
  /// A portable, deterministic random source (xoshiro256**).
  class Random
  {
  public:
    explicit Random(const std::uint64_t seed = 1);
    /// Uniform in [0, 1) with 53 random bits.
    double uniform();
    /// Standard normal (Box–Muller; both values of a pair are used).
    double normal();
    /// The complete state, for checkpoints.
    std::array<std::uint64_t, 6> state() const;
    void set_state(const std::array<std::uint64_t, 6> &state);

  private:
    std::uint64_t next();
    std::array<std::uint64_t, 4> s_;
    std::uint64_t spare_bits_ = 0; ///< a cached second normal value (as bits), valid if has_spare_
    bool has_spare_ = false;
  };

  /// Smallest and largest radius a distribution can give (before coarse graining).
  double min_radius(const SizeDistribution &d);
  double max_radius(const SizeDistribution &d);

  /// One radius from the distribution (truncated kinds by rejection).
  double sample_radius(const SizeDistribution &d, Random &random);

  /// Where a message about an insertion points: the scene file, the section, and a line lookup.
  struct InsertionContext
  {
    std::string file;                     ///< scene file, for messages
    std::string section;                  ///< e.g. "Insertion 2"
    std::filesystem::path base_directory; ///< for relative CSV paths
    /// Line of an entry path in the scene file, 0 if unknown.
    std::function<std::size_t(const std::string &)> line_of;
  };

  /**
   * Spheres already placed, in a uniform hash grid, for non-overlap tests during insertion.
   * Cell size is the largest diameter expected, so a test looks at 27 cells.
   */
  class OverlapGrid
  {
  public:
    /// Cells of `cell_size` [m], grown to twice the largest radius added when a sphere exceeds
    /// them; 0: chosen from the first sphere (a CSV list whose radii are not known in advance).
    explicit OverlapGrid(const double cell_size);
    void add(const Vector3 &x, const double r);
    /// Index of a sphere overlapping (x, r) by more than `tolerance` [m], or −1.
    long overlapping(const Vector3 &x, const double r, const double tolerance = 0.0) const;
    /// Overlap depth with sphere `k` as returned by overlapping().
    double overlap_with(const long k, const Vector3 &x, const double r) const;
    std::size_t size() const { return centres_.size(); }

  private:
    std::int64_t key(const long i, const long j, const long k) const;
    double cell_;
    double max_radius_ = 0.0;
    std::vector<Vector3> centres_;
    std::vector<double> radii_;
    std::unordered_multimap<std::int64_t, std::size_t> cells_;
  };

  /// Name of the wall of `walls` (planes, cylinders, meshes in that order) that overlaps the
  /// sphere (x, r) by more than 1e-9·r, or "" when none does.
  std::string overlapping_wall(const dem::WallSet &walls, const Vector3 &x, const double r);

  /**
   * The particles an insertion of kind list, csv, lattice, fill_box or fill_cylinder puts in at
   * t = 0, radii multiplied by `scale` (coarse graining). `placed` holds every particle inserted
   * before (they are added to it); an inserted particle may not overlap any of them nor a wall.
   *
   * Throws InputError: unreadable or malformed CSV (with its line), a non-positive radius, two
   * particles of a list that overlap (both named), a particle overlapping a wall, a lattice whose
   * spacing is below a diameter, and a fill that cannot reach its target (with how far it got).
   */
  std::vector<ParticleRecord> insert_initial(const InsertionSpec &spec, const double scale,
                                             const dem::WallSet &walls, Random &random,
                                             OverlapGrid &placed, const InsertionContext &where);

  /**
   * A pour: particles leaving an inlet rectangle at a rate between its start and stop times.
   *
   * Particles come in batches: batch b, inserted at start + (b + 1) T, is the stream the inlet
   * emitted during
   * [start + b T, start + (b + 1) T): each particle leaves a random inlet point at a uniformly
   * random time in that window and is placed where free flight has taken it since,
   * x = p + v0 τ + g τ²/2, with v = v0 + g τ (a constant flux), not overlapping any particle. The
   * driver asks next_time() before each chunk of steps and hands batch() to the running
   * stepper (dem::Stepper::insert, which keeps the contact history of the particles already
   * there). The default T is the time to fall ten diameters, shortened while the stream would
   * reach a wall.
   */
  class Pour
  {
  public:
    /// Checks the inlet against the walls (every corner and the centre, and where their stream
    /// is one interval later, must be clear of every wall by the largest radius) and fixes the
    /// batch interval. Throws InputError otherwise.
    Pour(const InsertionSpec &spec, const double scale, const double density,
         const dem::WallSet &walls, const Vector3 &gravity, const InsertionContext &where);

    /// Time of the next batch [s], +∞ when the pour has ended.
    double next_time() const;
    /// Makes the batch due at next_time() and advances to the one after. `existing` are the
    /// particles now in the scene (centres and radii); new ones do not overlap them or each other.
    /// Particles that find no free place are carried over to the next batch.
    std::vector<ParticleRecord> batch(const std::vector<Vector3> &existing_centres,
                                      const std::vector<double> &existing_radii, Random &random);
    /// Batch period [s].
    double interval() const { return interval_; }
    /// Particles created so far.
    unsigned long n_inserted() const { return n_inserted_; }
    /// What the rate asked for but found no free place yet (particles, or kg for a mass rate).
    double backlog() const { return backlog_; }
    /// backlog() in particles (for a mass rate, divided by the mass of the smallest particle).
    double backlog_particles() const;

    /// The evolving state, for checkpoints.
    struct State
    {
      std::uint64_t batch_index = 0;
      double backlog = 0.0; ///< particles (or kg for a mass rate) still owed
      std::uint64_t n_inserted = 0;
      double next_radius = 0.0; ///< the radius drawn but not yet placed (mass rate), 0: none
    };
    State state() const;
    void set_state(const State &s);

  private:
    InsertionSpec spec_;
    double scale_, density_;
    Vector3 gravity_;
    double interval_ = 0.0;
    std::uint64_t batch_index_ = 0;
    double backlog_ = 0.0;
    unsigned long n_inserted_ = 0;
    double next_radius_ = 0.0;
  };
} // namespace app
