#include "tests/fuzz/command_script.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/mesh/shapes.h"
#include "core/project/commands.h"

namespace mm::fuzz {

void ScriptStats::add(const ScriptStats& other) {
  for (const auto& [k, n] : other.accepted) accepted[k] += n;
  for (const auto& [k, n] : other.refused) refused[k] += n;
  steps += other.steps;
}

DecompositionPrint print_of(const Decomposition& d) {
  DecompositionPrint p;
  for (const auto& c : d.components()) p.components.emplace_back(c.id, c.name);
  p.labels = d.face_labels();
  for (const auto& c : d.connections())
    p.connections.push_back({c.a, c.b, c.halfedges.empty() ? -1 : c.halfedges.front().idx()});
  return p;
}

namespace {

// Decodes one operation's parameters from the bytes, choosing mostly plausible values (names of
// existing components, vertices of the component being edited, planes through it) and sometimes
// invalid ones, so that both accepted and refused commands are common.
class Decoder {
 public:
  Decoder(const Document& doc, ByteReader& in) : doc_(doc), in_(in) {}

  Side side() { return in_.byte() & 1 ? Side::kTarget : Side::kSource; }
  const Decomposition& decomposition(Side s) const { return doc_.model(s).decomposition; }

  // A component name of `s`: existing (most of the time) or not.
  std::string component(Side s) {
    const auto& cs = decomposition(s).components();
    const std::uint8_t b = in_.byte();
    if (b < 232 && !cs.empty()) return cs[b % cs.size()].name;
    static const char* const kOther[] = {"", "no-such-part", " left", "tab\there", "left ", "LEFT", "head"};
    return kOther[b % std::size(kOther)];
  }
  const Component* component_record(Side s, const std::string& name) const { return decomposition(s).find(name); }

  // A name for a new or renamed component: fresh, colliding with an existing one, or invalid.
  std::string new_name(Side s) {
    const std::uint8_t b = in_.byte();
    if (b < 200) return cat("part-", b % 12);
    if (b < 235) return component(s);
    static const std::string kInvalid[] = {"", std::string(65, 'x'), "ctl\x01", " lead", "trail ", "del\x7f", "bad\xff", "sur\xed\xa0\x80"};
    return kInvalid[b % std::size(kInvalid)];
  }

  // A file index of `s` (0-based): usually valid, sometimes out of range.
  int vertex_index(Side s) {
    const int n = doc_.model(s).loaded.file_vertex_count;
    const std::uint16_t r = in_.u16();
    if (r % 32 == 0) return (r & 32) ? -1 - (r >> 8) : n + (r >> 8);
    return n > 0 ? r % n : 0;
  }

  // A vertex of component `id` (a corner of one of its faces), or an invalid handle.
  VertexHandle vertex_of(Side s, ComponentId id) {
    const auto faces = decomposition(s).faces_of(id);
    if (faces.empty()) return VertexHandle();
    const auto f = faces[in_.u16() % faces.size()];
    const int corner = in_.byte() % 3;
    int k = 0;
    for (auto v : decomposition(s).mesh().fv_range(f))
      if (k++ == corner) return v;
    return VertexHandle();
  }
  int file_index_of(Side s, VertexHandle v) const { return v.is_valid() ? file_index(decomposition(s).mesh(), v) : -1; }

  // Picks for assign: vertices of the one-ring of a vertex of the component, counter-clockwise
  // (usually) or clockwise, or plain random vertices.
  std::vector<int> loop_picks(Side s, ComponentId id) {
    std::vector<int> picks;
    const std::uint8_t mode = in_.byte();
    if (mode % 8 == 0) {
      const int n = 2 + in_.byte() % 4;
      for (int i = 0; i < n; ++i) picks.push_back(vertex_index(s));
      return picks;
    }
    const VertexHandle v = vertex_of(s, id);
    if (!v.is_valid()) return picks;
    const auto& mesh = decomposition(s).mesh();
    std::vector<VertexHandle> ring;
    for (auto w : mesh.vv_ccw_range(v)) ring.push_back(w);
    if (ring.empty()) return picks;
    const size_t k = std::min<size_t>(ring.size(), 3 + in_.byte() % 3);
    for (size_t i = 0; i < k; ++i) picks.push_back(file_index_of(s, ring[i * ring.size() / k]));
    if (mode & 1) std::reverse(picks.begin(), picks.end());
    return picks;
  }

  // Picks for pass: two vertices of one boundary loop of the component and one between them inside
  // it, or random vertices.
  std::vector<int> pass_picks(Side s, ComponentId id) {
    std::vector<int> picks;
    const std::uint8_t mode = in_.byte();
    const auto& d = decomposition(s);
    const auto loops = d.boundary_loops(id);
    if (mode % 8 == 0 || loops.empty()) {
      const int n = 1 + in_.byte() % 4;
      for (int i = 0; i < n; ++i) picks.push_back(vertex_index(s));
      return picks;
    }
    const auto& loop = loops[in_.byte() % loops.size()].halfedges;
    const auto& mesh = d.mesh();
    const size_t n = loop.size();
    const size_t i = in_.byte() % n, span = 1 + in_.byte() % std::max<size_t>(1, n / 2);
    const size_t j = (i + span) % n;
    picks.push_back(file_index_of(s, mesh.from_vertex_handle(loop[i])));
    // A vertex inside: the corner opposite a boundary edge between the two picks.
    const auto h = loop[(i + span / 2) % n];
    if (auto f = mesh.face_handle(h); f.is_valid() && (mode & 2)) {
      for (auto w : mesh.fv_range(f))
        if (w != mesh.from_vertex_handle(h) && w != mesh.to_vertex_handle(h)) picks.push_back(file_index_of(s, w));
    }
    picks.push_back(file_index_of(s, mesh.to_vertex_handle(loop[j])));
    if (mode & 1) std::reverse(picks.begin(), picks.end());
    return picks;
  }

  // A cutting plane through the component (its centroid moved along a principal axis), sometimes
  // a random or degenerate one.
  CutEdit cut(Side s) {
    CutEdit e;
    e.component = component(s);
    const Component* c = component_record(s, e.component);
    const std::uint8_t mode = in_.byte();
    if (c && mode % 8 != 0) {
      const ComponentStats st = decomposition(s).stats(c->id);
      const int along = in_.byte() % 3, normal_axis = mode % 3;
      e.point = st.centroid + st.axes.col(along) * st.spread[along] * in_.in_range(-1.5, 1.5);
      e.normal = st.axes.col(normal_axis) * ((mode & 8) ? -1.0 : 1.0);
      const int off = (normal_axis + 1) % 3;
      e.seed = e.point + st.axes.col(off) * st.spread[off] * in_.in_range(-1.0, 1.0);
    } else {
      Eigen::Vector3d seed;
      for (int k = 0; k < 3; ++k) {
        e.point[k] = in_.in_range(-4, 4);
        e.normal[k] = in_.in_range(-1, 1);
        seed[k] = in_.in_range(-4, 4);
      }
      // Mode 4: no seed, every crossing of the plane is cut.
      e.seed = mode == 4 ? std::optional<Eigen::Vector3d>() : std::optional<Eigen::Vector3d>(seed);
      if (mode == 0) e.normal.setZero();
      if (mode == 8) e.point.x() = std::numeric_limits<double>::quiet_NaN();
    }
    e.above = new_name(s);
    e.below = (in_.byte() % 4 == 0) ? e.component : new_name(s);
    return e;
  }

  MergeEdit merge(Side s) {
    const auto& connections = decomposition(s).connections();
    MergeEdit e;
    const std::uint8_t mode = in_.byte();
    if (!connections.empty() && mode % 4 != 0) {
      const auto& c = connections[in_.byte() % connections.size()];
      e.first = decomposition(s).find(c.a)->name;
      e.second = decomposition(s).find(c.b)->name;
      if (mode & 4) std::swap(e.first, e.second);
    } else {
      e.first = component(s);
      e.second = component(s);
    }
    const std::uint8_t n = in_.byte() % 4;
    e.name = n == 0 ? e.first : n == 1 ? e.second : new_name(s);
    return e;
  }

  std::vector<std::string> group(Side s) {
    std::vector<std::string> names;
    const std::uint8_t b = in_.byte();
    if (b == 255) return names;  // empty: refused
    const int n = 1 + b % 3;
    for (int i = 0; i < n; ++i) {
      std::string name = component(s);
      // Duplicates are refused; keep them rare.
      if (std::find(names.begin(), names.end(), name) != names.end() && (b & 0x80) == 0) continue;
      names.push_back(std::move(name));
    }
    return names;
  }

  std::optional<Colour> colour() {
    const std::uint8_t mode = in_.byte() % 8;
    if (mode == 0) return std::nullopt;
    if (mode == 1) return Colour{1.5f, 0.f, 0.f};
    if (mode == 2) return Colour{std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f};
    return Colour{in_.byte() / 255.f, in_.byte() / 255.f, in_.byte() / 255.f};
  }

  FeatureSpec feature(Side s) {
    FeatureSpec f;
    const std::uint8_t b = in_.byte();
    f.type = static_cast<FeatureType>(b % 3);
    size_t n = f.type == FeatureType::kVertex ? 1 : f.type == FeatureType::kLine ? 2 + b / 3 % 3 : 3 + b / 3 % 3;
    if (b >= 240) n = (b - 240) % 3;  // a wrong count for the type: must be refused
    for (size_t i = 0; i < n; ++i) f.vertices.push_back(vertex_index(s));
    return f;
  }

  size_t index(size_t size) { return in_.byte() % (size + 2); }

  // A placement (issue 18): usually a turn, scale and move; sometimes the identity, or one the
  // project's rules refuse (a zero scale, a quaternion that is not unit).
  Placement placement() {
    const std::uint8_t mode = in_.byte() % 8;
    Placement p;
    if (mode == 2) return p;
    Eigen::Quaterniond q(in_.in_range(-1, 1), in_.in_range(-1, 1), in_.in_range(-1, 1), in_.in_range(-1, 1));
    if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
    p.rotation = mode == 1 ? Eigen::Quaterniond(0.5, 0, 0, 0) : q.normalized();
    p.scale = mode == 0 ? 0.0 : std::exp(in_.in_range(-1.5, 1.5));
    p.translation = {in_.in_range(-4, 4), in_.in_range(-4, 4), in_.in_range(-4, 4)};
    return p;
  }

  // A point near component `name` of `s` (its centroid moved along its axes), or anywhere.
  Eigen::Vector3d point_near(Side s, const std::string& name) {
    const Component* c = component_record(s, name);
    if (!c || in_.byte() % 8 == 0) return {in_.in_range(-4, 4), in_.in_range(-4, 4), in_.in_range(-4, 4)};
    const ComponentStats st = decomposition(s).stats(c->id);
    Eigen::Vector3d p = st.centroid;
    for (int k = 0; k < 3; ++k) p += st.axes.col(k) * st.spread[k] * in_.in_range(-2, 2);
    return p;
  }

  BoneEdit bone_edit(Side s, const std::string& component) {
    const std::uint8_t mode = in_.byte();
    const size_t index = in_.byte() % 5;
    switch (mode % 5) {
      case 0: return MoveSkeletalVertex{index, point_near(s, component)};
      case 1: return InsertSkeletalVertex{index, point_near(s, component)};
      case 2: return DeleteSkeletalVertex{index};
      case 3: return ReverseBone{};
      default: {
        SetBone b;
        const int n = in_.byte() % 4;  // 0 or 1 point: refused
        for (int i = 0; i < n; ++i) b.points.push_back(point_near(s, component));
        if (mode == 255 && !b.points.empty()) b.points[0].x() = std::numeric_limits<double>::infinity();
        return b;
      }
    }
  }

  // A meta-bone: a pair of component groups (usually one component each side), sorted.
  BoneRef bone_ref() {
    BoneRef r;
    const std::uint8_t mode = in_.byte();
    r.source.push_back(component(Side::kSource));
    if (mode % 8 != 0) r.target.push_back(component(Side::kTarget));  // else: a null component
    if (mode % 16 == 1) r.source.push_back(component(Side::kSource));
    std::sort(r.source.begin(), r.source.end());
    std::sort(r.target.begin(), r.target.end());
    return r;
  }

  // A frame: inside (0, 1) most of the time, or exactly an existing one.
  double frame(const std::vector<double>& existing) {
    const std::uint8_t b = in_.byte();
    if (!existing.empty() && b % 4 == 0) return existing[in_.byte() % existing.size()];
    if (b == 1) return 0.0;
    if (b == 2) return 1.0;
    if (b == 3) return std::numeric_limits<double>::quiet_NaN();
    return (1 + in_.byte() % 254) / 255.0;
  }

  Eigen::Quaterniond rotation() {
    Eigen::Quaterniond q(in_.in_range(-1, 1), in_.in_range(-1, 1), in_.in_range(-1, 1), in_.in_range(-1, 1));
    if (q.norm() > 1e-3 && in_.byte() % 8 != 0) q.normalize();  // else: not a unit quaternion
    return q;
  }

  BoneKeyframe bone_keyframe(const std::vector<double>& frames) {
    BoneKeyframe k;
    k.frame = frame(frames);
    k.bone = bone_ref();
    const std::uint8_t parts = in_.byte();
    if (parts & 1) k.translation = Eigen::Vector3d(in_.in_range(-1, 1), in_.in_range(-1, 1), in_.in_range(-1, 1));
    if (parts & 2) k.rotation = rotation();
    if (parts & 4) {
      std::vector<SegmentKey> segments(in_.byte() % 3);
      for (auto& seg : segments) seg = {rotation(), in_.in_range(-0.5, 2)};
      k.segments = std::move(segments);
    }
    return k;
  }

  TimeWarp time_warp() {
    TimeWarp w;
    const std::uint8_t mode = in_.byte();
    if (mode % 4 == 0) {
      const int n = 2 + in_.byte() % 3;
      for (int i = 0; i < n; ++i) w.curve.emplace_back(static_cast<double>(i) / (n - 1), in_.in_range(0, 1));
      if (mode & 4) w.curve.back().y() = 1, w.curve.front().y() = 0;
    } else {
      w.ease_in = in_.in_range(-0.2, 1.2);
      w.ease_out = in_.in_range(-0.2, 1.2);
    }
    return w;
  }

  InterpolationSettings settings() {
    InterpolationSettings st;
    const std::uint8_t a = in_.byte(), b = in_.byte();
    st.method = a & 1 ? InterpolationMethod::kLinear : b & 64 ? InterpolationMethod::kGradient : InterpolationMethod::kSkeleton;
    st.binding = a & 2 ? BindingKind::kSingle : b & 32 ? BindingKind::kSmooth : BindingKind::kDouble;
    st.blend = static_cast<BlendMode>((a >> 2) % 3);
    st.blend_hops = static_cast<int>(b % 8) - 1;
    st.blend_distance = in_.in_range(-0.1, 1.5);
    st.translation = a & 32 ? CurveKind::kSpline : CurveKind::kLinear;
    st.rotation = a & 64 ? CurveKind::kSpline : CurveKind::kLinear;
    st.fit_twist = a & 128;
    if (b & 8) st.time_warp = time_warp();
    if (b & 16) st.component_time_warps.push_back({bone_ref(), time_warp()});
    return st;
  }

 private:
  const Document& doc_;
  ByteReader& in_;
};

std::string short_text(std::string s) {
  if (s.size() > 160) s = s.substr(0, 160) + "...";
  return s;
}

}  // namespace

ScriptStats run_script(Document& doc, ByteReader& in, const ScriptOptions& options) {
  ScriptStats stats;
  if (doc.history_size() != 0) throw Finding("run_script needs a document with an empty undo history");
  const std::string start = doc.text();
  const bool modified_at_start = doc.modified();
  const DecompositionPrint start_prints[2] = {print_of(doc.model(Side::kSource).decomposition),
                                              print_of(doc.model(Side::kTarget).decomposition)};
  // The model of the history: texts of the done states (done.front() is the start, done.back() the
  // current text) and of the undone ones (most recently undone last).
  std::vector<std::string> done{start}, undone;
  std::vector<std::string> log;
  auto fail = [&](const std::string& what) {
    std::string message = what + "\nlast operations:";
    for (size_t i = log.size() > 12 ? log.size() - 12 : 0; i < log.size(); ++i) message += "\n  " + log[i];
    throw Finding(message);
  };
  auto expect_text = [&](const std::string& expected, const std::string& when) {
    const std::string actual = doc.text();
    if (actual != expected) fail(cat(when, ": the project text differs from the model's\nexpected:\n", short_text(expected),
                                     "\nactual:\n", short_text(actual)));
  };
  auto check_parses = [&](const std::string& text, const std::string& when) {
    try {
      project_from_json(nlohmann::json::parse(text), "script.mmproj");
    } catch (const std::exception& e) {
      fail(cat(when, ": the project text does not parse as a project: ", e.what()));
    }
  };

  auto undo = [&](const std::string& when) {
    try {
      doc.undo();
    } catch (const Error& e) {
      fail(cat(when, ": undo refused: ", e.what()));
    }
    undone.push_back(done.back());
    done.pop_back();
    expect_text(done.back(), when + ": after undo");
  };
  auto redo = [&](const std::string& when) {
    try {
      doc.redo();
    } catch (const Error& e) {
      fail(cat(when, ": redo refused: ", e.what()));
    }
    done.push_back(undone.back());
    undone.pop_back();
    expect_text(done.back(), when + ": after redo");
  };
  // Commands left for redo by an earlier script on the same document: not in our model, and never
  // redone (a replay of one input must not depend on the inputs before it).
  bool foreign_redo = doc.can_redo();

  Decoder d(doc, in);
  auto execute = [&](const std::string& kind, std::unique_ptr<Command> command) {
    const std::string name = command->name();
    const std::string before = doc.text();
    const size_t history = doc.history_size();
    const bool could_redo = doc.can_redo();
    try {
      doc.execute(std::move(command));
    } catch (const Error& e) {
      ++stats.refused[kind];
      log.push_back(cat(name, " -> refused: ", short_text(e.what())));
      expect_text(before, cat("refused `", name, "`"));
      if (doc.history_size() != history || doc.can_redo() != could_redo)
        fail(cat("refused `", name, "` changed the history"));
      return;
    }
    ++stats.accepted[kind];
    log.push_back(cat(name, " -> accepted"));
    if (doc.history_size() != history + 1 || doc.can_redo()) fail(cat("accepted `", name, "`: history not updated"));
    done.push_back(doc.text());
    undone.clear();
    foreign_redo = false;
    if (options.check_parse_each_step) check_parses(done.back(), cat("after `", name, "`"));
  };

  for (int step = 0; step < options.max_steps && !in.done(); ++step) {
    ++stats.steps;
    const int op = in.byte() % 30;
    if (op <= 1) {
      if (done.size() > 1) {
        log.push_back("undo");
        undo(cat("step ", step));
        ++stats.accepted["undo"];
      } else {
        if (doc.can_undo()) fail(cat("step ", step, ": the document can undo more than was done"));
        try {
          doc.undo();
          fail(cat("step ", step, ": undo with an empty history was accepted"));
        } catch (const Error&) {
          ++stats.refused["undo"];
        }
        expect_text(done.back(), cat("step ", step, ": refused undo"));
      }
      continue;
    }
    if (op == 2) {
      if (!undone.empty()) {
        log.push_back("redo");
        redo(cat("step ", step));
        ++stats.accepted["redo"];
      } else if (!foreign_redo) {
        if (doc.can_redo()) fail(cat("step ", step, ": the document can redo although nothing was undone"));
        try {
          doc.redo();
          fail(cat("step ", step, ": redo with nothing undone was accepted"));
        } catch (const Error&) {
          ++stats.refused["redo"];
        }
        expect_text(done.back(), cat("step ", step, ": refused redo"));
      }
      continue;
    }
    const Side s = d.side();
    switch (op) {
      case 3:
      case 4: {
        Constraint c{d.group(Side::kSource), d.group(Side::kTarget)};
        execute("add_constraint", std::make_unique<AddConstraintCommand>(std::move(c)));
        break;
      }
      case 5: execute("remove_constraint", std::make_unique<RemoveConstraintCommand>(d.index(doc.project().constraints.size()))); break;
      case 6:
      case 7: {
        std::string name = d.component(s);
        execute("set_colour", std::make_unique<SetColourCommand>(s, std::move(name), d.colour()));
        break;
      }
      case 8:
      case 9: {
        FeaturePairSpec pair;
        pair.source = d.feature(Side::kSource);
        pair.target = d.feature(Side::kTarget);
        if (pair.source.type != pair.target.type && in.byte() % 2) pair.target.type = pair.source.type;
        execute("add_feature_pair", std::make_unique<AddFeaturePairCommand>(std::move(pair)));
        break;
      }
      case 10: execute("remove_feature_pair", std::make_unique<RemoveFeaturePairCommand>(d.index(doc.project().features.size()))); break;
      case 11:
      case 12: execute("cut", std::make_unique<EditDecompositionCommand>(s, d.cut(s))); break;
      case 13: {
        AssignEdit e;
        e.component = d.component(s);
        const Component* c = d.component_record(s, e.component);
        e.vertices = c ? d.loop_picks(s, c->id) : std::vector<int>{d.vertex_index(s), d.vertex_index(s), d.vertex_index(s)};
        e.inside = d.new_name(s);
        e.outside = in.byte() % 4 == 0 ? e.component : d.new_name(s);
        execute("assign", std::make_unique<EditDecompositionCommand>(s, std::move(e)));
        break;
      }
      case 14:
      case 15: execute("merge", std::make_unique<EditDecompositionCommand>(s, d.merge(s))); break;
      case 16: {
        PassEdit e;
        e.component = d.component(s);
        const Component* c = d.component_record(s, e.component);
        e.vertices = c ? d.pass_picks(s, c->id) : std::vector<int>{d.vertex_index(s), d.vertex_index(s)};
        execute("pass", std::make_unique<EditDecompositionCommand>(s, std::move(e)));
        break;
      }
      case 17: execute("split", std::make_unique<EditDecompositionCommand>(s, SplitEdit{d.component(s)})); break;
      case 19: execute("set_placement", std::make_unique<SetPlacementCommand>(s, d.placement())); break;
      case 20: {
        std::string component = d.component(s);
        BoneEdit edit = d.bone_edit(s, component);
        execute("edit_bone", std::make_unique<EditBoneCommand>(s, std::move(component), std::move(edit)));
        break;
      }
      case 21: execute("reset_bone", std::make_unique<ResetBoneCommand>(s, d.component(s))); break;
      case 22: {
        std::optional<BoneRef> anchor;
        if (in.byte() % 3 != 0) anchor = d.bone_ref();
        const TraversalOrder order = in.byte() & 1 ? TraversalOrder::kDepthFirst : TraversalOrder::kBreadthFirst;
        execute("set_traversal", std::make_unique<SetSkeletonTraversalCommand>(std::move(anchor), order));
        break;
      }
      case 23:
      case 24: {
        std::vector<double> frames;
        std::vector<BoneRef> bones;
        try {
          for (const auto& k : keyframe_spec(doc.project()).bones) {
            frames.push_back(k.frame);
            bones.push_back(k.bone);
          }
        } catch (const Error&) {
        }
        if (op == 23) {
          execute("set_bone_keyframe", std::make_unique<SetBoneKeyframeCommand>(d.bone_keyframe(frames)));
        } else {
          const size_t i = d.index(bones.size());
          BoneRef bone = i < bones.size() ? bones[i] : d.bone_ref();
          execute("remove_bone_keyframe", std::make_unique<RemoveBoneKeyframeCommand>(std::move(bone), d.frame(frames)));
        }
        break;
      }
      case 25:
      case 26: {
        std::vector<double> frames;
        std::vector<std::pair<Side, int>> keyed;
        try {
          for (const auto& k : keyframe_spec(doc.project()).vertices) {
            frames.push_back(k.frame);
            keyed.emplace_back(k.side, k.vertex);
          }
        } catch (const Error&) {
        }
        if (op == 25) {
          VertexKeyframe k;
          k.frame = d.frame(frames);
          k.side = s;
          k.vertex = d.vertex_index(s);
          k.position = Eigen::Vector3d(in.in_range(-4, 4), in.in_range(-4, 4), in.in_range(-4, 4));
          execute("set_vertex_keyframe", std::make_unique<SetVertexKeyframeCommand>(k));
        } else {
          const size_t i = d.index(keyed.size());
          const auto [side, vertex] = i < keyed.size() ? keyed[i] : std::pair<Side, int>(s, d.vertex_index(s));
          execute("remove_vertex_keyframe", std::make_unique<RemoveVertexKeyframeCommand>(side, vertex, d.frame(frames)));
        }
        break;
      }
      case 27: execute("set_interpolation", std::make_unique<SetInterpolationSettingsCommand>(d.settings())); break;
      case 28: {
        // A layout link between two source vertices of a pair's components, sometimes through a
        // vertex on each side; usually refused (the ends must be feature vertices of the pair).
        LayoutLinkSpec link{d.group(Side::kSource), d.group(Side::kTarget), d.vertex_index(Side::kSource),
                            d.vertex_index(Side::kSource), {}, {}};
        const std::uint8_t via = in.byte();
        if (via & 1) link.source_via.push_back(d.vertex_index(Side::kSource));
        if (via & 2) link.target_via.push_back(d.vertex_index(Side::kTarget));
        execute("add_layout_link", std::make_unique<AddLayoutLinkCommand>(std::move(link)));
        break;
      }
      case 29:
        execute("remove_layout_link", std::make_unique<RemoveLayoutLinkCommand>(d.index(doc.project().layout_links.size())));
        break;
      default: {
        RenameEdit e;
        e.component = d.component(s);
        e.name = d.new_name(s);
        execute("rename", std::make_unique<EditDecompositionCommand>(s, std::move(e)));
        break;
      }
    }
  }

  // The final state reopens from scratch to the same text (what a save and a later open give).
  const std::string final_text = doc.text();
  if (options.check_reopen) {
    try {
      Document again = Document::from_project(project_from_json(nlohmann::json::parse(final_text), "script.mmproj"),
                                              doc.base_dir(), "script.mmproj");
      if (again.text() != final_text)
        fail(cat("the final project reopened gives another text\nsaved:\n", short_text(final_text), "\nreopened:\n",
                 short_text(again.text())));
    } catch (const Error& e) {
      fail(cat("the final project cannot be reopened: ", e.what()));
    }
  }
  // Undo everything, redo everything, undo everything.
  while (done.size() > 1) undo("undo all");
  expect_text(start, "after undoing everything");
  if (doc.history_size() != 0) fail("undoing everything left commands in the history");
  if (!modified_at_start && doc.modified()) fail("undoing everything left the document marked modified");
  for (Side s : {Side::kSource, Side::kTarget})
    if (print_of(doc.model(s).decomposition) != start_prints[static_cast<int>(s)])
      fail(cat("undoing everything did not restore the ", side_name(s), " decomposition"));
  // Redoing everything reaches the furthest state of the history: the final one, or later when the
  // script ended with undos.
  const std::string furthest = undone.empty() ? start : undone.front();
  while (!undone.empty()) redo("redo all");
  expect_text(furthest, "after redoing everything");
  while (done.size() > 1) undo("undo all again");
  expect_text(start, "after undoing everything again");
  return stats;
}

Document open_script_document(ScriptDocument which, const std::filesystem::path& assets, const std::filesystem::path& scratch) {
  switch (which) {
    case ScriptDocument::kTU: return Document::open(assets / "T-U.mmproj");
    case ScriptDocument::kCowTriceratops: return Document::open(assets / "cow-triceratops.mmproj");
    case ScriptDocument::kSplittableT: break;
  }
  std::filesystem::create_directories(scratch);
  std::string t = t_shape_obj();
  const auto at = t.find("g right");
  MM_ASSERT(at != std::string::npos, "the T has no group `right`");
  t.replace(at, 7, "g left");  // the two arms: one group of two pieces
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream out(scratch / name, std::ios::binary);
    out << text;
    if (!out) throw Error(cat((scratch / name).string(), ": cannot write"));
  };
  write("T-arms.obj", t);
  write("U.obj", u_shape_obj());
  write("T-arms-U.mmproj",
        R"({"format": "metamorph-project", "version": 1, "source": {"mesh": "T-arms.obj"}, "target": {"mesh": "U.obj"}})");
  return Document::open(scratch / "T-arms-U.mmproj");
}

}  // namespace mm::fuzz
