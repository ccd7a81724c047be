// Loading meshes: OBJ through tinyobjloader (groups become the initial components), STL through
// OpenMesh IO, OFF and PLY by readers of our own (one initial component), then validation and repair (thesis 3.1.1: the
// framework deals with orientable, manifold, triangulated meshes; anything else is triangulated,
// repaired with a report, or refused with a message that says what, where and how to fix).
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

// One thing validation did to the input, for the user (CLI `repairs`, the editor's status bar).
struct MeshRepair {
  std::string kind;     // stable key: "triangulated", "welded_vertices", "removed_degenerate_faces",
                        // "removed_duplicate_faces", "removed_unused_vertices", "reoriented_faces",
                        // "flipped_inward_mesh", "split_pinched_vertices"
  int count = 0;        // how many elements were affected
  std::string message;  // full sentence naming the elements (1-based file indices / lines)
};

// A mesh that passed validation, with what the loader learnt about it.
struct LoadedMesh {
  std::string path;            // as given to the loader
  std::string display_name;    // file name, used in messages
  std::shared_ptr<TriMesh> mesh;  // never null; has the kFileIndexProperty
  int file_vertex_count = 0;   // vertices in the file (the range of valid file indices)
  // File index -> index of the mesh vertex it became (welded duplicates map to the vertex they were
  // welded onto, a split pinched vertex to its first copy); -1 for vertices no face used.
  std::vector<int> vertex_of_file_index;
  // Initial components (thesis 3.2: OBJ groups; one component for other formats), in file order.
  std::vector<std::string> group_names;
  std::vector<int> face_group;  // per face of `mesh` (by face index), index into group_names
  std::vector<MeshRepair> repairs;
  std::vector<std::string> notes;  // reported without change: open boundaries, genus
  TopologySummary topology;
};

enum class MeshFormat { kObj, kOff, kPly, kStl };

// The format of `path` from its extension (case-insensitive); throws mm::Error naming the supported
// extensions otherwise.
MeshFormat mesh_format_from_path(const std::filesystem::path& path);

// Loads and validates a mesh file. Throws mm::Error (the message starts with the file name) when the
// file cannot be read or the mesh is refused: no faces, non-finite coordinates, an edge with three
// or more faces, a non-orientable surface, several disconnected pieces, out-of-range indices.
LoadedMesh load_mesh(const std::filesystem::path& path);

// The same from file contents already in memory (fuzzing, tests, drag-and-drop). `display_name` is
// used in messages and as the component name of a mesh without groups (its stem).
LoadedMesh load_mesh_from_memory(std::string_view contents, MeshFormat format, const std::string& display_name);

// Writes `mesh` as OBJ: one `g` group per entry of `group_names` holding the faces whose
// `face_group` is that entry (faces with a negative group go into "ungrouped"). Vertices are written
// in vertex-index order, so a loaded mesh written back keeps its file indices where it had no repairs.
void write_obj(const std::filesystem::path& path, const TriMesh& mesh, const std::vector<std::string>& group_names,
               const std::vector<int>& face_group, const std::string& header_comment = {});
// The same with `connectivity`'s faces and other vertex positions (by vertex index; a frame of the
// meta-mesh), without a copy of the mesh.
void write_obj(const std::filesystem::path& path, const TriMesh& connectivity, std::span<const Eigen::Vector3d> positions,
               const std::vector<std::string>& group_names, const std::vector<int>& face_group,
               const std::string& header_comment = {});
std::string obj_text(const TriMesh& mesh, const std::vector<std::string>& group_names, const std::vector<int>& face_group,
                     const std::string& header_comment = {});

}  // namespace mm
