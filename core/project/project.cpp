#include "core/project/project.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>

#include "core/base/error.h"
#include "core/project/json_reader.h"

namespace mm {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json feature_to_json(const FeatureSpec& f) { return {{"type", feature_type_name(f.type)}, {"vertices", f.vertices}}; }

FeatureSpec feature_from_json(const JsonReader& r) {
  r.keys({"type", "vertices"});
  FeatureSpec f;
  const std::string type = r.at("type").string();
  if (type == "vertex") {
    f.type = FeatureType::kVertex;
  } else if (type == "line") {
    f.type = FeatureType::kLine;
  } else if (type == "loop") {
    f.type = FeatureType::kLoop;
  } else {
    r.at("type").fail(cat("unknown feature type `", type, "`; use \"vertex\", \"line\" or \"loop\""));
  }
  f.vertices = r.at("vertices").int_list();
  if (auto problem = feature_shape_problem(f)) r.at("vertices").fail(*problem);
  for (size_t i = 0; i < f.vertices.size(); ++i)
    if (f.vertices[i] < 0) r.at("vertices").index(i).fail("vertex indices are 0-based and not negative");
  return f;
}

DecompositionEdit edit_from_json(const JsonReader& r) {
  const std::string op = r.at("op").string();
  auto name = [&](const char* key) {
    std::string s = r.at(key).string();
    if (s.empty()) r.at(key).fail("a component name must not be empty");
    return s;
  };
  if (op == "cut") {
    r.keys({"op", "component", "point", "normal", "seed", "above", "below"});
    const auto seed = r.optional("seed");
    CutEdit e{name("component"), r.at("point").vector3(), r.at("normal").vector3(),
              seed ? std::optional<Eigen::Vector3d>(seed->vector3()) : std::nullopt, name("above"), name("below")};
    if (e.normal.norm() == 0) r.at("normal").fail("the normal of a cutting plane must not be zero");
    return e;
  }
  if (op == "assign") {
    r.keys({"op", "component", "vertices", "inside", "outside"});
    return AssignEdit{name("component"), r.at("vertices").int_list(), name("inside"), name("outside")};
  }
  if (op == "merge") {
    r.keys({"op", "components", "name"});
    auto names = r.at("components").string_list();
    if (names.size() != 2) r.at("components").fail("a merge names exactly two components");
    return MergeEdit{names[0], names[1], name("name")};
  }
  if (op == "pass") {
    r.keys({"op", "component", "vertices"});
    return PassEdit{name("component"), r.at("vertices").int_list()};
  }
  if (op == "split") {
    r.keys({"op", "component"});
    return SplitEdit{name("component")};
  }
  if (op == "rename") {
    r.keys({"op", "component", "name"});
    return RenameEdit{name("component"), name("name")};
  }
  r.at("op").fail(cat("unknown decomposition edit `", op, "`; use cut, assign, merge, pass, split or rename"));
}

// A section kept verbatim. nlohmann::json copies, compares and writes recursively, so a value nested
// a hundred thousand levels deep would overflow the stack: refuse nesting beyond kMaxVerbatimDepth
// (docs/limits.md), checked without recursion.
constexpr int kMaxVerbatimDepth = 64;
json verbatim(const JsonReader& r) {
  std::vector<std::pair<const json*, int>> stack{{&r.value(), 1}};
  while (!stack.empty()) {
    const auto [value, depth] = stack.back();
    stack.pop_back();
    if (!value->is_structured()) continue;
    if (depth > kMaxVerbatimDepth)
      r.fail(cat("nested deeper than ", kMaxVerbatimDepth, " levels of arrays and objects; Metamorph reads sections nested up to ",
                 kMaxVerbatimDepth, " levels (see docs/limits.md)"));
    for (const auto& child : *value) stack.emplace_back(&child, depth + 1);
  }
  return r.value();
}

MeshSpec mesh_from_json(const JsonReader& r) {
  r.keys({"mesh", "decomposition", "colours", "placement"});
  MeshSpec m;
  m.mesh = r.at("mesh").string();
  if (m.mesh.empty()) r.at("mesh").fail("the mesh path must not be empty");
  if (auto d = r.optional("decomposition")) {
    for (size_t i = 0; i < d->size(); ++i) m.decomposition.push_back(edit_from_json(d->index(i)));
  }
  if (auto c = r.optional("colours")) {
    c->expect_object();
    for (const auto& [key, value] : c->value().items()) {
      auto v = c->at(key.c_str()).vector3();
      if ((v.array() < 0).any() || (v.array() > 1).any()) c->at(key.c_str()).fail("colour channels are in [0, 1]");
      m.colours[key] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    }
  }
  if (auto p = r.optional("placement")) {
    p->keys({"rotation", "scale", "translation"});
    if (auto q = p->optional("rotation")) m.placement.rotation = q->quaternion();
    if (auto sc = p->optional("scale")) m.placement.scale = sc->number();
    if (auto t = p->optional("translation")) m.placement.translation = t->vector3();
    if (auto problem = placement_problem(m.placement)) p->fail(*problem);
  }
  return m;
}

}  // namespace

const char* feature_type_name(FeatureType t) {
  switch (t) {
    case FeatureType::kVertex: return "vertex";
    case FeatureType::kLine: return "line";
    case FeatureType::kLoop: return "loop";
  }
  return "vertex";
}

std::optional<std::string> feature_shape_problem(const FeatureSpec& f) {
  if (f.type == FeatureType::kVertex && f.vertices.size() != 1) return std::string("a feature vertex has exactly one vertex");
  if (f.type == FeatureType::kLine && f.vertices.size() < 2) return std::string("a feature line needs at least 2 vertices");
  if (f.type == FeatureType::kLoop && f.vertices.size() < 3) return std::string("a feature loop needs at least 3 vertices");
  return std::nullopt;
}

nlohmann::json edit_to_json(const DecompositionEdit& edit) {
  return std::visit(
      [](const auto& e) -> json {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, CutEdit>) {
          json j = {{"op", "cut"}, {"component", e.component}, {"point", vec3(e.point)}, {"normal", vec3(e.normal)}};
          if (e.seed) j["seed"] = vec3(*e.seed);
          j["above"] = e.above;
          j["below"] = e.below;
          return j;
        } else if constexpr (std::is_same_v<T, AssignEdit>) {
          return {{"op", "assign"}, {"component", e.component}, {"vertices", e.vertices}, {"inside", e.inside},
                  {"outside", e.outside}};
        } else if constexpr (std::is_same_v<T, MergeEdit>) {
          return {{"op", "merge"}, {"components", {e.first, e.second}}, {"name", e.name}};
        } else if constexpr (std::is_same_v<T, PassEdit>) {
          return {{"op", "pass"}, {"component", e.component}, {"vertices", e.vertices}};
        } else if constexpr (std::is_same_v<T, SplitEdit>) {
          return {{"op", "split"}, {"component", e.component}};
        } else {
          return {{"op", "rename"}, {"component", e.component}, {"name", e.name}};
        }
      },
      edit);
}

std::string describe(const DecompositionEdit& edit) {
  return std::visit(
      [](const auto& e) -> std::string {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, CutEdit>) {
          return cat("cut `", e.component, "` into `", e.above, "` and `", e.below, "`");
        } else if constexpr (std::is_same_v<T, AssignEdit>) {
          return cat("assign `", e.inside, "` inside `", e.component, "`");
        } else if constexpr (std::is_same_v<T, MergeEdit>) {
          return cat("merge `", e.first, "` and `", e.second, "` into `", e.name, "`");
        } else if constexpr (std::is_same_v<T, PassEdit>) {
          return cat("pass triangles from `", e.component, "`");
        } else if constexpr (std::is_same_v<T, SplitEdit>) {
          return cat("split `", e.component, "` into connected parts");
        } else {
          return cat("rename `", e.component, "` to `", e.name, "`");
        }
      },
      edit);
}

nlohmann::json placement_to_json(const Placement& p) {
  const auto& q = p.rotation;
  const auto& t = p.translation;
  return {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"scale", p.scale}, {"translation", {t.x(), t.y(), t.z()}}};
}

nlohmann::json project_to_json(const Project& p) {
  auto mesh = [](const MeshSpec& m) {
    json j = {{"mesh", m.mesh}};
    json edits = json::array();
    for (const auto& e : m.decomposition) edits.push_back(edit_to_json(e));
    j["decomposition"] = edits;
    json colours = json::object();
    for (const auto& [name, c] : m.colours) colours[name] = {c[0], c[1], c[2]};
    j["colours"] = colours;
    if (!m.placement.is_identity()) j["placement"] = placement_to_json(m.placement);
    return j;
  };
  json j = {{"format", "metamorph-project"}, {"version", kProjectVersion}};
  j["source"] = mesh(p.source);
  j["target"] = mesh(p.target);
  json constraints = json::array();
  for (const auto& c : p.constraints) constraints.push_back({{"source", c.source}, {"target", c.target}});
  j["constraints"] = constraints;
  json features = json::array();
  for (const auto& f : p.features)
    features.push_back({{"source", feature_to_json(f.source)}, {"target", feature_to_json(f.target)}});
  j["features"] = features;
  if (!p.layout_links.empty()) {
    json links = json::array();
    for (const auto& l : p.layout_links)
      links.push_back({{"source", l.source}, {"target", l.target}, {"from", l.from}, {"to", l.to},
                       {"source_via", l.source_via}, {"target_via", l.target_via}});
    j["layout_links"] = links;
  }
  if (p.maps != Project{}.maps) j["maps"] = p.maps;
  if (p.meta_mesh != Project::MetaMeshSpec{})
    j["meta_mesh"] = {{"mesh", p.meta_mesh.mesh}, {"vertices", p.meta_mesh.vertices}, {"tolerance", p.meta_mesh.tolerance}};
  if (!p.skeleton.is_null()) j["skeleton"] = p.skeleton;
  if (!p.keyframes.is_null()) j["keyframes"] = p.keyframes;
  if (!p.interpolation.is_null()) j["interpolation"] = p.interpolation;
  return j;
}

std::optional<std::string> maps_problem(const std::string& maps) {
  if (maps == "harmonic" || maps == "low-distortion") return std::nullopt;
  return cat("unknown patch maps \"", maps, "\"; use \"low-distortion\" (the default) or \"harmonic\"");
}

namespace {

// The rule of each meta-mesh setting on its own, so that the project reader can name the key at fault.
std::optional<std::string> mesh_kind_problem(const std::string& mesh) {
  if (mesh == "exact" || mesh == "remeshed") return std::nullopt;
  return cat("unknown mesh \"", mesh, "\"; use \"exact\" (the default) or \"remeshed\"");
}
std::optional<std::string> vertex_budget_problem(int vertices) {
  if (vertices >= 0) return std::nullopt;
  return std::string("the vertex budget is positive (0: the larger input's vertex count)");
}
std::optional<std::string> tolerance_problem(double tolerance) {
  if (tolerance > 0 && tolerance < 0.1) return std::nullopt;
  return std::string("the tolerance is a fraction of the bounding-box diagonal between 0 and 0.1, e.g. 0.002");
}

}  // namespace

std::optional<std::string> meta_mesh_problem(const Project::MetaMeshSpec& spec) {
  if (auto problem = mesh_kind_problem(spec.mesh)) return problem;
  if (auto problem = vertex_budget_problem(spec.vertices)) return problem;
  return tolerance_problem(spec.tolerance);
}

std::optional<std::string> placement_problem(const Placement& p) {
  const double n = p.rotation.norm();
  if (!std::isfinite(n) || std::abs(n - 1) > 1e-6)
    return cat("the rotation must be a unit quaternion [w, x, y, z]; this one has length ", n);
  if (!std::isfinite(p.scale) || p.scale < 1e-9 || p.scale > 1e9)
    return cat("the scale must be a number from 1e-9 to 1e9; it is ", p.scale);
  if (!p.translation.allFinite()) return std::string("the translation must be three finite numbers");
  return std::nullopt;
}

Project project_from_json(const nlohmann::json& j, const std::string& file_name) {
  JsonReader r(j, file_name);
  r.expect_object();
  r.keys({"format", "version", "source", "target", "constraints", "features", "layout_links", "maps", "meta_mesh", "skeleton",
          "keyframes", "interpolation"});
  if (r.at("format").string() != "metamorph-project")
    r.at("format").fail("this is not a Metamorph project (expected \"metamorph-project\")");
  const int version = r.at("version").integer();
  if (version < 1 || version > kProjectVersion)
    r.at("version").fail(cat("version ", version, " is not supported; this Metamorph reads project version ",
                             kProjectVersion, " (a newer Metamorph may have written it)"));
  Project p;
  p.source = mesh_from_json(r.at("source"));
  p.target = mesh_from_json(r.at("target"));
  if (auto cs = r.optional("constraints")) {
    for (size_t i = 0; i < cs->size(); ++i) {
      auto c = cs->index(i);
      c.keys({"source", "target"});
      Constraint constraint{c.at("source").string_list(), c.at("target").string_list()};
      for (const char* side : {"source", "target"}) {
        const auto& names = std::string(side) == "source" ? constraint.source : constraint.target;
        if (names.empty()) c.at(side).fail("a constraint pairs non-empty groups of components");
        if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
          c.at(side).fail("a component is listed twice");
      }
      p.constraints.push_back(std::move(constraint));
    }
  }
  if (auto fs = r.optional("features")) {
    for (size_t i = 0; i < fs->size(); ++i) {
      auto f = fs->index(i);
      f.keys({"source", "target"});
      p.features.push_back({feature_from_json(f.at("source")), feature_from_json(f.at("target"))});
    }
  }
  if (auto ls = r.optional("layout_links")) {
    for (size_t i = 0; i < ls->size(); ++i) {
      auto l = ls->index(i);
      l.keys({"source", "target", "from", "to", "source_via", "target_via"});
      LayoutLinkSpec link{l.at("source").string_list(), l.at("target").string_list(), l.at("from").integer(),
                          l.at("to").integer(), {}, {}};
      for (const char* side : {"source", "target"})
        if ((std::string(side) == "source" ? link.source : link.target).empty())
          l.at(side).fail("a layout link names the components of its pair");
      if (auto v = l.optional("source_via")) link.source_via = v->int_list();
      if (auto v = l.optional("target_via")) link.target_via = v->int_list();
      for (const char* key : {"from", "to"})
        if ((std::string(key) == "from" ? link.from : link.to) < 0) l.at(key).fail("vertex indices are 0-based and not negative");
      if (link.from == link.to) l.at("to").fail("a layout link joins two different feature vertices");
      for (const auto* via : {&link.source_via, &link.target_via})
        for (int v : *via)
          if (v < 0) l.at(via == &link.source_via ? "source_via" : "target_via").fail("vertex indices are 0-based and not negative");
      p.layout_links.push_back(std::move(link));
    }
  }
  if (auto m = r.optional("maps")) {
    p.maps = m->string();
    if (auto problem = maps_problem(p.maps)) m->fail(*problem);
  }
  if (auto mm = r.optional("meta_mesh")) {
    mm->expect_object();
    mm->keys({"mesh", "vertices", "tolerance"});
    if (auto k = mm->optional("mesh")) {
      p.meta_mesh.mesh = k->string();
      if (auto problem = mesh_kind_problem(p.meta_mesh.mesh)) k->fail(*problem);
    }
    if (auto k = mm->optional("vertices")) {
      p.meta_mesh.vertices = k->integer();
      if (auto problem = vertex_budget_problem(p.meta_mesh.vertices)) k->fail(*problem);
    }
    if (auto k = mm->optional("tolerance")) {
      p.meta_mesh.tolerance = k->number();
      if (auto problem = tolerance_problem(p.meta_mesh.tolerance)) k->fail(*problem);
    }
  }
  if (auto s = r.optional("skeleton")) p.skeleton = verbatim(*s);
  if (auto k = r.optional("keyframes")) p.keyframes = verbatim(*k);
  if (auto i = r.optional("interpolation")) p.interpolation = verbatim(*i);
  return p;
}

Project read_project_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat(path.string(), ": cannot be opened (does the file exist?)"));
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large for a double
    throw Error(json_error_text(e, path.filename().string()));
  } catch (const std::ios_base::failure&) {
    // libstdc++ throws from the stream buffer when read(2) fails, e.g. on a folder.
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(cat(path.string(), ": is a folder, not a project file"));
    throw Error(cat(path.string(), ": read error (", std::strerror(errno), ")"));
  }
  return project_from_json(j, path.filename().string());
}

std::string project_text(const Project& project) {
  try {
    return project_to_json(project).dump(2) + "\n";
  } catch (const json::type_error& e) {  // a string that is not UTF-8 (JSON cannot hold it)
    throw Error(cat("the project cannot be written as JSON: a name or mesh path is not valid UTF-8 (", e.what(),
                    "); rename the file or component"));
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const std::string temp = (dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(cat(path.string(), ": cannot write here (", std::strerror(errno), "); choose another folder"));
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      throw Error(cat(path.string(), ": write failed (", std::strerror(err), "); the previous file is unchanged"));
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(temp.c_str());
    throw Error(cat(path.string(), ": could not flush to disk; the previous file is unchanged"));
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    throw Error(cat(path.string(), ": could not replace the file (", std::strerror(err), "); the previous file is unchanged"));
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace mm
