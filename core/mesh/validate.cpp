// Validation and repair of a polygon soup (see load.h for the policy). Every refusal names the file,
// the element (1-based indices, as text editors and modelling tools show them) or file line, what is
// wrong and how to fix it; every repair is reported.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "core/base/error.h"
#include "core/mesh/limits.h"
#include "core/mesh/polygon_soup.h"

namespace mm {
namespace {

struct Triangle {
  std::array<int, 3> v;
  int line = 0;
  int group = 0;
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

std::string at_line(const std::string& name, int line) { return line > 0 ? cat(name, ":", line, ": ") : name + ": "; }

// Up to `limit` items of a list for a message, then "and N more".
template <typename T, typename F>
std::string list_some(const std::vector<T>& items, F&& describe, size_t limit = 5) {
  std::string out;
  for (size_t i = 0; i < items.size() && i < limit; ++i) out += (i ? ", " : "") + describe(items[i]);
  if (items.size() > limit) out += cat(" and ", items.size() - limit, " more");
  return out;
}

// Incidence of one undirected edge: the triangles that use it and in which direction.
struct EdgeUse {
  int tri;
  bool forward;  // the triangle traverses the edge from the smaller to the larger vertex index
};

std::unordered_map<uint64_t, std::vector<EdgeUse>> edge_uses(const std::vector<Triangle>& tris) {
  std::unordered_map<uint64_t, std::vector<EdgeUse>> uses;
  uses.reserve(tris.size() * 2);
  for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = tris[t].v[k], b = tris[t].v[(k + 1) % 3];
      uses[edge_key(a, b)].push_back({t, a < b});
    }
  }
  return uses;
}

}  // namespace

LoadedMesh validate_and_build(PolygonSoup soup, const std::string& name) {
  LoadedMesh out;
  out.display_name = name;
  out.file_vertex_count = static_cast<int>(soup.positions.size());
  const int n_file = out.file_vertex_count;
  if (soup.position_line.size() != soup.positions.size()) soup.position_line.assign(soup.positions.size(), 0);
  if (soup.polygon_line.size() != soup.polygons.size()) soup.polygon_line.assign(soup.polygons.size(), 0);
  if (soup.polygon_group.size() != soup.polygons.size()) soup.polygon_group.assign(soup.polygons.size(), 0);
  if (soup.group_names.empty()) soup.group_names.push_back("mesh");

  // Limits (docs/limits.md). The readers check them while reading; this guards every soup.
  if (static_cast<std::int64_t>(soup.positions.size()) > limits::kMaxVertices)
    throw Error(cat(name, ": the mesh has ", soup.positions.size(), " vertices; Metamorph reads meshes of up to ",
                    limits::kMaxVertices, " vertices (see docs/limits.md). Decimate the mesh first"));
  if (static_cast<std::int64_t>(soup.polygons.size()) > limits::kMaxTriangles)
    throw Error(cat(name, ": the mesh has ", soup.polygons.size(), " faces; Metamorph reads meshes of up to ",
                    limits::kMaxTriangles, " triangles (see docs/limits.md). Decimate the mesh first"));
  {
    std::int64_t triangles = 0;
    for (size_t f = 0; f < soup.polygons.size(); ++f) {
      const auto corners = static_cast<std::int64_t>(soup.polygons[f].size());
      if (corners > limits::kMaxPolygonCorners)
        throw Error(cat(at_line(name, soup.polygon_line[f]), "face ", f + 1, " has ", corners,
                        " corners; Metamorph triangulates polygons of up to ", limits::kMaxPolygonCorners,
                        " corners (see docs/limits.md). Split the polygon in your modelling tool"));
      triangles += std::max<std::int64_t>(corners - 2, 0);
    }
    if (triangles > limits::kMaxTriangles)
      throw Error(cat(name, ": triangulating the faces gives ", triangles, " triangles; Metamorph reads meshes of up to ",
                      limits::kMaxTriangles, " triangles (see docs/limits.md). Decimate the mesh first"));
    std::vector<char> group_used(soup.group_names.size(), 0);
    std::int64_t groups = 0;
    for (int g : soup.polygon_group)
      if (g >= 0 && g < static_cast<int>(group_used.size()) && !group_used[g]) {
        group_used[g] = 1;
        ++groups;
      }
    if (groups > limits::kMaxComponents)
      throw Error(cat(name, ": the faces form ", groups, " groups; Metamorph handles up to ", limits::kMaxComponents,
                      " components per mesh (see docs/limits.md). Merge groups in your modelling tool"));
  }

  if (soup.polygons.empty())
    throw Error(cat(name, ": the file has no faces (", n_file,
                    " vertices, 0 faces); Metamorph morphs surfaces, so the mesh needs triangles or polygons"));

  // Coordinates must be finite.
  for (int i = 0; i < n_file; ++i) {
    const auto& p = soup.positions[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Error(cat(at_line(name, soup.position_line[i]), "vertex ", i + 1, " has a non-finite coordinate (", p.x(),
                      " ", p.y(), " ", p.z(), "); replace it with a real position or delete the vertex"));
  }

  // Indices in range, polygons with at least three corners, triangulation by ear clipping.
  std::vector<Triangle> tris;
  tris.reserve(soup.polygons.size() * 2);
  int triangulated = 0, largest_polygon = 3;
  std::vector<int> short_polygon_lines;
  for (size_t f = 0; f < soup.polygons.size(); ++f) {
    const auto& poly = soup.polygons[f];
    for (int v : poly) {
      if (v < 0 || v >= n_file)
        throw Error(cat(at_line(name, soup.polygon_line[f]), "face ", f + 1, " refers to vertex ", v + 1, ", but the file has ",
                        n_file, " vertices; fix the index or add the missing vertex"));
    }
    if (poly.size() < 3) {
      short_polygon_lines.push_back(soup.polygon_line[f] > 0 ? soup.polygon_line[f] : static_cast<int>(f) + 1);
      continue;
    }
    if (poly.size() == 3) {
      tris.push_back({{poly[0], poly[1], poly[2]}, soup.polygon_line[f], soup.polygon_group[f]});
      continue;
    }
    std::vector<Eigen::Vector3d> corners;
    for (int v : poly) corners.push_back(soup.positions[v]);
    for (const auto& t : triangulate_polygon(corners))
      tris.push_back({{poly[t[0]], poly[t[1]], poly[t[2]]}, soup.polygon_line[f], soup.polygon_group[f]});
    ++triangulated;
    largest_polygon = std::max(largest_polygon, static_cast<int>(poly.size()));
  }
  if (triangulated > 0)
    out.repairs.push_back({"triangulated", triangulated,
                           cat("triangulated ", triangulated, " polygons with up to ", largest_polygon,
                               " sides by ear clipping")});

  // Weld vertices at exactly the same position onto the smallest index.
  std::vector<int> rep(n_file);
  {
    struct Hash {
      size_t operator()(const Eigen::Vector3d& p) const {
        size_t h = 0;
        for (int k = 0; k < 3; ++k) h = h * 1000003u ^ std::hash<double>()(p[k] == 0.0 ? 0.0 : p[k]);
        return h;
      }
    };
    struct Equal {
      bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
    };
    std::vector<char> used(n_file, 0);
    for (const auto& t : tris)
      for (int v : t.v) used[v] = 1;
    std::unordered_map<Eigen::Vector3d, int, Hash, Equal> first;
    first.reserve(n_file);
    std::vector<std::pair<int, int>> welded;
    for (int i = 0; i < n_file; ++i) {
      rep[i] = i;
      if (!used[i]) continue;
      auto [it, inserted] = first.emplace(soup.positions[i], i);
      if (!inserted) {
        rep[i] = it->second;
        welded.emplace_back(i, it->second);
      }
    }
    if (!welded.empty()) {
      for (auto& t : tris)
        for (int& v : t.v) v = rep[v];
      out.repairs.push_back({"welded_vertices", static_cast<int>(welded.size()),
                             cat("welded ", welded.size(), " vertices that duplicate another vertex's position (",
                                 list_some(welded, [](auto w) { return cat("vertex ", w.first + 1, " onto ", w.second + 1); }),
                                 ")")});
    }
  }

  // Degenerate faces (a vertex repeated) and polygons with fewer than three corners.
  {
    std::vector<int> lines = short_polygon_lines;
    std::vector<Triangle> kept;
    kept.reserve(tris.size());
    for (const auto& t : tris) {
      if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2])
        lines.push_back(t.line);
      else
        kept.push_back(t);
    }
    if (!lines.empty()) {
      out.repairs.push_back({"removed_degenerate_faces", static_cast<int>(lines.size()),
                             cat("removed ", lines.size(), " degenerate faces (fewer than three distinct vertices; ",
                                 list_some(lines, [](int l) { return l > 0 ? cat("line ", l) : std::string("face"); }), ")")});
    }
    tris.swap(kept);
  }
  if (tris.empty()) throw Error(cat(name, ": every face is degenerate; there is no surface left to morph"));

  // Duplicate faces: the same three vertices, in any order; the first one stays.
  {
    std::unordered_map<uint64_t, std::vector<int>> by_min_edge;
    std::vector<Triangle> kept;
    std::vector<int> lines;
    for (const auto& t : tris) {
      std::array<int, 3> s = t.v;
      std::sort(s.begin(), s.end());
      auto& bucket = by_min_edge[edge_key(s[0], s[1])];
      bool duplicate = false;
      for (int k : bucket) {
        std::array<int, 3> o = kept[k].v;
        std::sort(o.begin(), o.end());
        if (o == s) duplicate = true;
      }
      if (duplicate) {
        lines.push_back(t.line);
        continue;
      }
      bucket.push_back(static_cast<int>(kept.size()));
      kept.push_back(t);
    }
    if (!lines.empty())
      out.repairs.push_back({"removed_duplicate_faces", static_cast<int>(lines.size()),
                             cat("removed ", lines.size(), " duplicate faces (",
                                 list_some(lines, [](int l) { return l > 0 ? cat("line ", l) : std::string("face"); }), ")")});
    tris.swap(kept);
  }

  // Edges with three or more faces cannot be part of a surface.
  auto uses = edge_uses(tris);
  {
    std::vector<std::pair<uint64_t, const std::vector<EdgeUse>*>> bad;
    for (const auto& [key, list] : uses)
      if (list.size() >= 3) bad.emplace_back(key, &list);
    if (!bad.empty()) {
      std::sort(bad.begin(), bad.end());
      const auto& [key, list] = bad.front();
      std::string faces;
      for (size_t i = 0; i < list->size() && i < 4; ++i)
        faces += cat(i ? ", " : "", tris[(*list)[i].tri].line > 0 ? cat("line ", tris[(*list)[i].tri].line) : cat("face"));
      throw Error(cat(name, ": the edge between vertices ", (key >> 32) + 1, " and ", (key & 0xffffffffu) + 1, " has ",
                      list->size(), " faces (", faces, "); a surface edge has at most two. ", bad.size(),
                      " such edge(s) in all. Separate the sheets that meet there or delete the extra faces"));
    }
  }

  // Consistent orientation: walk over edges, flipping neighbours so that each shared edge is
  // traversed in opposite directions. Within each connected part the majority orientation wins.
  {
    const int n = static_cast<int>(tris.size());
    std::vector<int> flip(n, -1);  // -1 unvisited, 0 keep, 1 flip
    std::vector<std::vector<std::pair<int, bool>>> adjacent(n);  // neighbour, same direction?
    for (const auto& [key, list] : uses) {
      if (list.size() != 2) continue;
      const bool same = list[0].forward == list[1].forward;
      adjacent[list[0].tri].emplace_back(list[1].tri, same);
      adjacent[list[1].tri].emplace_back(list[0].tri, same);
    }
    int total_flipped = 0;
    std::vector<int> stack, part;
    for (int s = 0; s < n; ++s) {
      if (flip[s] >= 0) continue;
      flip[s] = 0;
      stack.assign(1, s);
      part.clear();
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        part.push_back(t);
        for (auto [u, same] : adjacent[t]) {
          const int want = flip[t] ^ (same ? 1 : 0);
          if (flip[u] < 0) {
            flip[u] = want;
            stack.push_back(u);
          } else if (flip[u] != want) {
            int a = -1, b = -1;
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j)
                if (tris[t].v[i] == tris[u].v[j]) (a < 0 ? a : b) = tris[t].v[i];
            throw Error(cat(at_line(name, tris[t].line), "the surface is not orientable (like a Moebius strip) near the edge between vertices ",
                            a + 1, " and ", b + 1, "; Metamorph needs an orientable surface, so cut the mesh there"));
          }
        }
      }
      int flipped = 0;
      for (int t : part) flipped += flip[t];
      if (2 * flipped > static_cast<int>(part.size())) {
        for (int t : part) flip[t] ^= 1;
        flipped = static_cast<int>(part.size()) - flipped;
      }
      total_flipped += flipped;
    }
    if (total_flipped > 0) {
      for (int t = 0; t < n; ++t)
        if (flip[t]) std::swap(tris[t].v[1], tris[t].v[2]);
      out.repairs.push_back({"reoriented_faces", total_flipped,
                             cat("reoriented ", total_flipped, " faces to agree with their neighbours")});
    }
  }

  // Vertices used by the faces, and pinched (non-manifold) vertices: the faces around a vertex must
  // form one fan; each further fan gets its own copy of the vertex.
  std::vector<int> vertex_origin;  // new vertex -> file index
  std::vector<Eigen::Vector3d> vertex_position;
  {
    std::vector<std::vector<int>> vertex_tris(n_file);
    for (int t = 0; t < static_cast<int>(tris.size()); ++t)
      for (int v : tris[t].v) vertex_tris[v].push_back(t);
    std::vector<int> remap_single(n_file, -1);
    int unused = 0;
    std::vector<std::pair<int, int>> pinched;  // file index, fans
    // corner_vertex[t][k]: the new vertex of corner k of triangle t.
    std::vector<std::array<int, 3>> corner_vertex(tris.size(), {-1, -1, -1});
    for (int v = 0; v < n_file; ++v) {
      const auto& around = vertex_tris[v];
      if (around.empty()) {
        if (rep[v] == v) ++unused;
        continue;
      }
      // Fans: triangles around v joined when they share an edge (v, w).
      UnionFind fans(around.size());
      std::unordered_map<int, int> by_other;  // other endpoint w -> first local triangle using (v, w)
      for (size_t i = 0; i < around.size(); ++i) {
        const auto& t = tris[around[i]].v;
        for (int k = 0; k < 3; ++k) {
          if (t[k] != v) continue;
          for (int w : {t[(k + 1) % 3], t[(k + 2) % 3]}) {
            auto [it, inserted] = by_other.emplace(w, static_cast<int>(i));
            if (!inserted) fans.unite(static_cast<int>(i), it->second);
          }
        }
      }
      std::unordered_map<int, int> fan_vertex;
      for (size_t i = 0; i < around.size(); ++i) {
        const int root = fans.find(static_cast<int>(i));
        auto it = fan_vertex.find(root);
        if (it == fan_vertex.end()) {
          it = fan_vertex.emplace(root, static_cast<int>(vertex_origin.size())).first;
          vertex_origin.push_back(v);
          vertex_position.push_back(soup.positions[v]);
        }
        const auto& t = tris[around[i]].v;
        for (int k = 0; k < 3; ++k)
          if (t[k] == v) corner_vertex[around[i]][k] = it->second;
      }
      if (fan_vertex.size() > 1) pinched.emplace_back(v, static_cast<int>(fan_vertex.size()));
    }
    for (size_t t = 0; t < tris.size(); ++t) tris[t].v = corner_vertex[t];
    if (unused > 0)
      out.repairs.push_back({"removed_unused_vertices", unused, cat("removed ", unused, " vertices that no face uses")});
    if (!pinched.empty()) {
      int extra = 0;
      for (auto [v, k] : pinched) extra += k - 1;
      out.repairs.push_back(
          {"split_pinched_vertices", static_cast<int>(pinched.size()),
           cat("split ", pinched.size(), " pinched vertices where separate fans of faces met (",
               list_some(pinched, [&](auto p) {
                 return cat("vertex ", p.first + 1, soup.position_line[p.first] ? cat(" at line ", soup.position_line[p.first]) : "",
                            " had ", p.second, " fans");
               }),
               "), adding ", extra, " vertices")});
    }
  }

  // One connected surface.
  {
    const int n = static_cast<int>(tris.size());
    UnionFind pieces(n);
    std::unordered_map<uint64_t, int> first_use;
    for (int t = 0; t < n; ++t)
      for (int k = 0; k < 3; ++k) {
        auto [it, inserted] = first_use.emplace(edge_key(tris[t].v[k], tris[t].v[(k + 1) % 3]), t);
        if (!inserted) pieces.unite(t, it->second);
      }
    std::unordered_map<int, int> size_of;
    for (int t = 0; t < n; ++t) ++size_of[pieces.find(t)];
    if (size_of.size() > 1) {
      std::vector<int> sizes;
      for (auto [root, size] : size_of) sizes.push_back(size);
      std::sort(sizes.rbegin(), sizes.rend());
      throw Error(cat(name, ": the mesh has ", sizes.size(), " disconnected pieces (",
                      list_some(sizes, [](int s) { return cat(s, " triangles"); }, 8),
                      "); a morph needs one connected surface. Join the pieces or delete the ones you do not need"));
    }
  }

  out.vertex_of_file_index.assign(n_file, -1);
  for (int v = static_cast<int>(vertex_origin.size()) - 1; v >= 0; --v) out.vertex_of_file_index[vertex_origin[v]] = v;
  for (int i = 0; i < n_file; ++i)
    if (rep[i] != i) out.vertex_of_file_index[i] = out.vertex_of_file_index[rep[i]];

  // A closed surface must face outward (positive enclosed volume).
  const bool closed = std::all_of(uses.begin(), uses.end(), [](const auto& u) { return u.second.size() == 2; });
  if (closed) {
    double volume = 0;
    for (const auto& t : tris)
      volume += vertex_position[t.v[0]].dot(vertex_position[t.v[1]].cross(vertex_position[t.v[2]]));
    if (volume < 0) {
      for (auto& t : tris) std::swap(t.v[1], t.v[2]);
      out.repairs.push_back({"flipped_inward_mesh", static_cast<int>(tris.size()),
                             cat("the closed mesh faced inward (negative volume); flipped all ", tris.size(), " faces")});
    }
  }

  // Build the half-edge mesh.
  auto mesh = std::make_shared<TriMesh>();
  auto fidx = require_file_index(*mesh);
  mesh->reserve(vertex_position.size(), tris.size() * 3 / 2, tris.size());
  for (size_t i = 0; i < vertex_position.size(); ++i) {
    auto v = mesh->add_vertex(to_om(vertex_position[i]));
    mesh->property(fidx, v) = vertex_origin[i];
  }
  for (const auto& t : tris) {
    auto f = mesh->add_face(mesh->vertex_handle(t.v[0]), mesh->vertex_handle(t.v[1]), mesh->vertex_handle(t.v[2]));
    MM_ASSERT(f.is_valid(), "validated triangle could not be added (", name, " line ", t.line, ")");
    out.face_group.push_back(t.group);
  }

  // Zero-area triangles with distinct vertices are kept, but reported.
  {
    std::vector<int> lines;
    for (auto f : mesh->faces())
      if (face_area(*mesh, f) == 0.0) lines.push_back(tris[f.idx()].line);
    if (!lines.empty())
      out.notes.push_back(cat(lines.size(), " triangles have zero area (",
                              list_some(lines, [](int l) { return l > 0 ? cat("line ", l) : std::string("face"); }),
                              "); they are kept, but may distort the morph"));
  }
  out.topology = topology_summary(*mesh);
  if (!out.topology.closed()) {
    std::string lengths;
    auto loops = boundary_loops(*mesh);
    std::sort(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    out.notes.push_back(cat("the mesh is open: ", loops.size(), " boundary loop(s) of ",
                            list_some(loops, [](const auto& l) { return cat(l.size()); }), " edges"));
  }
  out.notes.push_back(cat("genus ", out.topology.genus));
  out.group_names = std::move(soup.group_names);
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace mm
