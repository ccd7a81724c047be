// Validation and repair of a polygon soup (see load.h for the policy). Every refusal names the file,
// the element (1-based indices, as text editors and modelling tools show them) or file line, what is
// wrong and how to fix it; every repair is reported.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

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

// Open addressing on a flat table: slot -1 is empty. Used to weld vertices at equal positions
// without a node per vertex.
size_t position_hash(const Eigen::Vector3d& p) {
  size_t h = 0;
  for (int k = 0; k < 3; ++k) h = h * 1000003u ^ std::hash<double>()(p[k] == 0.0 ? 0.0 : p[k]);  // -0 == 0
  return h * 0x9E3779B97F4A7C15ull;
}

// The undirected edges of a triangle list, each with the triangles that use it, as flat arrays:
// half-edge h = 3 t + k goes from corner k to corner k + 1 of triangle t. Edges are numbered in the
// order of their key (smaller vertex, larger vertex); an edge's uses are in half-edge order.
struct EdgeTable {
  std::vector<int> edge_of;     // per half-edge: its edge
  std::vector<int> use_start;   // per edge + 1: uses[use_start[e], use_start[e + 1]) are its half-edges
  std::vector<int> uses;        // half-edges, grouped by edge
  std::vector<std::array<int, 2>> ends;  // per edge: smaller and larger vertex index

  int n_edges() const { return static_cast<int>(ends.size()); }
  int n_uses(int e) const { return use_start[e + 1] - use_start[e]; }
  // The other half-edge of an edge with exactly two uses, else -1.
  int mate(int h) const {
    const int e = edge_of[h];
    if (n_uses(e) != 2) return -1;
    return uses[use_start[e]] == h ? uses[use_start[e] + 1] : uses[use_start[e]];
  }
};

// Linear in the number of triangles: half-edges are bucketed by their smaller vertex (a counting
// sort, so each bucket keeps half-edge order), then each bucket is ordered by the larger vertex.
EdgeTable edge_table(const std::vector<Triangle>& tris, int n_vertices) {
  const int n_half = 3 * static_cast<int>(tris.size());
  auto lo = [&](int h) { return std::min(tris[h / 3].v[h % 3], tris[h / 3].v[(h % 3 + 1) % 3]); };
  auto hi = [&](int h) { return std::max(tris[h / 3].v[h % 3], tris[h / 3].v[(h % 3 + 1) % 3]); };
  std::vector<int> bucket_start(static_cast<size_t>(n_vertices) + 1, 0);
  for (int h = 0; h < n_half; ++h) ++bucket_start[lo(h) + 1];
  for (int v = 0; v < n_vertices; ++v) bucket_start[v + 1] += bucket_start[v];
  std::vector<int> sorted(n_half);
  {
    std::vector<int> fill(bucket_start.begin(), bucket_start.end() - 1);
    for (int h = 0; h < n_half; ++h) sorted[fill[lo(h)]++] = h;
  }
  EdgeTable table;
  table.edge_of.resize(n_half);
  table.uses.reserve(n_half);
  table.use_start.reserve(n_half / 2 + 2);
  table.ends.reserve(n_half / 2 + 1);
  std::vector<std::pair<int, int>> bucket;  // larger vertex, half-edge
  for (int v = 0; v < n_vertices; ++v) {
    const int b0 = bucket_start[v], b1 = bucket_start[v + 1];
    if (b0 == b1) continue;
    bucket.clear();
    for (int i = b0; i < b1; ++i) bucket.emplace_back(hi(sorted[i]), sorted[i]);
    std::sort(bucket.begin(), bucket.end());  // by larger vertex, then half-edge
    for (size_t i = 0; i < bucket.size(); ++i) {
      if (i == 0 || bucket[i].first != bucket[i - 1].first) {
        table.use_start.push_back(static_cast<int>(table.uses.size()));
        table.ends.push_back({v, bucket[i].first});
      }
      table.edge_of[bucket[i].second] = table.n_edges() - 1;
      table.uses.push_back(bucket[i].second);
    }
  }
  table.use_start.push_back(static_cast<int>(table.uses.size()));
  return table;
}

}  // namespace

LoadedMesh validate_and_build(PolygonSoup soup, const std::string& name) {
  LoadedMesh out;
  out.display_name = name;
  out.file_vertex_count = static_cast<int>(soup.positions.size());
  const int n_file = out.file_vertex_count;
  const size_t n_polygons = soup.n_polygons();
  if (soup.position_line.size() != soup.positions.size()) soup.position_line.assign(soup.positions.size(), 0);
  if (soup.polygon_line.size() != n_polygons) soup.polygon_line.assign(n_polygons, 0);
  if (soup.polygon_group.size() != n_polygons) soup.polygon_group.assign(n_polygons, 0);
  if (soup.group_names.empty()) soup.group_names.push_back("mesh");

  // Limits (docs/limits.md). The readers check them while reading; this guards every soup.
  if (static_cast<std::int64_t>(soup.positions.size()) > limits::kMaxVertices)
    throw Error(cat(name, ": the mesh has ", soup.positions.size(), " vertices; Metamorph reads meshes of up to ",
                    limits::kMaxVertices, " vertices (see docs/limits.md). Decimate the mesh first"));
  if (static_cast<std::int64_t>(n_polygons) > limits::kMaxTriangles)
    throw Error(cat(name, ": the mesh has ", n_polygons, " faces; Metamorph reads meshes of up to ",
                    limits::kMaxTriangles, " triangles (see docs/limits.md). Decimate the mesh first"));
  std::int64_t triangles = 0;
  {
    for (size_t f = 0; f < n_polygons; ++f) {
      const auto corners = static_cast<std::int64_t>(soup.polygon(f).size());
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

  if (n_polygons == 0)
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
  tris.reserve(static_cast<size_t>(triangles));
  int triangulated = 0, largest_polygon = 3;
  std::vector<int> short_polygon_lines;
  std::vector<Eigen::Vector3d> corners;
  for (size_t f = 0; f < n_polygons; ++f) {
    const auto poly = soup.polygon(f);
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
    corners.clear();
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
  // The polygons are not needed any more.
  std::vector<int>().swap(soup.corners);
  std::vector<size_t>().swap(soup.polygon_start);

  // Weld vertices at exactly the same position onto the smallest index.
  std::vector<int> rep(n_file);
  {
    std::vector<char> used(n_file, 0);
    for (const auto& t : tris)
      for (int v : t.v) used[v] = 1;
    size_t slots = 16;
    while (slots < 2 * static_cast<size_t>(n_file)) slots *= 2;
    std::vector<int> table(slots, -1);  // open addressing, linear probing; the first vertex at a position
    std::vector<std::pair<int, int>> welded;
    for (int i = 0; i < n_file; ++i) {
      rep[i] = i;
      if (!used[i]) continue;
      const Eigen::Vector3d& p = soup.positions[i];
      for (size_t s = position_hash(p) & (slots - 1);; s = (s + 1) & (slots - 1)) {
        if (table[s] < 0) {
          table[s] = i;
          break;
        }
        if (soup.positions[table[s]] == p) {
          rep[i] = table[s];
          welded.emplace_back(i, table[s]);
          break;
        }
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
    size_t kept = 0;
    for (const auto& t : tris) {
      if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2])
        lines.push_back(t.line);
      else
        tris[kept++] = t;
    }
    tris.resize(kept);
    if (!lines.empty()) {
      out.repairs.push_back({"removed_degenerate_faces", static_cast<int>(lines.size()),
                             cat("removed ", lines.size(), " degenerate faces (fewer than three distinct vertices; ",
                                 list_some(lines, [](int l) { return l > 0 ? cat("line ", l) : std::string("face"); }), ")")});
    }
  }
  if (tris.empty()) throw Error(cat(name, ": every face is degenerate; there is no surface left to morph"));

  // Duplicate faces: the same three vertices, in any order; the first one stays. Triangles are
  // bucketed by their smallest vertex (counting sort, triangle order kept), and each bucket is
  // ordered by the other two vertices.
  {
    const int n = static_cast<int>(tris.size());
    auto sorted_of = [&](int t) {
      std::array<int, 3> s = tris[t].v;
      std::sort(s.begin(), s.end());
      return s;
    };
    std::vector<int> start(static_cast<size_t>(n_file) + 1, 0);
    for (const auto& t : tris) ++start[std::min({t.v[0], t.v[1], t.v[2]}) + 1];
    for (int v = 0; v < n_file; ++v) start[v + 1] += start[v];
    std::vector<int> order(n);
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int t = 0; t < n; ++t) order[fill[std::min({tris[t].v[0], tris[t].v[1], tris[t].v[2]})]++] = t;
    }
    std::vector<char> duplicate(n, 0);
    bool any = false;
    std::vector<std::array<int, 3>> bucket;  // the other two vertices, triangle
    for (int v = 0; v < n_file; ++v) {
      if (start[v + 1] - start[v] < 2) continue;
      bucket.clear();
      for (int i = start[v]; i < start[v + 1]; ++i) {
        const auto s = sorted_of(order[i]);
        bucket.push_back({s[1], s[2], order[i]});
      }
      std::sort(bucket.begin(), bucket.end());
      for (size_t i = 1; i < bucket.size(); ++i)
        if (bucket[i][0] == bucket[i - 1][0] && bucket[i][1] == bucket[i - 1][1]) duplicate[bucket[i][2]] = 1, any = true;
    }
    if (any) {
      std::vector<int> lines;
      size_t kept = 0;
      for (int t = 0; t < n; ++t) {
        if (duplicate[t])
          lines.push_back(tris[t].line);
        else
          tris[kept++] = tris[t];
      }
      tris.resize(kept);
      out.repairs.push_back({"removed_duplicate_faces", static_cast<int>(lines.size()),
                             cat("removed ", lines.size(), " duplicate faces (",
                                 list_some(lines, [](int l) { return l > 0 ? cat("line ", l) : std::string("face"); }), ")")});
    }
  }

  // Edges with three or more faces cannot be part of a surface.
  const EdgeTable edges = edge_table(tris, n_file);
  {
    int bad = 0, first_bad = -1;
    for (int e = 0; e < edges.n_edges(); ++e)
      if (edges.n_uses(e) >= 3) {
        if (first_bad < 0) first_bad = e;
        ++bad;
      }
    if (bad > 0) {
      const int e = first_bad;
      std::string faces;
      for (int i = 0; i < edges.n_uses(e) && i < 4; ++i) {
        const int line = tris[edges.uses[edges.use_start[e] + i] / 3].line;
        faces += cat(i ? ", " : "", line > 0 ? cat("line ", line) : cat("face"));
      }
      throw Error(cat(name, ": the edge between vertices ", edges.ends[e][0] + 1, " and ", edges.ends[e][1] + 1, " has ",
                      edges.n_uses(e), " faces (", faces, "); a surface edge has at most two. ", bad,
                      " such edge(s) in all. Separate the sheets that meet there or delete the extra faces"));
    }
  }
  const int n_tris = static_cast<int>(tris.size());
  // Whether half-edge h runs from the smaller to the larger vertex index.
  auto forward = [&](int h) { return tris[h / 3].v[h % 3] < tris[h / 3].v[(h % 3 + 1) % 3]; };

  // Consistent orientation: walk over edges, flipping neighbours so that each shared edge is
  // traversed in opposite directions. Within each connected part the majority orientation wins.
  // The flips are applied after the pinched vertices are found (which does not depend on them).
  std::vector<int> flip(n_tris, -1);  // -1 unvisited, 0 keep, 1 flip
  int total_flipped = 0;
  {
    std::vector<int> stack, part;
    for (int s = 0; s < n_tris; ++s) {
      if (flip[s] >= 0) continue;
      flip[s] = 0;
      stack.assign(1, s);
      part.clear();
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        part.push_back(t);
        for (int k = 0; k < 3; ++k) {
          const int h = 3 * t + k, m = edges.mate(h);
          if (m < 0) continue;
          const int u = m / 3;
          const bool same = forward(h) == forward(m);
          const int want = flip[t] ^ (same ? 1 : 0);
          if (flip[u] < 0) {
            flip[u] = want;
            stack.push_back(u);
          } else if (flip[u] != want) {
            // The edge's vertices in the order triangle t lists them.
            const auto& ends = edges.ends[edges.edge_of[h]];
            int a = -1, b = -1;
            for (int i = 0; i < 3; ++i)
              if (tris[t].v[i] == ends[0] || tris[t].v[i] == ends[1]) (a < 0 ? a : b) = tris[t].v[i];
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
  }
  if (total_flipped > 0)
    out.repairs.push_back({"reoriented_faces", total_flipped,
                           cat("reoriented ", total_flipped, " faces to agree with their neighbours")});

  // One connected surface: triangles sharing an edge are in one piece.
  {
    UnionFind pieces(n_tris);
    for (int h = 0; h < 3 * n_tris; ++h)
      if (const int m = edges.mate(h); m > h) pieces.unite(h / 3, m / 3);
    std::vector<int> size_of(n_tris, 0);
    for (int t = 0; t < n_tris; ++t) ++size_of[pieces.find(t)];
    std::vector<int> sizes;
    for (int t = 0; t < n_tris; ++t)
      if (size_of[t] > 0) sizes.push_back(size_of[t]);
    if (sizes.size() > 1) {
      std::sort(sizes.rbegin(), sizes.rend());
      throw Error(cat(name, ": the mesh has ", sizes.size(), " disconnected pieces (",
                      list_some(sizes, [](int s) { return cat(s, " triangles"); }, 8),
                      "); a morph needs one connected surface. Join the pieces or delete the ones you do not need"));
    }
  }

  // Vertices used by the faces, and pinched (non-manifold) vertices: the faces around a vertex must
  // form one fan; each further fan gets its own copy of the vertex. (On the triangles as they are
  // before the flips above; corners are swapped together with the flips below.)
  std::vector<int> vertex_origin;  // new vertex -> file index
  std::vector<Eigen::Vector3d> vertex_position;
  {
    // The triangles around each file vertex, in triangle order (counting sort of the corners).
    std::vector<int> around_start(static_cast<size_t>(n_file) + 1, 0);
    for (const auto& t : tris)
      for (int v : t.v) ++around_start[v + 1];
    for (int v = 0; v < n_file; ++v) around_start[v + 1] += around_start[v];
    std::vector<int> around(3 * static_cast<size_t>(n_tris));
    {
      std::vector<int> fill(around_start.begin(), around_start.end() - 1);
      for (int t = 0; t < n_tris; ++t)
        for (int v : tris[t].v) around[fill[v]++] = t;
    }
    vertex_origin.reserve(n_file);
    vertex_position.reserve(n_file);
    int unused = 0;
    std::vector<std::pair<int, int>> pinched;  // file index, fans
    // corner_vertex[t][k]: the new vertex of corner k of triangle t.
    std::vector<std::array<int, 3>> corner_vertex(n_tris, {-1, -1, -1});
    std::vector<int> local_of(n_tris, -1);  // position of a triangle in the current vertex's list
    UnionFind fans(0);
    std::vector<int> fan_vertex;  // per local root: the new vertex, -1 before it is made
    for (int v = 0; v < n_file; ++v) {
      const int a0 = around_start[v], count = around_start[v + 1] - a0;
      if (count == 0) {
        if (rep[v] == v) ++unused;
        continue;
      }
      for (int i = 0; i < count; ++i) local_of[around[a0 + i]] = i;
      // Fans: triangles around v joined when they share an edge (v, w), which then has two uses
      // (three or more were refused above).
      fans.parent.resize(count);
      std::iota(fans.parent.begin(), fans.parent.end(), 0);
      for (int i = 0; i < count; ++i) {
        const int t = around[a0 + i];
        for (int k = 0; k < 3; ++k) {
          if (tris[t].v[k] != v && tris[t].v[(k + 1) % 3] != v) continue;  // the edge opposite v
          if (const int m = edges.mate(3 * t + k); m >= 0) fans.unite(i, local_of[m / 3]);
        }
      }
      fan_vertex.assign(count, -1);
      int n_fans = 0;
      for (int i = 0; i < count; ++i) {
        const int root = fans.find(i);
        if (fan_vertex[root] < 0) {
          fan_vertex[root] = static_cast<int>(vertex_origin.size());
          vertex_origin.push_back(v);
          vertex_position.push_back(soup.positions[v]);
          ++n_fans;
        }
        const int t = around[a0 + i];
        for (int k = 0; k < 3; ++k)
          if (tris[t].v[k] == v) corner_vertex[t][k] = fan_vertex[root];
      }
      if (n_fans > 1) pinched.emplace_back(v, n_fans);
    }
    for (int t = 0; t < n_tris; ++t) {
      tris[t].v = corner_vertex[t];
      if (flip[t]) std::swap(tris[t].v[1], tris[t].v[2]);
    }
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

  out.vertex_of_file_index.assign(n_file, -1);
  for (int v = static_cast<int>(vertex_origin.size()) - 1; v >= 0; --v) out.vertex_of_file_index[vertex_origin[v]] = v;
  for (int i = 0; i < n_file; ++i)
    if (rep[i] != i) out.vertex_of_file_index[i] = out.vertex_of_file_index[rep[i]];

  // A closed surface must face outward (positive enclosed volume).
  bool closed = true;
  for (int e = 0; e < edges.n_edges() && closed; ++e) closed = edges.n_uses(e) == 2;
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
  out.face_group.reserve(tris.size());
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
  // The topology of the validated mesh: one face-connected piece (refused otherwise above) in which
  // every vertex is used, so topology_summary's sums over pieces are the plain counts, without its
  // walk over the faces.
  auto loops = closed ? std::vector<std::vector<HalfedgeHandle>>() : boundary_loops(*mesh);
  {
    TopologySummary& topo = out.topology;
    topo.vertices = static_cast<int>(mesh->n_vertices());
    topo.edges = static_cast<int>(mesh->n_edges());
    topo.faces = static_cast<int>(mesh->n_faces());
    topo.euler_characteristic = topo.vertices - topo.edges + topo.faces;
    topo.pieces = 1;
    topo.boundary_loops = static_cast<int>(loops.size());
    topo.genus = (2 - topo.euler_characteristic - topo.boundary_loops) / 2;
  }
  if (!out.topology.closed()) {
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
