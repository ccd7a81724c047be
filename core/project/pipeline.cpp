#include "core/project/pipeline.h"

#include <algorithm>
#include <limits>

#include "core/base/error.h"

namespace mm {

namespace {

struct Frame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return ((p - centre).array() * scale.array()).matrix(); }
};

Frame anchor_frame(const Decomposition& d, const std::vector<ComponentId>& anchors) {
  const auto& mesh = d.mesh();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (auto f : mesh.faces()) {
    if (!anchors.empty() && std::find(anchors.begin(), anchors.end(), d.component_of(f)) == anchors.end()) continue;
    for (auto v : mesh.fv_range(f)) {
      lo = lo.cwiseMin(to_eigen(mesh.point(v)));
      hi = hi.cwiseMax(to_eigen(mesh.point(v)));
    }
  }
  Frame frame;
  if (!(lo.array() <= hi.array()).all()) return frame;
  frame.centre = (lo + hi) / 2;
  const double largest = (hi - lo).maxCoeff();
  for (int k = 0; k < 3; ++k) frame.scale[k] = 2.0 / std::max(hi[k] - lo[k], 1e-6 * std::max(largest, 1e-300));
  return frame;
}

}  // namespace

global::ConnectivityGraph connectivity_graph(const Decomposition& d, const std::vector<ComponentId>& anchors) {
  const Frame frame = anchor_frame(d, anchors);
  global::ConnectivityGraph g;
  const auto stats = d.all_stats();
  for (size_t i = 0; i < d.components().size(); ++i)
    g.add_component(d.components()[i].id, d.components()[i].name, frame.apply(stats[i].centroid));
  for (const auto& c : d.connections()) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (auto h : c.halfedges) centroid += to_eigen(d.mesh().point(d.mesh().from_vertex_handle(h)));
    centroid /= static_cast<double>(c.halfedges.size());
    g.add_connection(std::to_string(c.index), c.a, c.b, frame.apply(centroid));
  }
  return g;
}

GlobalStage compute_global(const Document& doc) {
  const auto& source = doc.model(Side::kSource).decomposition;
  const auto& target = doc.model(Side::kTarget).decomposition;
  std::vector<ComponentId> anchors[2];
  for (const auto& c : doc.project().constraints) {
    for (const auto& name : c.source) anchors[0].push_back(source.require(name).id);
    for (const auto& name : c.target) anchors[1].push_back(target.require(name).id);
  }
  GlobalStage stage{global::ConstraintTree(connectivity_graph(source, anchors[0]), connectivity_graph(target, anchors[1])), {}};
  for (const auto& c : doc.project().constraints) {
    global::Constraint constraint;
    for (const auto& name : c.source) constraint.source.push_back(source.require(name).id);
    for (const auto& name : c.target) constraint.target.push_back(target.require(name).id);
    std::sort(constraint.source.begin(), constraint.source.end());
    std::sort(constraint.target.begin(), constraint.target.end());
    stage.tree.constrain(constraint);
  }
  stage.common = global::complete_correspondence(stage.tree);
  return stage;
}

}  // namespace mm
