#include "core/project/document.h"

#include <set>

#include "core/base/error.h"
#include "core/project/demo_meshes.h"

namespace mm {

MeshModel make_mesh_model(LoadedMesh loaded, std::filesystem::path absolute_path) {
  Decomposition d(loaded.mesh, loaded.face_group, loaded.group_names);
  return MeshModel{std::move(loaded), std::move(absolute_path), std::move(d), Placement{}, {}};
}

MeshModel MeshModel::load(const std::filesystem::path& path) {
  auto absolute = std::filesystem::absolute(path).lexically_normal();
  return make_mesh_model(load_mesh(absolute), absolute);
}

VertexHandle MeshModel::vertex(int index) const {
  if (index < 0 || index >= static_cast<int>(loaded.vertex_of_file_index.size()))
    throw Error(cat("vertex index ", index, " does not exist: ", loaded.display_name, " has vertices 0 to ",
                    loaded.vertex_of_file_index.size() - 1, " (0-based)"));
  if (loaded.vertex_of_file_index[index] < 0)
    throw Error(cat("vertex ", index, " of ", loaded.display_name,
                    " was removed when the mesh was repaired (unused or welded onto another vertex); pick another vertex"));
  return loaded.mesh->vertex_handle(loaded.vertex_of_file_index[index]);
}

std::vector<VertexHandle> MeshModel::vertices(const std::vector<int>& indices) const {
  std::vector<VertexHandle> out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(vertex(i));
  return out;
}

EditReport apply_edit(MeshModel& model, const DecompositionEdit& edit) {
  auto& d = model.decomposition;
  return std::visit(
      [&](const auto& e) -> EditReport {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, CutEdit>) {
          const Placement& p = model.placement;
          if (p.is_identity())
            return d.cut_by_plane(d.require(e.component).id, Plane{e.point, e.normal}, e.seed, e.above, e.below);
          std::optional<Eigen::Vector3d> seed;
          if (e.seed) seed = p.apply(*e.seed);
          return d.cut_by_plane(d.require(e.component).id, Plane{p.apply(e.point), p.apply_direction(e.normal)}, seed,
                                e.above, e.below);
        } else if constexpr (std::is_same_v<T, AssignEdit>) {
          return d.assign_by_loop(d.require(e.component).id, model.vertices(e.vertices), e.inside, e.outside);
        } else if constexpr (std::is_same_v<T, MergeEdit>) {
          return d.merge(d.require(e.first).id, d.require(e.second).id, e.name);
        } else if constexpr (std::is_same_v<T, PassEdit>) {
          return d.pass_triangles(d.require(e.component).id, model.vertices(e.vertices));
        } else if constexpr (std::is_same_v<T, SplitEdit>) {
          return d.split_connected(d.require(e.component).id);
        } else {
          return d.rename(d.require(e.component).id, e.name);
        }
      },
      edit);
}

namespace {

// The points of `mesh` (by vertex index).
std::vector<Eigen::Vector3d> points_of(const TriMesh& mesh) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) out.push_back(to_eigen(mesh.point(v)));
  return out;
}

// Sets the points of `mesh` to `placement` of `file_points`.
void place_points(TriMesh& mesh, const std::vector<Eigen::Vector3d>& file_points, const Placement& placement) {
  const bool identity = placement.is_identity();
  const Eigen::Matrix3d linear = placement.linear();
  for (auto v : mesh.vertices()) {
    const Eigen::Vector3d& p = file_points[v.idx()];
    mesh.set_point(v, to_om(identity ? p : Eigen::Vector3d(linear * p + placement.translation)));
  }
}

}  // namespace

void set_placement(MeshModel& model, const Placement& placement, const std::vector<DecompositionEdit>& edits) {
  // A new mesh: whoever holds the old one (a view's upload, a job on the worker) keeps it unchanged.
  std::vector<Eigen::Vector3d> file_points =
      model.file_points.empty() ? points_of(*model.loaded.mesh) : model.file_points;  // empty: as in the file
  auto mesh = std::make_shared<TriMesh>(*model.loaded.mesh);
  place_points(*mesh, file_points, placement);
  MeshModel placed{model.loaded, model.absolute_path,
                   Decomposition(mesh, model.loaded.face_group, model.loaded.group_names), placement, {}};
  placed.loaded.mesh = mesh;
  for (size_t i = 0; i < edits.size(); ++i) {
    try {
      apply_edit(placed, edits[i]);
    } catch (const Error& e) {
      throw Error(cat("decomposition edit ", i + 1, " (", describe(edits[i]), ") fails on the placed mesh: ", e.what()));
    }
  }
  placed.file_points = std::move(file_points);
  model = std::move(placed);
}

std::vector<Landmark> vertex_landmarks(const Document& doc) {
  std::vector<Landmark> out;
  for (const auto& f : doc.project().features) {
    if (f.source.type != FeatureType::kVertex || f.target.type != FeatureType::kVertex) continue;
    const auto& s = doc.model(Side::kSource);
    const auto& t = doc.model(Side::kTarget);
    out.push_back({to_eigen(s.loaded.mesh->point(s.vertex(f.source.vertices.at(0)))),
                   to_eigen(t.loaded.mesh->point(t.vertex(f.target.vertices.at(0))))});
  }
  return out;
}

void check_references(const Project& project, const MeshModel& source, const MeshModel& target, const std::string& file) {
  for (size_t i = 0; i < project.constraints.size(); ++i) {
    for (Side side : {Side::kSource, Side::kTarget}) {
      const auto& names = side == Side::kSource ? project.constraints[i].source : project.constraints[i].target;
      const auto& model = side == Side::kSource ? source : target;
      for (size_t k = 0; k < names.size(); ++k)
        if (!model.decomposition.find(names[k]))
          throw Error(cat(file, ": constraints[", i, "].", side_name(side), "[", k, "]: there is no component `", names[k],
                          "` on the ", side_name(side), " mesh after its decomposition edits"));
    }
  }
  for (size_t i = 0; i < project.features.size(); ++i) {
    for (Side side : {Side::kSource, Side::kTarget}) {
      const auto& f = side == Side::kSource ? project.features[i].source : project.features[i].target;
      const auto& model = side == Side::kSource ? source : target;
      for (size_t k = 0; k < f.vertices.size(); ++k) {
        try {
          model.vertex(f.vertices[k]);
        } catch (const Error& e) {
          throw Error(cat(file, ": features[", i, "].", side_name(side), ".vertices[", k, "]: ", e.what()));
        }
      }
    }
  }
}

Document::Document(Project project, MeshModel source, MeshModel target)
    : project_(std::move(project)), source_(std::move(source)), target_(std::move(target)) {}
Document::Document(Document&&) noexcept = default;
Document& Document::operator=(Document&&) noexcept = default;
Document::~Document() = default;

Document Document::from_project(Project project, const std::filesystem::path& base_dir, const std::string& name) {
  const auto base = std::filesystem::absolute(base_dir).lexically_normal();
  auto mesh_path = [&](Side side) {
    std::filesystem::path path(project.mesh(side).mesh);
    return path.is_relative() ? (base / path).lexically_normal() : path;
  };
  // A missing third-party demo mesh (issue 22) is explained, both sides at once.
  if (auto why = missing_demo_meshes_message({mesh_path(Side::kSource), mesh_path(Side::kTarget)}))
    throw Error(cat(name, ": ", *why));
  auto load_side = [&](Side side) {
    const auto& spec = project.mesh(side);
    const std::filesystem::path path = mesh_path(side);
    MeshModel model = [&] {
      try {
        return MeshModel::load(path);
      } catch (const Error& e) {
        throw Error(cat(name, ": ", side_name(side), ".mesh: ", e.what()));
      }
    }();
    if (!spec.placement.is_identity()) {
      // Nothing else holds the mesh yet: placed where it is.
      model.file_points = points_of(*model.loaded.mesh);
      place_points(*model.loaded.mesh, model.file_points, spec.placement);
      model.placement = spec.placement;
      model.decomposition = Decomposition(model.loaded.mesh, model.loaded.face_group, model.loaded.group_names);
    }
    for (size_t i = 0; i < spec.decomposition.size(); ++i) {
      try {
        apply_edit(model, spec.decomposition[i]);
      } catch (const Error& e) {
        throw Error(cat(name, ": ", side_name(side), ".decomposition[", i, "] (", describe(spec.decomposition[i]),
                        "): ", e.what()));
      }
    }
    return model;
  };
  MeshModel source = load_side(Side::kSource);
  MeshModel target = load_side(Side::kTarget);
  check_references(project, source, target, name);
  Document doc(std::move(project), std::move(source), std::move(target));
  doc.base_dir_ = base;
  return doc;
}

Document Document::open(const std::filesystem::path& project_file) {
  Project project = read_project_file(project_file);
  const auto absolute = std::filesystem::absolute(project_file).lexically_normal();
  Document doc = from_project(std::move(project), absolute.parent_path(), project_file.filename().string());
  doc.file_ = absolute;
  return doc;
}

Document Document::from_meshes(const std::filesystem::path& source, const std::filesystem::path& target) {
  MeshModel s = MeshModel::load(source);
  MeshModel t = MeshModel::load(target);
  Project project;
  project.source.mesh = s.absolute_path.string();
  project.target.mesh = t.absolute_path.string();
  Document doc(std::move(project), std::move(s), std::move(t));
  doc.base_dir_ = std::filesystem::current_path();
  doc.saved_state_ = ~uint64_t{0};  // a new project is unsaved work
  return doc;
}

std::string Document::text() const {
  // Mesh paths relative to the project file's folder where possible.
  Project copy = project_;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const auto& absolute = model(side).absolute_path;
    std::error_code ec;
    auto relative = std::filesystem::relative(absolute, base_dir_, ec);
    copy.mesh(side).mesh = (!ec && !relative.empty()) ? relative.generic_string() : absolute.generic_string();
  }
  return project_text(copy);
}

void Document::save() {
  if (file_.empty()) throw Error("this project has not been saved yet; choose a file name (Save As)");
  write_file_atomically(file_, text());
  saved_state_ = state();
}

void Document::save_as(const std::filesystem::path& path) {
  const auto absolute = std::filesystem::absolute(path).lexically_normal();
  const auto old_base = base_dir_;
  base_dir_ = absolute.parent_path();
  try {
    write_file_atomically(absolute, text());
  } catch (...) {
    base_dir_ = old_base;
    throw;
  }
  file_ = absolute;
  for (Side side : {Side::kSource, Side::kTarget}) {
    std::error_code ec;
    auto relative = std::filesystem::relative(model(side).absolute_path, base_dir_, ec);
    project_.mesh(side).mesh = (!ec && !relative.empty()) ? relative.generic_string() : model(side).absolute_path.string();
  }
  saved_state_ = state();
}

const std::vector<std::string>& Document::execute(std::unique_ptr<Command> command) {
  MM_ASSERT(command, "null command");
  command->apply(*this);  // throws, leaving everything unchanged
  done_.push_back(std::move(command));
  done_state_.push_back(++next_state_);
  undone_.clear();
  undone_state_.clear();
  ++revision_;
  return done_.back()->notes();
}

void Document::undo() {
  if (done_.empty()) throw Error("there is nothing to undo");
  auto command = std::move(done_.back());
  done_.pop_back();
  command->revert(*this);
  undone_.push_back(std::move(command));
  undone_state_.push_back(done_state_.back());
  done_state_.pop_back();
  ++revision_;
}

void Document::redo() {
  if (undone_.empty()) throw Error("there is nothing to redo");
  undone_.back()->apply(*this);  // a redo that fails (it should not) leaves the history as it was
  done_.push_back(std::move(undone_.back()));
  undone_.pop_back();
  done_state_.push_back(undone_state_.back());
  undone_state_.pop_back();
  ++revision_;
}

}  // namespace mm
