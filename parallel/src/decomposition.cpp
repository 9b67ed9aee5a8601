#include <parallel/decomposition.h>

#include <dem/core/error.h>

#include <zoltan.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace parallel
{
  namespace
  {
    /// GIDs of Zoltan hold a 64-bit stable id in as many ZOLTAN_ID_TYPE entries as it takes.
    constexpr int gid_entries = static_cast<int>(
        (sizeof(dem::ParticleId) + sizeof(ZOLTAN_ID_TYPE) - 1) / sizeof(ZOLTAN_ID_TYPE));

    /// What the query functions read: this rank's particles for one compute().
    struct Input
    {
      const std::vector<dem::Vec3> *positions;
      const std::vector<dem::ParticleId> *ids;
      const std::vector<double> *weights;
    };

    int n_objects(void *data, int *ierr)
    {
      *ierr = ZOLTAN_OK;
      return static_cast<int>(static_cast<const Input *>(data)->positions->size());
    }

    void object_list(void *data, int n_gid, int n_lid, ZOLTAN_ID_PTR gids, ZOLTAN_ID_PTR lids,
                     int weight_dim, float *weights, int *ierr)
    {
      const Input &in = *static_cast<const Input *>(data);
      for (std::size_t i = 0; i < in.positions->size(); ++i)
        {
          ZOLTAN_ID_TYPE parts[gid_entries] = {};
          const dem::ParticleId id = (*in.ids)[i];
          std::memcpy(parts, &id, sizeof(id));
          for (int k = 0; k < n_gid; ++k)
            gids[i * n_gid + k] = parts[k];
          if (n_lid > 0)
            lids[i * n_lid] = static_cast<ZOLTAN_ID_TYPE>(i);
          if (weight_dim > 0)
            weights[i] = static_cast<float>((*in.weights)[i]);
        }
      *ierr = ZOLTAN_OK;
    }

    int n_geometry(void *, int *ierr)
    {
      *ierr = ZOLTAN_OK;
      return 3;
    }

    void geometry(void *data, int, int n_lid, int n_obj, ZOLTAN_ID_PTR, ZOLTAN_ID_PTR lids,
                  int n_dim, double *x, int *ierr)
    {
      const Input &in = *static_cast<const Input *>(data);
      for (int o = 0; o < n_obj; ++o)
        {
          const std::size_t i = n_lid > 0 ? lids[o * n_lid] : static_cast<std::size_t>(o);
          for (int k = 0; k < n_dim; ++k)
            x[o * n_dim + k] = (*in.positions)[i][k];
        }
      *ierr = ZOLTAN_OK;
    }

    void check(const int ierr, const char *what)
    {
      if (ierr != ZOLTAN_OK && ierr != ZOLTAN_WARN)
        throw std::runtime_error(std::string("parallel::RcbDecomposition: ") + what +
                                 " failed (Zoltan error " + std::to_string(ierr) + ")");
    }

    void set(Zoltan_Struct *zz, const char *name, const std::string &value)
    {
      check(Zoltan_Set_Param(zz, name, value.c_str()), name);
    }

    /// Zoltan's ±DBL_MAX for an unbounded side becomes ±infinity.
    double unbounded(const double v)
    {
      if (v >= DBL_MAX)
        return std::numeric_limits<double>::infinity();
      if (v <= -DBL_MAX)
        return -std::numeric_limits<double>::infinity();
      return v;
    }
  } // namespace

  RcbDecomposition::RcbDecomposition(MPI_Comm comm, const RcbOptions &options) : comm_(comm)
  {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised)
      throw std::runtime_error("parallel::RcbDecomposition: MPI is not initialised");
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    if (!(options.imbalance_tolerance >= 1.0) || !std::isfinite(options.imbalance_tolerance))
      throw dem::InvalidParameter("RcbOptions::imbalance_tolerance", options.imbalance_tolerance,
                                  "1 <= tolerance < infinity");
    boxes_.assign(size_, Box{});
    if (size_ == 1)
      return;
    float version = 0.0f;
    check(Zoltan_Initialize(0, nullptr, &version), "Zoltan_Initialize");
    zz_ = Zoltan_Create(comm_);
    if (zz_ == nullptr)
      throw std::runtime_error("parallel::RcbDecomposition: Zoltan_Create failed");
    set(zz_, "DEBUG_LEVEL", "0"); // first: at level 1 setting LB_METHOD prints a line
    set(zz_, "LB_METHOD", "RCB");
    set(zz_, "NUM_GID_ENTRIES", std::to_string(gid_entries));
    set(zz_, "NUM_LID_ENTRIES", "1");
    set(zz_, "RETURN_LISTS", "NONE"); // migration follows owner(), not Zoltan's lists
    set(zz_, "KEEP_CUTS", "1");       // for Point_Assign, Box_Assign and RCB_Box
    set(zz_, "RCB_REUSE", "0");       // no memory of earlier cuts: same input, same cuts
    set(zz_, "AVERAGE_CUTS", "1");    // a cut midway between the dots either side
    set(zz_, "REMAP", "0");           // part p is rank p
    set(zz_, "RCB_LOCK_DIRECTIONS", "0");
    set(zz_, "REDUCE_DIMENSIONS", "0"); // boxes stay axis-aligned in x, y, z
    set(zz_, "CHECK_GEOM", "1");
    set(zz_, "RCB_OUTPUT_LEVEL", "0");
    set(zz_, "FINAL_OUTPUT", "0");
    char tolerance[64];
    std::snprintf(tolerance, sizeof(tolerance), "%.17g", options.imbalance_tolerance);
    set(zz_, "IMBALANCE_TOL", tolerance);
  }

  RcbDecomposition::~RcbDecomposition()
  {
    // Zoltan_Destroy frees an MPI communicator, which aborts after MPI_Finalize: an object that
    // outlives MPI leaks its Zoltan structure instead
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (zz_ != nullptr && !finalised)
      Zoltan_Destroy(&zz_);
  }

  void RcbDecomposition::compute(const std::vector<dem::Vec3> &positions,
                                 const std::vector<dem::ParticleId> &ids,
                                 const std::vector<double> &weights)
  {
    if (ids.size() != positions.size())
      throw dem::InvalidParameter("RcbDecomposition::compute: ids",
                                  "one id per position is needed (" + std::to_string(ids.size()) +
                                      " ids, " + std::to_string(positions.size()) + " positions)");
    if (!weights.empty() && weights.size() != positions.size())
      throw dem::InvalidParameter("RcbDecomposition::compute: weights",
                                  "none or one per position (" + std::to_string(weights.size()) +
                                      " weights, " + std::to_string(positions.size()) +
                                      " positions)");
    // checked on every rank before any collective call: a rank that throws alone would leave
    // the others waiting in Zoltan
    std::string error;
    for (std::size_t i = 0; i < weights.size() && error.empty(); ++i)
      if (!(weights[i] > 0.0) || !(weights[i] <= FLT_MAX))
        error = dem::InvalidParameter("weight of particle " + std::to_string(ids[i]), weights[i],
                                      "0 < weight <= 3.4e38 (Zoltan's float)")
                    .what();
    for (std::size_t i = 0; i < positions.size() && error.empty(); ++i)
      if (!positions[i].allFinite())
        error = dem::InvalidParameter("position of particle " + std::to_string(ids[i]),
                                      "must be finite to be assigned to a rank")
                    .what();
    // every rank must agree on whether weights are used (OBJ_WEIGHT_DIM is a global parameter)
    int local[2] = {error.empty() ? 0 : 1, weights.empty() ? 0 : 1};
    int global[2] = {0, 0};
    MPI_Allreduce(local, global, 2, MPI_INT, MPI_MAX, comm_);
    const bool weighted = global[1] != 0;
    if (error.empty() && weighted && weights.empty() && !positions.empty())
      error = "RcbDecomposition::compute: another rank passed weights; every rank must pass one "
              "per particle";
    local[0] = error.empty() ? 0 : 1;
    MPI_Allreduce(&local[0], &global[0], 1, MPI_INT, MPI_MAX, comm_);
    if (global[0] != 0)
      throw dem::InvalidParameter("RcbDecomposition::compute",
                                  error.empty() ? "bad input on another rank" : error);
    computed_ = true;
    if (size_ == 1)
      return;

    Input in{&positions, &ids, &weights};
    set(zz_, "OBJ_WEIGHT_DIM", weighted ? "1" : "0");
    check(Zoltan_Set_Num_Obj_Fn(zz_, n_objects, &in), "Zoltan_Set_Num_Obj_Fn");
    check(Zoltan_Set_Obj_List_Fn(zz_, object_list, &in), "Zoltan_Set_Obj_List_Fn");
    check(Zoltan_Set_Num_Geom_Fn(zz_, n_geometry, &in), "Zoltan_Set_Num_Geom_Fn");
    check(Zoltan_Set_Geom_Multi_Fn(zz_, geometry, &in), "Zoltan_Set_Geom_Multi_Fn");

    int changes = 0, n_gid = 0, n_lid = 0, n_import = 0, n_export = 0;
    ZOLTAN_ID_PTR import_gids = nullptr, import_lids = nullptr;
    ZOLTAN_ID_PTR export_gids = nullptr, export_lids = nullptr;
    int *import_procs = nullptr, *import_parts = nullptr;
    int *export_procs = nullptr, *export_parts = nullptr;
    const int ierr = Zoltan_LB_Partition(zz_, &changes, &n_gid, &n_lid, &n_import, &import_gids,
                                         &import_lids, &import_procs, &import_parts, &n_export,
                                         &export_gids, &export_lids, &export_procs, &export_parts);
    Zoltan_LB_Free_Part(&import_gids, &import_lids, &import_procs, &import_parts);
    Zoltan_LB_Free_Part(&export_gids, &export_lids, &export_procs, &export_parts);
    // the query functions point at `in`, which dies here
    Zoltan_Set_Num_Obj_Fn(zz_, nullptr, nullptr);
    Zoltan_Set_Obj_List_Fn(zz_, nullptr, nullptr);
    Zoltan_Set_Num_Geom_Fn(zz_, nullptr, nullptr);
    Zoltan_Set_Geom_Multi_Fn(zz_, nullptr, nullptr);
    check(ierr, "Zoltan_LB_Partition");

    for (int p = 0; p < size_; ++p)
      {
        int n_dim = 0;
        double lo[3], hi[3];
        check(Zoltan_RCB_Box(zz_, p, &n_dim, &lo[0], &lo[1], &lo[2], &hi[0], &hi[1], &hi[2]),
              "Zoltan_RCB_Box");
        for (int k = 0; k < 3; ++k)
          {
            boxes_[p].lo[k] = unbounded(lo[k]);
            boxes_[p].hi[k] = unbounded(hi[k]);
          }
      }
  }

  void RcbDecomposition::require_computed() const
  {
    if (!computed_)
      throw std::logic_error("parallel::RcbDecomposition: compute() has not run");
  }

  int RcbDecomposition::owner(const dem::Vec3 &x) const
  {
    require_computed();
    if (size_ == 1)
      return 0;
    double c[3] = {x[0], x[1], x[2]};
    int proc = -1;
    check(Zoltan_LB_Point_Assign(zz_, c, &proc), "Zoltan_LB_Point_Assign");
    return proc;
  }

  std::vector<int> RcbDecomposition::box_assign(const dem::Vec3 &lo, const dem::Vec3 &hi) const
  {
    std::vector<int> procs(size_), parts(size_);
    int n_procs = 0, n_parts = 0;
    check(Zoltan_LB_Box_PP_Assign(zz_, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], procs.data(),
                                  &n_procs, parts.data(), &n_parts),
          "Zoltan_LB_Box_PP_Assign");
    procs.resize(n_procs);
    std::sort(procs.begin(), procs.end());
    return procs;
  }

  std::vector<int> RcbDecomposition::ranks_near(const dem::Vec3 &x, const double h) const
  {
    require_computed();
    if (!(h >= 0.0) || !std::isfinite(h))
      throw dem::InvalidParameter("ranks_near: distance h", h, "0 <= h < infinity [m]");
    if (size_ == 1)
      return {0};
    // Box_Assign compares with <= and >= at every cut, so the closed cube x ± h gives every box
    // within h (and some corners farther away, removed by the exact distance)
    const dem::Vec3 reach = dem::Vec3::Constant(h);
    std::vector<int> near;
    for (const int p : box_assign(x - reach, x + reach))
      if (within_reach(x, 0.0, boxes_[p], h)) // d(x, box) ≤ h
        near.push_back(p);
    return near;
  }

  std::vector<int> RcbDecomposition::ranks_near(const Box &b, const double h) const
  {
    require_computed();
    if (!(h >= 0.0) || !std::isfinite(h))
      throw dem::InvalidParameter("ranks_near: distance h", h, "0 <= h < infinity [m]");
    if (size_ == 1)
      return {0};
    const dem::Vec3 reach = dem::Vec3::Constant(h);
    return box_assign(b.lo - reach, b.hi + reach);
  }

  double imbalance(MPI_Comm comm, const std::vector<double> &weights)
  {
    double work = 0.0;
    for (const double w : weights)
      work += w;
    int size = 1;
    MPI_Comm_size(comm, &size);
    double max_work = 0.0, total = 0.0;
    MPI_Allreduce(&work, &max_work, 1, MPI_DOUBLE, MPI_MAX, comm);
    MPI_Allreduce(&work, &total, 1, MPI_DOUBLE, MPI_SUM, comm);
    if (!(total > 0.0))
      return 1.0;
    return max_work / (total / size);
  }
} // namespace parallel
