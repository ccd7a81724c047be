// The open document: the Project (user specifications), the meshes and decompositions those
// specifications produce, and the undo/redo history of commands that edit it.
//
// Every change to the project goes through a Command (apply/revert). A command validates its input
// and throws mm::Error without changing anything; the history then stays as it was.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/align/align.h"
#include "core/decomposition/decomposition.h"
#include "core/mesh/load.h"
#include "core/project/project.h"

namespace mm {

// One side's mesh and its current decomposition.
struct MeshModel {
  LoadedMesh loaded;
  std::filesystem::path absolute_path;
  Decomposition decomposition;
  // Where `loaded.mesh`'s points are placed (MeshSpec::placement), and the points as in the file
  // (by vertex index), kept once the mesh was placed away from them (empty while they are the file's).
  Placement placement;
  std::vector<Eigen::Vector3d> file_points;

  // The vertex with file index `index` (0-based); throws mm::Error naming the valid range.
  VertexHandle vertex(int index) const;
  std::vector<VertexHandle> vertices(const std::vector<int>& indices) const;

  static MeshModel load(const std::filesystem::path& path);
};
MeshModel make_mesh_model(LoadedMesh loaded, std::filesystem::path absolute_path);

// Applies one decomposition edit of the project (names and file indices resolved against `model`;
// a cut's plane and seed, in the file's coordinates, placed by model.placement first).
// Throws mm::Error naming the problem; `model` is unchanged then.
EditReport apply_edit(MeshModel& model, const DecompositionEdit& edit);

// Places the model's points by `placement` (from the file's coordinates) and replays `edits` on the
// initial components, so that the model is what opening the project with that placement gives. The
// placed points go into a new mesh (loaded.mesh is replaced; holders of the old one keep it as it
// was). Throws mm::Error naming the edit that fails; `model` is unchanged then.
void set_placement(MeshModel& model, const Placement& placement, const std::vector<DecompositionEdit>& edits);

class Document;

class Command {
 public:
  virtual ~Command() = default;
  // For the Edit menu ("Undo Cut `body` ...").
  virtual std::string name() const = 0;
  // Applies the change; throws mm::Error leaving `doc` unchanged.
  virtual void apply(Document& doc) = 0;
  // Exactly undoes a successful apply.
  virtual void revert(Document& doc) = 0;
  // What the user should be told after apply (e.g. the constraints a merge removed).
  const std::vector<std::string>& notes() const { return notes_; }

 protected:
  std::vector<std::string> notes_;
};

class Document {
 public:
  // Opens a project file: reads it, loads both meshes (paths relative to the project file), replays
  // the decomposition edits and checks constraints and features against the result. Throws mm::Error
  // naming the file and JSON path of any problem.
  static Document open(const std::filesystem::path& project_file);
  // A new, unsaved project from two meshes.
  static Document from_meshes(const std::filesystem::path& source, const std::filesystem::path& target);
  // A project held in memory; mesh paths are relative to `base_dir`.
  static Document from_project(Project project, const std::filesystem::path& base_dir, const std::string& name);

  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;
  ~Document();

  const Project& project() const { return project_; }
  const MeshModel& model(Side s) const { return s == Side::kSource ? source_ : target_; }
  // The project file, empty for a new, unsaved project.
  const std::filesystem::path& file() const { return file_; }
  // The project file's name ("T-U.mmproj"), "project" for a new one: the name errors begin with.
  std::string name() const { return file_.empty() ? std::string("project") : file_.filename().string(); }
  // Directory mesh paths are relative to.
  const std::filesystem::path& base_dir() const { return base_dir_; }

  // Saves atomically to file() / to `path` (which becomes file(); mesh paths are rewritten relative to
  // it). Throws mm::Error if the file cannot be written; the previous file is then intact.
  void save();
  void save_as(const std::filesystem::path& path);
  // The text save would write.
  std::string text() const;

  // Changes since the last save (or load).
  bool modified() const { return state() != saved_state_; }
  // Increases with every executed, undone or redone command; stages cache on it.
  uint64_t revision() const { return revision_; }

  // Applies `command`; on success it joins the history (and the redo list is cleared). Throws
  // mm::Error (document unchanged) otherwise. Returns the command's notes.
  const std::vector<std::string>& execute(std::unique_ptr<Command> command);
  bool can_undo() const { return !done_.empty(); }
  bool can_redo() const { return !undone_.empty(); }
  std::string undo_name() const { return can_undo() ? done_.back()->name() : std::string(); }
  std::string redo_name() const { return can_redo() ? undone_.back()->name() : std::string(); }
  void undo();
  void redo();
  size_t history_size() const { return done_.size(); }

  // For commands only: the parts they change.
  Project& mutable_project() { return project_; }
  MeshModel& mutable_model(Side s) { return s == Side::kSource ? source_ : target_; }

 private:
  Document(Project project, MeshModel source, MeshModel target);

  Project project_;
  MeshModel source_, target_;
  std::filesystem::path file_, base_dir_;
  std::vector<std::unique_ptr<Command>> done_, undone_;
  // Each executed command gets a new state number; the document's state is that of the last done
  // command (0 with none), so undoing back to the saved state is "unmodified" again.
  uint64_t state() const { return done_state_.empty() ? 0 : done_state_.back(); }
  std::vector<uint64_t> done_state_, undone_state_;
  uint64_t next_state_ = 0, saved_state_ = 0;
  uint64_t revision_ = 0;
};

// The project's feature-vertex pairs as landmarks for the alignment (core/align/align.h), at the
// placed meshes' points; lines and loops are left out.
std::vector<Landmark> vertex_landmarks(const Document& doc);

// Checks that constraints and features of `project` refer to existing components and vertices of
// `source` and `target`; throws mm::Error naming the JSON path of the first problem.
void check_references(const Project& project, const MeshModel& source, const MeshModel& target, const std::string& file);

}  // namespace mm
