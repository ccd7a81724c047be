#include "tests/fuzz/targets.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <streambuf>
#include <string_view>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/project/document.h"
#include "core/project/project.h"
#include "core/project/report.h"

namespace mm::cli {
void clear_emitted_for_tests();  // tests/fuzz/cli_registry.cpp
}

namespace mm::fuzz {
namespace {

std::filesystem::path& assets_dir() {
  static std::filesystem::path dir = std::filesystem::path(MM_SOURCE_DIR) / "assets";
  return dir;
}
std::filesystem::path& scratch_dir() {
  static std::filesystem::path dir = std::filesystem::temp_directory_path() / "metamorph-fuzz";
  return dir;
}

void require(bool condition, const std::string& what) {
  if (!condition) throw Finding(what);
}

// Discards what the code under test writes to std::cerr (warnings), for speed and quiet logs.
class SilenceCerr {
 public:
  SilenceCerr() : old_(std::cerr.rdbuf(&null_)) {}
  ~SilenceCerr() { std::cerr.rdbuf(old_); }

 private:
  struct Null : std::streambuf {
    int overflow(int c) override { return c; }
  } null_;
  std::streambuf* old_;
};

// Everything `metamorph-cli info` does with a mesh, and the invariants of a loaded mesh.
void check_mesh(std::string_view contents, MeshFormat format, const std::string& name) {
  LoadedMesh m;
  try {
    m = load_mesh_from_memory(contents, format, name);
  } catch (const Error&) {
    return;  // refused with a message: fine
  }
  require(m.mesh != nullptr, "a loaded mesh has no mesh");
  const TriMesh& mesh = *m.mesh;
  require(mesh.n_faces() > 0, "a loaded mesh has no faces");
  require(m.face_group.size() == mesh.n_faces(), "face_group does not cover the faces");
  for (int g : m.face_group) require(g >= 0 && g < static_cast<int>(m.group_names.size()), "face group out of range");
  require(static_cast<int>(m.vertex_of_file_index.size()) == m.file_vertex_count, "vertex_of_file_index has the wrong size");
  for (int v : m.vertex_of_file_index) require(v >= -1 && v < static_cast<int>(mesh.n_vertices()), "vertex_of_file_index out of range");
  for (auto v : mesh.vertices()) {
    const int fi = file_index(mesh, v);
    require(fi >= 0 && fi < m.file_vertex_count, "a loaded vertex has no file index");
    require(mesh.is_manifold(v), "a loaded vertex is not manifold");
    require(!mesh.is_isolated(v), "a loaded vertex is isolated");
    const auto& p = mesh.point(v);
    require(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), "a loaded vertex is not finite");
  }
  require(m.topology.pieces == 1, "a loaded mesh is not one piece");
  if (m.topology.closed()) {
    const double d = bounding_box_diagonal(mesh);
    require(signed_volume(mesh) >= -1e-9 * (d * d * d + 1e-300), "a closed loaded mesh faces inward");
  }

  MeshModel model = make_mesh_model(std::move(m), std::filesystem::path("/fuzz") / name);
  (void)mesh_report(model).dump();

  // Written back as OBJ, the mesh loads again to the same mesh.
  const TriMesh& built = model.decomposition.mesh();
  const std::string obj = obj_text(built, model.loaded.group_names, model.loaded.face_group);
  LoadedMesh again;
  try {
    again = load_mesh_from_memory(obj, MeshFormat::kObj, "written.obj");
  } catch (const Error& e) {
    throw Finding(cat("a loaded mesh written as OBJ is refused: ", e.what()));
  }
  require(again.mesh->n_vertices() == built.n_vertices() && again.mesh->n_faces() == built.n_faces(),
          cat("a loaded mesh written as OBJ loads to ", again.mesh->n_vertices(), " vertices and ", again.mesh->n_faces(),
              " faces instead of ", built.n_vertices(), " and ", built.n_faces()));
  require(again.topology.genus == model.loaded.topology.genus, "a loaded mesh written as OBJ changes genus");
}

void run_obj(const std::uint8_t* data, size_t size) {
  check_mesh(std::string_view(reinterpret_cast<const char*>(data), size), MeshFormat::kObj, "fuzz.obj");
}

void run_mesh(const std::uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MeshFormat format = MeshFormat::kOff;
  const char* name = "fuzz.off";
  bool binary = false;
  for (size_t i = 0; i < std::min<size_t>(size, 84) && !binary; ++i) binary = data[i] == 0 || data[i] >= 0x80;
  if (text.substr(0, 3) == "ply") {
    format = MeshFormat::kPly;
    name = "fuzz.ply";
  } else if (text.substr(0, 5) == "solid" || binary) {
    format = MeshFormat::kStl;
    name = "fuzz.stl";
  }
  check_mesh(text, format, name);
}

bool is_demo_mesh(const std::string& path) { return path == "T.obj" || path == "U.obj"; }

void run_project(const std::uint8_t* data, size_t size) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception&) {
    return;  // read_project_file turns parse_error and out_of_range into mm::Error
  }
  Project p;
  try {
    p = project_from_json(j, "fuzz.mmproj");
  } catch (const Error&) {
    return;
  }
  // What save writes reads back to the same project and the same text.
  const std::string text = project_text(p);
  Project back;
  try {
    back = project_from_json(nlohmann::json::parse(text), "fuzz.mmproj");
  } catch (const std::exception& e) {
    throw Finding(cat("an accepted project does not read back after writing: ", e.what(), "\n", text.substr(0, 400)));
  }
  require(back == p, "an accepted project reads back as another project");
  require(project_text(back) == text, "an accepted project writes another text the second time");

  if (!is_demo_mesh(p.source.mesh) || !is_demo_mesh(p.target.mesh)) return;
  std::string opened;
  try {
    opened = Document::from_project(p, assets_dir(), "fuzz.mmproj").text();
  } catch (const Error&) {
    return;  // edits or references refused
  }
  try {
    const std::string again =
        Document::from_project(project_from_json(nlohmann::json::parse(opened), "fuzz.mmproj"), assets_dir(), "fuzz.mmproj").text();
    require(again == opened, "an opened project's text reopens to another text");
  } catch (const Error& e) {
    throw Finding(cat("an opened project's text cannot be reopened: ", e.what()));
  }
}

void run_global(const std::uint8_t* data, size_t size) {
  // The subcommand reads a file: hand it an in-memory one.
  static const int fd = ::memfd_create("graphs.json", MFD_CLOEXEC);
  if (fd < 0) throw std::runtime_error("memfd_create failed");
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
    throw std::runtime_error("cannot write the input");
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  CLI::App app;
  for (auto& [name, add] : cli::registry())
    if (name == "global") add(app);
  const char* argv[] = {"metamorph-cli", "global", path.c_str()};
  cli::clear_emitted_for_tests();
  SilenceCerr quiet;
  try {
    app.parse(3, argv);
  } catch (const Error&) {
    return;
  }
  try {
    const auto printed = nlohmann::json::parse(cli::emitted());
    require(printed.is_object(), "`global` printed JSON that is not an object");
  } catch (const nlohmann::json::parse_error& e) {
    throw Finding(cat("`global` printed something that is not JSON: ", e.what()));
  }
}

void run_commands(const std::uint8_t* data, size_t size) {
  if (size == 0) return;
  static std::map<int, std::unique_ptr<Document>> documents;
  int which = data[0] % 4 == 3 ? 1 : data[0] % 4 == 2 ? 2 : 0;  // T-U twice as often
  // Without the third-party cow-triceratops meshes (not in the repository, issue 22) T-U stands in.
  static const bool cow_present = std::filesystem::exists(assets_dir() / "cow.obj") &&
                                  std::filesystem::exists(assets_dir() / "triceratops.obj");
  if (which == 1 && !cow_present) which = 0;
  auto& doc = documents[which];
  if (!doc)
    doc = std::make_unique<Document>(
        open_script_document(static_cast<ScriptDocument>(which), assets_dir(), scratch_dir() / "splittable"));
  ByteReader in(data + 1, size - 1);
  ScriptOptions options;
  options.max_steps = 32;
  // Reopening the cow and the triceratops replays 25 edits: too slow per input (the property tests
  // of tests/reliability do it).
  options.check_reopen = which != 1;
  try {
    run_script(*doc, in, options);
  } catch (...) {
    doc.reset();  // a broken document must not spoil the next input (the replay test runs many)
    throw;
  }
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"obj", &run_obj}, {"mesh", &run_mesh}, {"project", &run_project}, {"global", &run_global}, {"commands", &run_commands}};
  return all;
}

const Target* find_target(const std::string& name) {
  for (const auto& t : targets())
    if (name == t.name) return &t;
  return nullptr;
}

void set_paths(const std::string& assets, const std::string& scratch) {
  assets_dir() = assets;
  scratch_dir() = scratch;
}

}  // namespace mm::fuzz
