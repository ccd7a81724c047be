// What the flat, one-pass loader (issue 19) must keep from the one it replaced: the topology it
// derives from its own counts equals topology_summary's walk over the mesh, and OBJ writing gives
// the same bytes as formatting every number through a stream with setprecision(17).
#include <gtest/gtest.h>

#include <iomanip>
#include <sstream>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "tests/support.h"

using namespace mm;

namespace {

std::vector<LoadedMesh> meshes() {
  std::vector<LoadedMesh> out;
  out.push_back(load_mesh_from_memory(sphere_obj(9, 13), MeshFormat::kObj, "sphere.obj"));
  out.push_back(load_mesh_from_memory(torus_obj(11, 7), MeshFormat::kObj, "torus.obj"));
  out.push_back(load_mesh_from_memory(u_shape_obj(), MeshFormat::kObj, "u.obj"));
  for (const char* name : {"concave_prism.obj", "degenerate_and_duplicate_faces.obj", "duplicate_vertex.obj",
                           "flipped_face.obj", "inward.obj", "open_disk.obj", "pinched_strip.obj", "tetra.off", "tetra.ply",
                           "tetra.stl"})
    out.push_back(load_mesh(test::data(std::string("meshes/") + name)));
  return out;
}

// The writer before issue 19, kept here as the reference.
std::string stream_obj_text(const TriMesh& mesh, const std::vector<std::string>& group_names, const std::vector<int>& face_group,
                            const std::string& header_comment) {
  std::ostringstream out;
  out << std::setprecision(17);
  std::istringstream lines(header_comment);
  std::string line;
  while (std::getline(lines, line)) out << "# " << line << "\n";
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  std::vector<std::vector<int>> by_group(group_names.size() + 1);
  for (auto f : mesh.faces()) {
    const int g = f.idx() < static_cast<int>(face_group.size()) ? face_group[f.idx()] : -1;
    by_group[g >= 0 && g < static_cast<int>(group_names.size()) ? g : group_names.size()].push_back(f.idx());
  }
  for (size_t g = 0; g < by_group.size(); ++g) {
    if (by_group[g].empty()) continue;
    out << "g " << (g < group_names.size() ? group_names[g] : std::string("ungrouped")) << "\n";
    for (int fi : by_group[g]) {
      out << "f";
      for (auto v : mesh.fv_range(mesh.face_handle(fi))) out << " " << v.idx() + 1;
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace

TEST(LoadFlat, TopologyEqualsTheWalkOverTheMesh) {
  for (const auto& m : meshes()) {
    const auto walked = topology_summary(*m.mesh);
    EXPECT_EQ(m.topology.vertices, walked.vertices) << m.display_name;
    EXPECT_EQ(m.topology.edges, walked.edges) << m.display_name;
    EXPECT_EQ(m.topology.faces, walked.faces) << m.display_name;
    EXPECT_EQ(m.topology.boundary_loops, walked.boundary_loops) << m.display_name;
    EXPECT_EQ(m.topology.pieces, walked.pieces) << m.display_name;
    EXPECT_EQ(m.topology.euler_characteristic, walked.euler_characteristic) << m.display_name;
    EXPECT_EQ(m.topology.genus, walked.genus) << m.display_name;
  }
}

TEST(LoadFlat, ObjTextEqualsTheStreamFormatting) {
  for (auto& m : meshes()) {
    // Awkward numbers: negative zero, tiny, huge, and values that need all 17 digits.
    TriMesh mesh = *m.mesh;
    int k = 0;
    for (auto v : mesh.vertices()) {
      const double odd[] = {-0.0, 1e-300, -3.0e300, 0.1, 1.0 / 3.0, 123456789.125, -2.5e-7};
      auto p = mesh.point(v);
      p[k % 3] = odd[k % 7];
      mesh.set_point(v, p);
      ++k;
    }
    std::vector<int> groups = m.face_group;
    if (!groups.empty()) groups.back() = -1;  // one face "ungrouped"
    const std::string header = "first line\n\nthird line";
    EXPECT_EQ(obj_text(mesh, m.group_names, groups, header), stream_obj_text(mesh, m.group_names, groups, header))
        << m.display_name;
    EXPECT_EQ(obj_text(mesh, m.group_names, m.face_group), stream_obj_text(mesh, m.group_names, m.face_group, ""))
        << m.display_name;
  }
}
