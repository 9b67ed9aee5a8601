// The files of an imported deck: the structure's mesh as Gmsh 2.2 ASCII and the scene beside it.
// See app/keyword_deck.h. (Kept apart from the reader and the conversion, which the fuzzer
// builds without the scene writer and the output code.)
#include <app/keyword_deck.h>
#include <app/output.h>
#include <app/scene_file.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace app
{
  std::string gmsh_text(const StructureMesh &mesh)
  {
    // Gmsh 2.2 ASCII: each element is "id type n_tags physical elementary nodes...", type 5 an
    // 8-node hexahedron and type 3 a 4-node quadrangle, nodes numbered from 1; GridIn takes the
    // physical tag as the material id of a cell and the boundary id of a face.
    std::ostringstream out;
    out.precision(17);
    out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << mesh.vertices.size() << "\n";
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
      out << v + 1 << " " << mesh.vertices[v][0] << " " << mesh.vertices[v][1] << " "
          << mesh.vertices[v][2] << "\n";
    out << "$EndNodes\n$Elements\n" << mesh.faces.size() + mesh.cells.size() << "\n";
    std::size_t id = 0;
    for (std::size_t k = 0; k < mesh.faces.size(); ++k)
      {
        out << ++id << " 3 2 " << mesh.face_boundary_ids[k] << " " << mesh.face_boundary_ids[k];
        for (const std::size_t v : mesh.faces[k])
          out << " " << v + 1;
        out << "\n";
      }
    for (std::size_t k = 0; k < mesh.cells.size(); ++k)
      {
        out << ++id << " 5 2 " << mesh.cell_material_ids[k] << " " << mesh.cell_material_ids[k];
        for (const std::size_t v : mesh.cells[k])
          out << " " << v + 1;
        out << "\n";
      }
    out << "$EndElements\n";
    return out.str();
  }

  std::filesystem::path write_imported_scene(KeywordImport &imported,
                                             const std::filesystem::path &scene_file)
  {
    std::filesystem::path mesh_file;
    if (imported.structure_mesh)
      {
        if (imported.scene.structures.empty())
          throw std::logic_error("write_imported_scene: a structure mesh without its structure");
        const std::string name = scene_file.stem().string() + ".structure.msh";
        mesh_file = scene_file.parent_path() / name;
        imported.scene.structures.front().mesh_file = name; // relative to the scene
        write_file_atomically(mesh_file, gmsh_text(*imported.structure_mesh));
      }
    std::ostringstream text;
    write_scene_file(imported.scene, text);
    write_file_atomically(scene_file, text.str());
    return mesh_file;
  }
} // namespace app
