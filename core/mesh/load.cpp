// Readers: OBJ through tinyobjloader, OFF/PLY/STL through OpenMesh IO into a polygon soup; then
// validate_and_build (validate.cpp).
#include "core/mesh/load.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/base/error.h"
#include "core/mesh/polygon_soup.h"

namespace mm {
namespace {

// Upper bound on what a loader accepts (docs/limits.md): beyond this a desktop machine runs out of
// memory long before the morph is useful.
constexpr std::uintmax_t kMaxFileBytes = 1ull << 30;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Per-line facts tinyobjloader does not keep: the file line of every `v` and `f` record, and
// non-finite coordinates (tinyobjloader silently reads "nan" as a number).
struct ObjLines {
  std::vector<int> vertex_line;
  std::vector<int> face_line;
};

ObjLines scan_obj_lines(std::string_view text, const std::string& name) {
  ObjLines lines;
  size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i + 1 >= line.size() || (line[i + 1] != ' ' && line[i + 1] != '\t')) continue;
    if (line[i] == 'v') {
      lines.vertex_line.push_back(number);
      std::string rest(line.substr(i + 1));
      const char* cursor = rest.c_str();
      for (int k = 0; k < 3; ++k) {
        char* after = nullptr;
        const double value = std::strtod(cursor, &after);
        if (after == cursor) {
          throw Error(cat(name, ":", number, ": vertex ", lines.vertex_line.size(), " needs three coordinates, found `",
                          std::string(line), "`; write it as `v x y z`"));
        }
        if (!std::isfinite(value)) {
          throw Error(cat(name, ":", number, ": vertex ", lines.vertex_line.size(), " has a non-finite coordinate (`",
                          std::string(line), "`); replace it with a real position or delete the vertex"));
        }
        cursor = after;
      }
    } else if (line[i] == 'f') {
      lines.face_line.push_back(number);
    }
  }
  return lines;
}

PolygonSoup read_obj(std::string_view text, const std::string& name, const std::string& stem) {
  const ObjLines lines = scan_obj_lines(text, name);
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // ear clipping of our own, see triangulate.cpp
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(std::string(text), std::string(), config)) {
    std::string message = reader.Error();
    while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back()))) message.pop_back();
    throw Error(cat(name, ": not a readable OBJ file: ", message.empty() ? "unknown parse error" : message));
  }
  const auto& attrib = reader.GetAttrib();
  PolygonSoup soup;
  const size_t nv = attrib.vertices.size() / 3;
  soup.positions.resize(nv);
  for (size_t i = 0; i < nv; ++i)
    soup.positions[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};
  if (lines.vertex_line.size() == nv) soup.position_line = lines.vertex_line;

  // Groups: shapes with the same name are one group; unnamed faces form "ungrouped", or, when the
  // file has no groups at all, one group named after the file.
  std::map<std::string, int> group_of;
  bool any_named = false;
  for (const auto& shape : reader.GetShapes()) any_named |= !shape.name.empty() && !shape.mesh.num_face_vertices.empty();
  for (const auto& shape : reader.GetShapes()) {
    if (shape.mesh.num_face_vertices.empty()) continue;
    const std::string group = shape.name.empty() ? (any_named ? std::string("ungrouped") : stem) : shape.name;
    auto [it, inserted] = group_of.emplace(group, static_cast<int>(soup.group_names.size()));
    if (inserted) soup.group_names.push_back(group);
    size_t offset = 0;
    for (auto count : shape.mesh.num_face_vertices) {
      std::vector<int> poly;
      poly.reserve(count);
      for (unsigned k = 0; k < count; ++k) poly.push_back(shape.mesh.indices[offset + k].vertex_index);
      offset += count;
      soup.polygons.push_back(std::move(poly));
      soup.polygon_group.push_back(it->second);
    }
  }
  if (lines.face_line.size() == soup.polygons.size()) soup.polygon_line = lines.face_line;
  return soup;
}

// An OpenMesh importer that records the raw polygons instead of building a mesh, so that
// non-manifold input reaches validation instead of being dropped with a console warning.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  explicit SoupImporter(PolygonSoup& soup) : soup_(soup) {}
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override { return add_vertex(OpenMesh::Vec3d(p)); }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    soup_.positions.emplace_back(p[0], p[1], p[2]);
    return OpenMesh::VertexHandle(static_cast<int>(soup_.positions.size()) - 1);
  }
  OpenMesh::VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  OpenMesh::HalfedgeHandle add_edge(OpenMesh::VertexHandle, OpenMesh::VertexHandle) override { return OpenMesh::HalfedgeHandle(); }
  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    std::vector<int> poly;
    for (auto v : indices) poly.push_back(v.idx());
    soup_.polygons.push_back(std::move(poly));
    soup_.polygon_group.push_back(0);
    return OpenMesh::FaceHandle(static_cast<int>(soup_.polygons.size()) - 1);
  }
  OpenMesh::FaceHandle add_face(OpenMesh::HalfedgeHandle) override { return OpenMesh::FaceHandle(); }
  void set_point(OpenMesh::VertexHandle v, const OpenMesh::Vec3f& p) override {
    if (v.idx() >= 0 && v.idx() < static_cast<int>(soup_.positions.size())) soup_.positions[v.idx()] = {p[0], p[1], p[2]};
  }
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(OpenMesh::FaceHandle, int) override {}
  void set_halfedge(OpenMesh::VertexHandle, OpenMesh::HalfedgeHandle) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(OpenMesh::VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(OpenMesh::HalfedgeHandle, OpenMesh::HalfedgeHandle) override {}
  void set_face(OpenMesh::HalfedgeHandle, OpenMesh::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(OpenMesh::HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  size_t n_vertices() const override { return soup_.positions.size(); }
  size_t n_faces() const override { return soup_.polygons.size(); }
  size_t n_edges() const override { return 0; }

 private:
  PolygonSoup& soup_;
};

PolygonSoup read_with_openmesh(std::string_view contents, const std::string& extension, const std::string& name,
                               const std::string& stem) {
  PolygonSoup soup;
  SoupImporter importer(soup);
  OpenMesh::IO::Options options;
  if (extension == "stl" || extension == "ply") {
    // OpenMesh decides binary vs ASCII for these itself; it needs the binary flag for binary input.
    const bool ascii_stl = extension == "stl" && contents.substr(0, 5) == "solid" &&
                           contents.find("facet") != std::string_view::npos;
    const bool binary_ply = extension == "ply" && contents.find("format binary") != std::string_view::npos;
    if ((extension == "stl" && !ascii_stl) || binary_ply) options += OpenMesh::IO::Options::Binary;
    if (binary_ply && contents.find("binary_big_endian") != std::string_view::npos) options += OpenMesh::IO::Options::MSB;
  }
  std::istringstream stream{std::string(contents)};
  omerr().disable();
  omlog().disable();
  omout().disable();
  bool ok = false;
  try {
    ok = OpenMesh::IO::IOManager().read(stream, extension == "stl" ? "stla" : extension, importer, options);
    if (!ok && extension == "stl") {
      soup = PolygonSoup();
      std::istringstream again{std::string(contents)};
      ok = OpenMesh::IO::IOManager().read(again, "stlb", importer, options);
    }
  } catch (const std::exception& e) {
    ok = false;
  }
  omerr().enable();
  omlog().enable();
  omout().enable();
  if (!ok) throw Error(cat(name, ": not a readable ", lower(extension) == "stl" ? "STL" : extension == "off" ? "OFF" : "PLY",
                           " file (OpenMesh could not parse it); check that the header and the element counts match the data"));
  soup.group_names = {stem};
  return soup;
}

}  // namespace

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") return MeshFormat::kObj;
  if (ext == ".off") return MeshFormat::kOff;
  if (ext == ".ply") return MeshFormat::kPly;
  if (ext == ".stl") return MeshFormat::kStl;
  throw Error(cat(path.string(), ": unknown mesh format `", path.extension().string(),
                  "`; Metamorph reads .obj, .off, .ply and .stl files"));
}

LoadedMesh load_mesh_from_memory(std::string_view contents, MeshFormat format, const std::string& display_name) {
  std::string stem = std::filesystem::path(display_name).stem().string();
  if (stem.empty()) stem = "mesh";
  PolygonSoup soup;
  switch (format) {
    case MeshFormat::kObj: soup = read_obj(contents, display_name, stem); break;
    case MeshFormat::kOff: soup = read_with_openmesh(contents, "off", display_name, stem); break;
    case MeshFormat::kPly: soup = read_with_openmesh(contents, "ply", display_name, stem); break;
    case MeshFormat::kStl: soup = read_with_openmesh(contents, "stl", display_name, stem); break;
  }
  LoadedMesh mesh = validate_and_build(std::move(soup), display_name);
  mesh.path = display_name;
  return mesh;
}

LoadedMesh load_mesh(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  const MeshFormat format = mesh_format_from_path(path);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(cat(path.string(), ": no such file"));
  if (std::filesystem::is_directory(path, ec)) throw Error(cat(path.string(), ": is a folder, not a mesh file"));
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes)
    throw Error(cat(path.string(), ": the file is ", size >> 20, " MiB; Metamorph reads meshes up to ", kMaxFileBytes >> 20,
                    " MiB (see docs/limits.md). Decimate the mesh first"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat(path.string(), ": cannot be opened for reading (check the permissions)"));
  std::string contents((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(cat(path.string(), ": read error"));
  LoadedMesh mesh = load_mesh_from_memory(contents, format, name);
  mesh.path = path.string();
  return mesh;
}

std::string obj_text(const TriMesh& mesh, const std::vector<std::string>& group_names, const std::vector<int>& face_group,
                     const std::string& header_comment) {
  std::ostringstream out;
  out << std::setprecision(17);
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    std::string line;
    while (std::getline(lines, line)) out << "# " << line << "\n";
  }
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

void write_obj(const std::filesystem::path& path, const TriMesh& mesh, const std::vector<std::string>& group_names,
               const std::vector<int>& face_group, const std::string& header_comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(cat(path.string(), ": cannot be opened for writing"));
  out << obj_text(mesh, group_names, face_group, header_comment);
  if (!out) throw Error(cat(path.string(), ": write failed (disk full?)"));
}

}  // namespace mm
