#pragma once
/// @file
/// A scene's Structure section made real: the finite-element solid (fem_plugin::ExplicitSolid),
/// the mesh wall that stands for its coupled surface, and the options of the staggered scheme
/// that couples them. Private to the app; includes no deal.II header.

#include <app/scene.h>
#include <app/scene_file.h>

#include <coupling/staggered_scheme.h>
#include <dem/walls/mesh_wall.h>
#include <fem_plugin/explicit_solid.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace app
{
  /// One structure of a scene, built.
  struct BuiltStructure
  {
    const StructureSpec *spec = nullptr;
    std::string section; ///< "Structure 1", for messages
    std::unique_ptr<fem_plugin::ExplicitSolid> solid;
    /// The coupled surface as a mesh wall at rest: added to the scene's walls before its time
    /// step is fixed (a rigid structure keeps it as it is; a deformable one hands it to the
    /// scheme, which moves it).
    dem::MeshWall surface;
    /// Card, name, material and structure step Δt_s of the scheme (existing_wall and
    /// size_probe are set by the run).
    coupling::StaggeredOptions options;
    std::vector<unsigned int> support_ids; ///< boundary ids of the supports, for reactions
  };

  /// Builds the solid of `spec` (section `section`), checking what only the mesh can tell — a
  /// boundary id it does not have, a patch that catches no face, a coupled surface with no face,
  /// a mesh file that cannot be read, a structure step above the stable step — and refusing it
  /// with an InputError that names the entry. Needs MPI initialised (fem_plugin::MpiSession).
  BuiltStructure build_structure(const StructureSpec &spec, const std::string &section,
                                 const Scene &scene, const std::filesystem::path &scene_file,
                                 const SourceMap *source);

  /// Selective mass scaling (Mass scaling/Added thickness mass) is for thin structures, and it
  /// slows the structure's highest modes; while they stay well above the stiffest particle
  /// contact, ω_c = 2/Δt_crit of the DEM, the surface answers a contact quasi-statically and the
  /// scaling is invisible to the particles. Returns the warnings, each naming the entry: a
  /// structure thicker along the direction than a tenth of its span across it (the relative
  /// motion the scaling slows is then real dynamics), and a scaled ω_max below 3 ω_c (with the
  /// largest β that keeps it above). None without scaling.
  std::vector<std::string> mass_scaling_warnings(const BuiltStructure &structure,
                                                 double dem_critical_step);

} // namespace app
