#include "core/skeleton/meta_skeleton.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "core/base/error.h"
#include "core/skeleton/curves.h"

namespace mm {

namespace {

const std::vector<ComponentId>& components_of(const global::ComponentPair& node, Side side) {
  return side == Side::kSource ? node.source : node.target;
}

Eigen::Vector3d connection_centroid(const Decomposition& d, const std::string& id) {
  size_t index = 0;
  try {
    index = std::stoul(id);
  } catch (const std::exception&) {
    MM_ASSERT(false, "connection id `", id, "` is not a connection index");
  }
  MM_ASSERT(index < d.connections().size(), "connection ", index, " of ", d.connections().size());
  const auto& c = d.connections()[index];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (auto h : c.halfedges) sum += to_eigen(d.mesh().point(d.mesh().from_vertex_handle(h)));
  return sum / static_cast<double>(std::max<size_t>(1, c.halfedges.size()));
}

// The unit direction of the bone at relative length `ratio` (that of the segment holding it, or the
// nearest segment with length); zero for a bone without length.
Eigen::Vector3d direction_at(const Bone& bone, double ratio) {
  const auto r = bone.ratios();
  size_t seg = 0;
  while (seg + 1 < bone.segments() && r[seg + 1] < ratio) ++seg;
  for (size_t k = 0; k < bone.segments(); ++k) {
    for (size_t s : {seg + k, seg - std::min(seg, k)}) {
      if (s >= bone.segments()) continue;
      const Eigen::Vector3d d = bone.points[s + 1] - bone.points[s];
      if (d.norm() > 0) return d.normalized();
    }
  }
  return Eigen::Vector3d::Zero();
}

// A point near bone `from` mapped to the corresponding place near bone `to` (see the header).
Eigen::Vector3d map_by_bones(const Bone& from, const Bone& to, double scale, const Eigen::Vector3d& p) {
  const auto n = nearest_skeletal_point(from, p);
  const Eigen::Vector3d offset = p - n.point;
  const Eigen::Vector3d a = direction_at(from, n.ratio), b = direction_at(to, n.ratio);
  Eigen::Vector3d turned = offset;
  if (a.norm() > 0 && b.norm() > 0) turned = minimum_rotation(a, b) * offset;
  return to.point_at(n.ratio) + scale * turned;
}

std::vector<Eigen::Vector3d> resample(const Bone& bone, const std::vector<double>& own, const std::vector<double>& ratios) {
  std::vector<Eigen::Vector3d> points;
  for (double r : ratios) {
    auto it = std::find_if(own.begin(), own.end(), [&](double x) { return std::abs(x - r) <= 1e-9; });
    points.push_back(it != own.end() ? bone.points[static_cast<size_t>(it - own.begin())] : bone.point_at(r));
  }
  return points;
}

}  // namespace

std::optional<int> MetaSkeleton::find(const BoneRef& ref) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].ref == ref) return static_cast<int>(i);
  return std::nullopt;
}

BoneRef bone_ref(const Decomposition& source, const Decomposition& target, const global::ComponentPair& node) {
  BoneRef ref;
  for (ComponentId c : node.source) ref.source.push_back(source.find(c)->name);
  for (ComponentId c : node.target) ref.target.push_back(target.find(c)->name);
  std::sort(ref.source.begin(), ref.source.end());
  std::sort(ref.target.begin(), ref.target.end());
  return ref;
}

MetaSkeleton build_meta_skeleton(const Decomposition& source, const Decomposition& target, const global::CommonGraph& graph,
                                 const SkeletonSpec& spec, const AutoBoneOptions& options) {
  const Decomposition* decomposition[2] = {&source, &target};
  MetaSkeleton ms;
  const size_t n = graph.nodes.size();
  ms.bones.resize(n);
  std::array<std::vector<Bone>, 2> bones;
  std::array<std::vector<char>, 2> automatic, is_null;
  std::array<std::vector<double>, 2> area;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const int s = side_index(side);
    for (const auto& [name, bone] : spec.bones[s])
      if (!decomposition[s]->find(name))
        ms.warnings.push_back(cat("the ", side_name(side), " bone of `", name, "` is ignored: there is no such component"));
    bones[s].resize(n);
    automatic[s].assign(n, 0);
    is_null[s].assign(n, 0);
    area[s].assign(n, 0.0);
  }
  for (size_t i = 0; i < n; ++i) {
    MetaBone& mb = ms.bones[i];
    mb.node = static_cast<int>(i);
    mb.ref = bone_ref(source, target, graph.nodes[i]);
    for (Side side : {Side::kSource, Side::kTarget}) {
      const int s = side_index(side);
      const auto& comps = components_of(graph.nodes[i], side);
      if (comps.empty()) {
        is_null[s][i] = 1;
        bones[s][i].points.assign(2, Eigen::Vector3d::Zero());  // placed below
        continue;
      }
      for (ComponentId c : comps) area[s][i] += decomposition[s]->stats(c).area;
      const auto& user = spec.bones[s];
      const auto* first = decomposition[s]->find(comps.front());
      auto it = user.find(first->name);
      if (comps.size() == 1 && it != user.end()) {
        check_bone(it->second, cat(side_name(side), " bone of `", first->name, "`"));
        bones[s][i] = it->second;
      } else {
        if (comps.size() > 1)
          for (ComponentId c : comps)
            if (user.count(decomposition[s]->find(c)->name))
              ms.warnings.push_back(cat("the ", side_name(side), " bone of `", decomposition[s]->find(c)->name,
                                        "` is replaced by the automatic bone of null node ", describe(mb.ref),
                                        ", which merges several components"));
        bones[s][i] = automatic_bone(*decomposition[s], comps, options);
        automatic[s][i] = 1;
      }
    }
  }

  ms.adjacency.resize(n);
  for (const auto& e : graph.edges) {
    const int a = e.nodes[0], b = e.nodes[1];
    if (a < 0 || b < 0 || a == b) continue;
    ms.adjacency[a].push_back(b);
    ms.adjacency[b].push_back(a);
  }
  for (auto& list : ms.adjacency) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }

  auto non_null = [&](size_t i) { return !is_null[0][i] && !is_null[1][i]; };
  int anchor = -1;
  if (spec.anchor) {
    if (auto found = ms.find(*spec.anchor)) {
      anchor = *found;
    } else {
      ms.warnings.push_back(cat("the anchor meta-bone ", describe(*spec.anchor),
                                " is not a node of the correspondence; the anchor is chosen automatically"));
    }
  }
  if (anchor < 0 && n > 0) {
    size_t best_degree = 0;
    double best_area = -1;
    bool best_non_null = false;
    for (size_t i = 0; i < n; ++i) {
      const bool nn = non_null(i);
      const size_t degree = ms.adjacency[i].size();
      const double a = area[0][i] + area[1][i];
      const bool better = (nn && !best_non_null) ||
                          (nn == best_non_null && (degree > best_degree || (degree == best_degree && a > best_area)));
      if (anchor < 0 || better) {
        anchor = static_cast<int>(i);
        best_degree = degree;
        best_area = a;
        best_non_null = nn;
      }
    }
  }
  if (n == 0) return ms;
  ms.traversal = traverse(ms.adjacency, anchor, spec.traversal);

  for (int s = 0; s < 2; ++s) orient_limbs(bones[s], automatic[s], is_null[s], ms.traversal);
  // The anchor's direction is set by the same child on both sides.
  int child = -1;
  double best = -1;
  for (int b : ms.traversal.order) {
    if (ms.traversal.reference[b] != anchor || !ms.traversal.adjacent[b] || !non_null(b)) continue;
    const int s = is_null[0][anchor] ? 1 : 0;
    const Eigen::Vector3d p = bones[s][b].points.front();
    const double asymmetry =
        std::abs((p - bones[s][anchor].points.front()).norm() - (p - bones[s][anchor].points.back()).norm());
    if (asymmetry > best) {
      best = asymmetry;
      child = b;
    }
  }
  for (int s = 0; s < 2; ++s)
    if (!is_null[s][anchor]) orient_anchor(bones[s], automatic[s], ms.traversal, child);

  // Null-bones where the missing component attaches.
  for (size_t i = 0; i < n; ++i) {
    for (int s = 0; s < 2; ++s) {
      if (!is_null[s][i]) continue;
      const int o = 1 - s;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int samples = 0;
      for (const auto& e : graph.edges) {
        int m = -1;
        if (e.nodes[0] == static_cast<int>(i) && e.nodes[1] != static_cast<int>(i)) m = e.nodes[1];
        if (e.nodes[1] == static_cast<int>(i) && e.nodes[0] != static_cast<int>(i)) m = e.nodes[0];
        if (m < 0 || !non_null(m)) continue;
        const auto& id = o == 0 ? e.connections.source : e.connections.target;
        if (!id) continue;
        const Eigen::Vector3d p = connection_centroid(*decomposition[o], *id);
        const double scale = area[o][m] > 0 ? std::sqrt(area[s][m] / area[o][m]) : 1.0;
        sum += map_by_bones(bones[o][m], bones[s][m], scale, p);
        ++samples;
      }
      Eigen::Vector3d place;
      if (samples > 0) {
        place = sum / samples;
      } else {
        const int r = ms.traversal.reference[i];
        if (r >= 0 && !is_null[s][r]) {
          place = bones[s][r].point_at(0.5);
        } else {
          const auto& mesh = decomposition[s]->mesh();
          place.setZero();
          for (auto v : mesh.vertices()) place += to_eigen(mesh.point(v));
          place /= static_cast<double>(std::max<size_t>(1, mesh.n_vertices()));
        }
      }
      bones[s][i].points.assign(2, place);
    }
  }

  // Segment alignment by relative length (5.3.1).
  for (size_t i = 0; i < n; ++i) {
    MetaBone& mb = ms.bones[i];
    for (int s = 0; s < 2; ++s) {
      mb.null[s] = is_null[s][i];
      mb.automatic[s] = automatic[s][i];
    }
    std::vector<double> merged;
    if (!is_null[0][i] && !is_null[1][i]) {
      const auto r0 = bones[0][i].ratios(), r1 = bones[1][i].ratios();
      merged = r0;
      for (double r : r1)
        if (std::none_of(merged.begin(), merged.end(), [&](double x) { return std::abs(x - r) <= 1e-9; })) merged.push_back(r);
      std::sort(merged.begin(), merged.end());
      mb.bones[0].points = resample(bones[0][i], r0, merged);
      mb.bones[1].points = resample(bones[1][i], r1, merged);
    } else {
      const int real = is_null[0][i] ? 1 : 0;
      merged = bones[real][i].ratios();
      mb.bones[real] = bones[real][i];
      mb.bones[1 - real].points.assign(merged.size(), bones[1 - real][i].points.front());
    }
    mb.ratios = merged;
    MM_ASSERT(mb.bones[0].points.size() == mb.bones[1].points.size(), "aligned bones differ in length");
  }
  return ms;
}

}  // namespace mm
