// Readers: STL through OpenMesh IO; OBJ, OFF (ASCII) and PLY by readers of our own (OpenMesh's OFF
// and PLY readers trust their input: a header claiming 4 billion faces hangs them, a malformed PLY
// header crashes them; found by the fuzz targets), all into a polygon soup; then
// validate_and_build (validate.cpp). The limits of core/mesh/limits.h are checked before the
// memory they guard is allocated.
#include "core/mesh/load.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "core/base/error.h"
#include "core/mesh/limits.h"
#include "core/mesh/polygon_soup.h"

namespace mm {
namespace {

constexpr std::uintmax_t kMaxFileBytes = limits::kMaxMeshFileBytes;

// The refusals of limits.h, worded once. `count` is what the file announces, or none where the
// reader stopped at the first element over the limit.
std::string counted(std::optional<std::int64_t> count, std::int64_t limit, const char* what) {
  return count ? cat(*count, " ", what) : cat("more than ", limit, " ", what);
}
[[noreturn]] void refuse_vertex_count(const std::string& where, std::optional<std::int64_t> count) {
  throw Error(cat(where, "the mesh has ", counted(count, limits::kMaxVertices, "vertices"), "; Metamorph reads meshes of up to ",
                  limits::kMaxVertices, " vertices (see docs/limits.md). Decimate the mesh first"));
}
[[noreturn]] void refuse_face_count(const std::string& where, std::optional<std::int64_t> count) {
  throw Error(cat(where, "the mesh has ", counted(count, limits::kMaxTriangles, "faces"), "; Metamorph reads meshes of up to ",
                  limits::kMaxTriangles, " triangles (see docs/limits.md). Decimate the mesh first"));
}
[[noreturn]] void refuse_polygon(const std::string& where, std::optional<std::int64_t> corners) {
  throw Error(cat(where, "a face has ", counted(corners, limits::kMaxPolygonCorners, "corners"),
                  "; Metamorph triangulates polygons of up to ",
                  limits::kMaxPolygonCorners, " corners (see docs/limits.md). Split the polygon in your modelling tool"));
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The OBJ reader: one pass over the text, the statements a surface needs (`v`, `f`, `g`, `o`);
// every other statement (vt, vn, vp, s, usemtl, mtllib, l, p, ...) and `#` comments are skipped.
// Numbers are read by std::from_chars, correctly rounded, so a frame written with `%.17g` reads
// back bit for bit. (tinyobjloader, used before, summed the digits one by one and missed the last
// bits of most such coordinates, 64 % of random ones; it read "nan" as a number; and it took 1.3 s
// of the 4.7 s `info` of a 1.49M-triangle mesh, issue 19.) A line ends at "\n", "\r\n" or a lone "\r".
//
// Groups as the OBJ format has them: `g a b` names the group "a b" (the names joined by one
// space), `g` followed by nothing ends the current name, `o name` names the group by the rest of
// the line. Faces of the same name form one group, numbered in the order the names first have a
// face. Faces without a name form "ungrouped" when other faces are named, otherwise one group
// named after the file (`stem`).
class ObjReader {
 public:
  ObjReader(std::string_view text, const std::string& name) : p_(text.data()), end_(text.data() + text.size()), name_(name) {}

  PolygonSoup read(const std::string& stem) {
    // Sizes guessed from the length (about 40 bytes a vertex line, 25 a triangle line) and trimmed
    // by the vectors themselves: fewer reallocations of the largest arrays.
    const size_t guess = static_cast<size_t>(end_ - p_) / 64;
    soup_.positions.reserve(guess);
    soup_.position_line.reserve(guess);
    soup_.corners.reserve(3 * guess);
    soup_.polygon_start.reserve(guess + 1);
    soup_.polygon_line.reserve(guess);
    soup_.polygon_group.reserve(guess);
    // A UTF-8 byte order mark, which some exporters write first, is not part of the first line.
    if (end_ - p_ >= 3 && std::memcmp(p_, "\xEF\xBB\xBF", 3) == 0) p_ += 3;
    while (p_ < end_) {
      ++line_;
      line_begin_ = p_;
      statement();
      skip_to_next_line();
    }
    name_groups(stem);
    return std::move(soup_);
  }

 private:
  static bool blank(char c) { return c == ' ' || c == '\t'; }
  bool at_line_end() const { return p_ == end_ || *p_ == '\n' || *p_ == '\r'; }
  void skip_blanks() {
    while (p_ < end_ && blank(*p_)) ++p_;
  }
  void skip_to_next_line() {
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    if (p_ < end_ && *p_ == '\r') {
      ++p_;
      if (p_ < end_ && *p_ == '\n') ++p_;
    } else if (p_ < end_) {
      ++p_;
    }
  }
  // The current line as it is in the file, for messages.
  std::string line_text() const {
    const char* e = line_begin_;
    while (e < end_ && *e != '\n' && *e != '\r') ++e;
    return std::string(line_begin_, e);
  }
  std::string where() const { return cat(name_, ":", line_, ": "); }
  // The token at p_ (up to a blank or the line's end).
  std::string_view token() const {
    const char* e = p_;
    while (e < end_ && !blank(*e) && *e != '\n' && *e != '\r') ++e;
    return {p_, static_cast<size_t>(e - p_)};
  }

  void statement() {
    skip_blanks();
    if (at_line_end() || *p_ == '#') return;
    const std::string_view keyword = token();
    p_ += keyword.size();
    // A keyword needs a blank after it ("v" alone on a line is skipped, as every OBJ reader does).
    if (p_ == end_ || !blank(*p_)) return;
    if (keyword == "v") {
      vertex();
    } else if (keyword == "f") {
      face();
    } else if (keyword == "g") {
      group();
    } else if (keyword == "o") {
      ++p_;
      const char* e = p_;
      while (e < end_ && *e != '\n' && *e != '\r') ++e;
      set_name(std::string(p_, e));
      p_ = e;
    }
  }

  void vertex() {
    if (static_cast<std::int64_t>(soup_.positions.size()) >= limits::kMaxVertices) refuse_vertex_count(where(), std::nullopt);
    const size_t number = soup_.positions.size() + 1;
    Eigen::Vector3d position;
    for (int k = 0; k < 3; ++k) {
      skip_blanks();
      const std::string_view t = token();
      double value = 0;
      if (t.empty() || !parse_double(t, value))
        throw Error(cat(where(), "vertex ", number, " needs three coordinates, found `", line_text(), "`; write it as `v x y z`"));
      if (!std::isfinite(value))
        throw Error(cat(where(), "vertex ", number, " has a non-finite coordinate (`", line_text(),
                        "`); replace it with a real position or delete the vertex"));
      position[k] = value;
      p_ += t.size();
    }
    // A weight or a colour after x y z is not used.
    soup_.positions.push_back(position);
    soup_.position_line.push_back(line_);
  }

  // A number as strtod reads one (a leading '+' too), the whole token.
  static bool parse_double(std::string_view t, double& value) {
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (e - b > 1 && *b == '+' && b[1] != '-' && b[1] != '+') ++b;
    const auto [ptr, ec] = std::from_chars(b, e, value);
    if (ec == std::errc::result_out_of_range) {
      // Beyond the range of a double: strtod's answer (infinity, or zero and the denormals).
      const std::string copy(b, e);
      char* after = nullptr;
      value = std::strtod(copy.c_str(), &after);
      return after == copy.c_str() + copy.size();
    }
    return ec == std::errc() && ptr == e;
  }

  void face() {
    if (static_cast<std::int64_t>(soup_.n_polygons()) >= limits::kMaxTriangles) refuse_face_count(where(), std::nullopt);
    std::int64_t corners = 0;
    for (;;) {
      skip_blanks();
      if (at_line_end() || *p_ == '#') break;
      const std::string_view t = token();
      if (++corners > limits::kMaxPolygonCorners) refuse_polygon(where(), count_corners());
      soup_.corners.push_back(corner(t));
      p_ += t.size();
    }
    soup_.polygon_start.push_back(soup_.corners.size());
    soup_.polygon_line.push_back(line_);
    if (group_ < 0) group_ = group_index(current_name_);
    soup_.polygon_group.push_back(group_);
  }

  // All corners of the current face line, for the refusal of a polygon over the limit.
  std::int64_t count_corners() const {
    std::int64_t n = 0;
    const char* q = line_begin_;
    while (q < end_ && *q != '\n' && *q != '\r' && *q != '#') {
      if (!blank(*q) && (q == line_begin_ || blank(q[-1]))) ++n;
      ++q;
    }
    return n - 1;  // the `f`
  }

  // One face corner: `i`, `i/t`, `i//n` or `i/t/n`, 1-based, or negative counting back from the last
  // vertex read so far. Returns the 0-based vertex index (validation checks that it exists).
  int corner(std::string_view t) const {
    const char* b = t.data();
    const char* e = t.data() + t.size();
    const char* slash = std::find(b, e, '/');
    if (slash - b > 1 && *b == '+') ++b;
    long long index = 0;
    const auto [ptr, ec] = std::from_chars(b, slash, index);
    bool well_formed = ec == std::errc() && ptr == slash && b != slash;
    // What follows the vertex index, the texture and normal indices, is not used but must be numbers.
    for (const char* q = slash; well_formed && q < e; ++q) well_formed = *q == '/' || *q == '-' || (*q >= '0' && *q <= '9');
    if (!well_formed || std::count(slash, e, '/') > 2)
      throw Error(cat(where(), "face corner `", t, "` is not a vertex index; write a face as `f 1 2 3` (1-based vertex "
                      "indices, each optionally followed by /texture/normal indices)"));
    if (index == 0)
      throw Error(cat(where(), "face corner `", t, "` refers to vertex 0, but OBJ vertex indices start at 1 (negative ones "
                      "count back from the last vertex); fix the index"));
    const long long n = static_cast<long long>(soup_.positions.size());
    if (index < 0 && n + index < 0)
      throw Error(cat(where(), "face corner `", t, "` counts back ", -index, " vertices, but only ", n,
                      " come before this line; fix the index"));
    const long long v = index > 0 ? index - 1 : n + index;
    if (v >= limits::kMaxVertices)
      throw Error(cat(where(), "face corner `", t, "` refers to vertex ", v + 1, ", but Metamorph reads meshes of up to ",
                      limits::kMaxVertices, " vertices (see docs/limits.md); fix the index"));
    return static_cast<int>(v);
  }

  void group() {
    std::string joined;
    for (;;) {
      skip_blanks();
      if (at_line_end()) break;
      const std::string_view t = token();
      if (!joined.empty()) joined += ' ';
      joined += t;
      p_ += t.size();
    }
    set_name(std::move(joined));
  }

  void set_name(std::string name) {
    current_name_ = std::move(name);
    group_ = -1;  // numbered by its first face
  }

  int group_index(const std::string& name) {
    for (size_t g = 0; g < raw_names_.size(); ++g)
      if (raw_names_[g] == name) return static_cast<int>(g);
    raw_names_.push_back(name);
    return static_cast<int>(raw_names_.size()) - 1;
  }

  // The names as groups: unnamed faces become "ungrouped" or `stem`, and equal names one group.
  void name_groups(const std::string& stem) {
    const bool any_named = std::any_of(raw_names_.begin(), raw_names_.end(), [](const auto& n) { return !n.empty(); });
    std::vector<int> final_index(raw_names_.size());
    for (size_t g = 0; g < raw_names_.size(); ++g) {
      const std::string name = raw_names_[g].empty() ? (any_named ? std::string("ungrouped") : stem) : raw_names_[g];
      const auto it = std::find(soup_.group_names.begin(), soup_.group_names.end(), name);
      final_index[g] = static_cast<int>(it - soup_.group_names.begin());
      if (it == soup_.group_names.end()) soup_.group_names.push_back(name);
    }
    if (soup_.group_names.size() != raw_names_.size())
      for (int& g : soup_.polygon_group) g = final_index[g];
  }

  const char* p_;
  const char* end_;
  const char* line_begin_ = nullptr;
  const std::string& name_;
  int line_ = 0;
  PolygonSoup soup_;
  std::string current_name_;
  int group_ = -1;  // the group of current_name_, -1 before its first face
  std::vector<std::string> raw_names_;
};

PolygonSoup read_obj(std::string_view text, const std::string& name, const std::string& stem) {
  return ObjReader(text, name).read(stem);
}

// ASCII OFF (Geomview): an optional keyword line ([ST][C][N]OFF), the counts "vertices faces edges",
// one vertex per line (x y z first; normals, colours or texture coordinates after them are
// ignored), one face per line ("n i_1 ... i_n", 0-based, then an optional colour). `#` starts a
// comment. Every count is checked against the lines actually present before anything is stored.
PolygonSoup read_off(std::string_view text, const std::string& name, const std::string& stem) {
  struct Line {
    int number;
    std::string_view text;
  };
  std::vector<Line> lines;  // the non-empty lines, comments removed
  {
    size_t pos = 0;
    int number = 0;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++number;
      if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
      const size_t first = line.find_first_not_of(" \t\r\f\v");
      if (first == std::string_view::npos) continue;
      lines.push_back({number, line.substr(first)});
    }
  }
  auto where = [&](const Line& l) { return cat(name, ":", l.number, ": "); };
  // Splits a line into whitespace-separated tokens.
  auto tokens = [](std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > start) out.push_back(line.substr(start, i - start));
    }
    return out;
  };
  auto integer = [&](std::string_view token, const Line& l, const char* what) -> std::int64_t {
    const std::string s(token);
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0' || errno == ERANGE)
      throw Error(cat(where(l), "expected ", what, ", found `", s, "`"));
    return value;
  };
  if (lines.empty()) throw Error(cat(name, ": the file is empty; an OFF file starts with `OFF` and the element counts"));

  size_t next = 0;
  std::vector<std::string_view> counts = tokens(lines[0].text);
  const std::string_view keyword = counts.front();
  if (keyword.size() >= 3 && keyword.substr(keyword.size() - 3) == "OFF") {
    const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
    if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos)
      throw Error(cat(where(lines[0]), "`", std::string(keyword), "` is an OFF file of another dimension than 3; Metamorph reads 3D meshes"));
    if (prefix.find_first_not_of("STCN") != std::string_view::npos)
      throw Error(cat(where(lines[0]), "unknown OFF keyword `", std::string(keyword), "`"));
    if (counts.size() > 1 && counts[1] == "BINARY")
      throw Error(cat(where(lines[0]), "binary OFF files are not supported; save the mesh as ASCII OFF, OBJ or PLY"));
    counts.erase(counts.begin());
    if (counts.empty()) {
      if (lines.size() < 2) throw Error(cat(name, ": the OFF file ends after its keyword; the element counts are missing"));
      next = 1;
      counts = tokens(lines[1].text);
    }
  }
  const Line& count_line = lines[next++];
  if (counts.size() < 2)
    throw Error(cat(where(count_line), "expected the counts `vertices faces edges`, found `", std::string(count_line.text), "`"));
  const std::int64_t n_vertices = integer(counts[0], count_line, "the number of vertices");
  const std::int64_t n_faces = integer(counts[1], count_line, "the number of faces");
  if (n_vertices < 0 || n_faces < 0) throw Error(cat(where(count_line), "the element counts must not be negative"));
  if (n_vertices > limits::kMaxVertices) refuse_vertex_count(where(count_line), n_vertices);
  if (n_faces > limits::kMaxTriangles) refuse_face_count(where(count_line), n_faces);
  const std::int64_t available = static_cast<std::int64_t>(lines.size() - next);
  if (n_vertices + n_faces > available)
    throw Error(cat(where(count_line), "the header announces ", n_vertices, " vertices and ", n_faces, " faces, but only ",
                    available, " lines follow; the file is truncated or the counts are wrong"));

  PolygonSoup soup;
  soup.positions.reserve(static_cast<size_t>(n_vertices));
  soup.position_line.reserve(static_cast<size_t>(n_vertices));
  for (std::int64_t i = 0; i < n_vertices; ++i) {
    const Line& l = lines[next++];
    const auto t = tokens(l.text);
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      const std::string s = k < static_cast<int>(t.size()) ? std::string(t[k]) : std::string();
      char* end = nullptr;
      p[k] = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0')
        throw Error(cat(where(l), "vertex ", i + 1, " needs three coordinates, found `", std::string(l.text),
                        "`; write it as `x y z`"));
    }
    soup.positions.push_back(p);
    soup.position_line.push_back(l.number);
  }
  soup.polygon_start.reserve(static_cast<size_t>(n_faces) + 1);
  for (std::int64_t f = 0; f < n_faces; ++f) {
    const Line& l = lines[next++];
    const auto t = tokens(l.text);
    const std::int64_t n = integer(t[0], l, "the number of corners of a face");
    if (n > limits::kMaxPolygonCorners) refuse_polygon(where(l), n);
    if (n < 0 || n + 1 > static_cast<std::int64_t>(t.size()))
      throw Error(cat(where(l), "face ", f + 1, " announces ", n, " corners but lists ", t.size() - 1,
                      " vertex indices; write it as `n i_1 ... i_n`"));
    std::vector<int> poly;
    poly.reserve(static_cast<size_t>(n));
    for (std::int64_t k = 1; k <= n; ++k) {
      const std::int64_t v = integer(t[k], l, "a vertex index");
      // Out-of-range indices are refused by validation, which names the face; clamp what does not
      // fit an int so that the message still makes sense.
      poly.push_back(static_cast<int>(std::clamp<std::int64_t>(v, -1, std::numeric_limits<int>::max() - 1)));
    }
    soup.add_polygon(poly);
    soup.polygon_line.push_back(l.number);
    soup.polygon_group.push_back(0);
  }
  soup.group_names = {stem};
  return soup;
}

// An OpenMesh importer that records the raw polygons instead of building a mesh, so that
// non-manifold input reaches validation instead of being dropped with a console warning.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  SoupImporter(PolygonSoup& soup, std::string name) : soup_(soup), name_(std::move(name)) {}
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override { return add_vertex(OpenMesh::Vec3d(p)); }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    if (static_cast<std::int64_t>(soup_.positions.size()) >= limits::kMaxVertices)
      refuse_vertex_count(name_ + ": ", std::nullopt);
    soup_.positions.emplace_back(p[0], p[1], p[2]);
    return OpenMesh::VertexHandle(static_cast<int>(soup_.positions.size()) - 1);
  }
  OpenMesh::VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  OpenMesh::HalfedgeHandle add_edge(OpenMesh::VertexHandle, OpenMesh::VertexHandle) override { return OpenMesh::HalfedgeHandle(); }
  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    if (static_cast<std::int64_t>(soup_.n_polygons()) >= limits::kMaxTriangles)
      refuse_face_count(name_ + ": ", std::nullopt);
    if (static_cast<std::int64_t>(indices.size()) > limits::kMaxPolygonCorners)
      refuse_polygon(name_ + ": ", static_cast<std::int64_t>(indices.size()));
    for (auto v : indices) soup_.corners.push_back(v.idx());
    soup_.polygon_start.push_back(soup_.corners.size());
    soup_.polygon_group.push_back(0);
    return OpenMesh::FaceHandle(static_cast<int>(soup_.n_polygons()) - 1);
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
  size_t n_faces() const override { return soup_.n_polygons(); }
  size_t n_edges() const override { return 0; }

 private:
  PolygonSoup& soup_;
  std::string name_;  // for messages
};

// OpenMesh's binary STL reader trusts the triangle count of the header; refuse counts beyond the
// limit, or beyond what the file holds (50 bytes a triangle), before it runs.
void check_stl_header(std::string_view contents, const std::string& name) {
  if (contents.size() < 84) return;  // OpenMesh refuses it as unreadable
  std::uint32_t count = 0;
  std::memcpy(&count, contents.data() + 80, 4);  // little endian, as the format says (x86 and arm64 alike)
  if (count > limits::kMaxTriangles) refuse_face_count(name + ": ", count);
  const std::uint64_t need = 84 + 50ull * count;
  if (need > contents.size())
    throw Error(cat(name, ": the binary STL header announces ", count, " triangles (", need, " bytes), but the file has ",
                    contents.size(), " bytes; the file is truncated or not an STL file"));
}

// PLY (ASCII and binary, either byte order), read by Metamorph itself: OpenMesh's PLY reader trusts
// its input (a property before any element made it write through an empty list, a missing
// end_header made it read forever, a list count it could not parse made it append vertex handles
// until memory ran out). The header is checked against the grammar, every count against the limits
// and against what the file can hold, and every read against the end of the data.
struct PlyProperty {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // empty for a scalar
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  enum class Format { kAscii, kBinaryLittle, kBinaryBig } format = Format::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;  // first byte after the end_header line
  int data_line = 1;       // file line of that byte
};

int ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

PlyHeader parse_ply_header(std::string_view contents, const std::string& name) {
  auto fail = [&](int line, const std::string& what) {
    throw Error(cat(name, ":", line, ": ", what, "; the file is not a valid PLY file"));
  };
  PlyHeader h;
  size_t pos = 0;
  int number = 0;
  bool format = false;
  while (true) {
    if (pos >= contents.size()) fail(number, "the header has no `end_header` line");
    size_t end = contents.find('\n', pos);
    if (end == std::string_view::npos) end = contents.size();
    std::istringstream words{std::string(contents.substr(pos, end - pos))};
    pos = end + 1;
    ++number;
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (number == 1) {
      if (w.size() != 1 || w[0] != "ply") fail(1, "the first line must be `ply`");
      continue;
    }
    if (w.empty()) fail(number, "an empty header line");
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      if (w.size() != 1 || !format) fail(number, "`end_header` must follow the format line and stand alone");
      break;
    }
    if (w[0] == "format") {
      if (format || !h.elements.empty() || w.size() != 3 || w[2] != "1.0") fail(number, "expected one `format <kind> 1.0` line before the elements");
      if (w[1] == "ascii") h.format = PlyHeader::Format::kAscii;
      else if (w[1] == "binary_little_endian") h.format = PlyHeader::Format::kBinaryLittle;
      else if (w[1] == "binary_big_endian") h.format = PlyHeader::Format::kBinaryBig;
      else fail(number, cat("unknown format `", w[1], "` (ascii, binary_little_endian or binary_big_endian)"));
      format = true;
    } else if (w[0] == "element") {
      std::uint64_t count = 0;
      size_t used = 0;
      try {
        if (w.size() == 3 && !w[2].empty() && w[2][0] != '-') count = std::stoull(w[2], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (!format || w.size() != 3 || used != w[2].size()) fail(number, "expected `element <name> <count>` after the format line");
      h.elements.push_back({w[1], count, {}});
    } else if (w[0] == "property") {
      if (h.elements.empty()) fail(number, "a property before any element");
      if (w.size() == 3 && ply_type_size(w[1]) > 0) {
        h.elements.back().properties.push_back({w[2], w[1], ""});
      } else if (w.size() == 5 && w[1] == "list" && ply_type_size(w[2]) > 0 && ply_type_size(w[3]) > 0 && w[2] != "float" &&
                 w[2] != "float32" && w[2] != "double" && w[2] != "float64") {
        h.elements.back().properties.push_back({w[4], w[3], w[2]});
      } else {
        fail(number, "expected `property <type> <name>` or `property list <integer type> <type> <name>`");
      }
    } else {
      fail(number, cat("unknown header line `", w[0], "`"));
    }
  }
  h.data_offset = std::min(pos, contents.size());
  h.data_line = number + 1;
  const std::uint64_t data_bytes = contents.size() - h.data_offset;
  for (const auto& e : h.elements) {
    const auto announced = static_cast<std::int64_t>(std::min<std::uint64_t>(e.count, std::numeric_limits<std::int64_t>::max()));
    if (e.name == "vertex" && announced > limits::kMaxVertices) refuse_vertex_count(name + ": ", announced);
    if (e.name == "face" && announced > limits::kMaxTriangles) refuse_face_count(name + ": ", announced);
    if (e.count > data_bytes)
      throw Error(cat(name, ": the PLY header announces ", e.count, " elements `", e.name, "`, but only ", data_bytes,
                      " bytes follow the header; the file is truncated or the counts are wrong"));
  }
  return h;
}

// The values of a PLY body, one at a time, as doubles.
class PlyValues {
 public:
  PlyValues(std::string_view contents, const PlyHeader& h, const std::string& name)
      : data_(contents.substr(h.data_offset)), format_(h.format), name_(name), line_(h.data_line) {}

  // The next value of type `type`; throws at the end of the data or on a token that is no number.
  double next(const std::string& type) {
    if (format_ == PlyHeader::Format::kAscii) return next_token();
    const int size = ply_type_size(type);
    if (pos_ + size > data_.size()) truncated();
    unsigned char b[8];
    for (int k = 0; k < size; ++k) b[k] = static_cast<unsigned char>(data_[pos_ + (format_ == PlyHeader::Format::kBinaryBig ? size - 1 - k : k)]);
    pos_ += size;  // b now holds the value little-endian
    std::uint64_t u = 0;
    for (int k = size - 1; k >= 0; --k) u = (u << 8) | b[k];
    if (type == "float" || type == "float32") {
      float f;
      const auto u32 = static_cast<std::uint32_t>(u);
      std::memcpy(&f, &u32, 4);
      return f;
    }
    if (type == "double" || type == "float64") {
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
    const bool is_signed = type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" || type == "int32";
    if (!is_signed) return static_cast<double>(u);
    const int bits = 8 * size;
    const std::int64_t v = (u >> (bits - 1)) & 1 ? static_cast<std::int64_t>(u) - (std::int64_t{1} << bits) : static_cast<std::int64_t>(u);
    return static_cast<double>(v);
  }
  int line() const { return format_ == PlyHeader::Format::kAscii ? line_ : 0; }
  std::string where() const { return line() > 0 ? cat(name_, ":", line_, ": ") : name_ + ": "; }

 private:
  [[noreturn]] void truncated() const {
    throw Error(cat(where(), "the data ends before the elements the header announces; the file is truncated"));
  }
  double next_token() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) line_ += data_[pos_++] == '\n';
    if (pos_ >= data_.size()) truncated();
    const size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    const std::string token(data_.substr(start, pos_ - start));
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') throw Error(cat(where(), "expected a number, found `", token.substr(0, 40), "`"));
    return v;
  }

  std::string_view data_;
  PlyHeader::Format format_;
  const std::string& name_;
  size_t pos_ = 0;
  int line_;
};

PolygonSoup read_ply(std::string_view contents, const std::string& name, const std::string& stem) {
  const PlyHeader h = parse_ply_header(contents, name);
  PlyValues values(contents, h, name);
  PolygonSoup soup;
  bool have_vertices = false, have_faces = false;
  for (const auto& e : h.elements) {
    int x = -1, y = -1, z = -1, indices = -1;
    for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
      const auto& p = e.properties[k];
      if (p.count_type.empty()) {
        if (p.name == "x") x = k;
        if (p.name == "y") y = k;
        if (p.name == "z") z = k;
      } else if (p.name == "vertex_indices" || p.name == "vertex_index") {
        indices = k;
      }
    }
    const bool vertices = e.name == "vertex" && !have_vertices;
    const bool faces = e.name == "face" && !have_faces;
    if (vertices && (x < 0 || y < 0 || z < 0))
      throw Error(cat(name, ": the PLY vertex element has no x, y and z properties"));
    if (faces && indices < 0) throw Error(cat(name, ": the PLY face element has no vertex_indices list"));
    have_vertices |= vertices;
    have_faces |= faces;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      Eigen::Vector3d position = Eigen::Vector3d::Zero();
      std::vector<int> polygon;
      const int line = values.line();
      for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
        const auto& p = e.properties[k];
        if (p.count_type.empty()) {
          const double v = values.next(p.type);
          if (vertices && (k == x || k == y || k == z)) position[k == x ? 0 : k == y ? 1 : 2] = v;
          continue;
        }
        const double count = values.next(p.count_type);
        if (!(count >= 0 && count == std::floor(count)))
          throw Error(cat(values.where(), "a list of ", e.name, " ", i + 1, " has the count ", count));
        // A count past what an int64 holds is refused without converting it (the conversion would
        // be undefined); any other list is read item by item, each read checking the end.
        constexpr double kHuge = 9.0e18;
        if (faces && k == indices && count > static_cast<double>(limits::kMaxPolygonCorners))
          refuse_polygon(values.where(), count < kHuge ? std::optional<std::int64_t>(static_cast<std::int64_t>(count)) : std::nullopt);
        if (!(count < kHuge))
          throw Error(cat(values.where(), "a list of ", e.name, " ", i + 1, " has the count ", count,
                          ", more than the file can hold; the file is damaged"));
        for (std::uint64_t c = 0; c < static_cast<std::uint64_t>(count); ++c) {  // each read checks the end
          const double v = values.next(p.type);
          if (faces && k == indices)
            polygon.push_back(v == std::floor(v) && v >= -1 && v < std::numeric_limits<int>::max() ? static_cast<int>(v) : -1);
        }
      }
      if (vertices) {
        soup.positions.push_back(position);
        soup.position_line.push_back(line);
      }
      if (faces) {
        soup.add_polygon(polygon);
        soup.polygon_line.push_back(line);
        soup.polygon_group.push_back(0);
      }
    }
  }
  soup.group_names = {stem};
  return soup;
}

// STL through OpenMesh (after check_stl_header for binary files). OpenMesh decides binary vs ASCII
// from the options it is given, so we decide: ASCII if the file starts with "solid" and has facets;
// some binary exporters also start with "solid", hence the binary retry.
PolygonSoup read_stl(std::string_view contents, const std::string& name, const std::string& stem) {
  PolygonSoup soup;
  SoupImporter importer(soup, name);
  const bool ascii = contents.substr(0, 5) == "solid" && contents.find("facet") != std::string_view::npos;
  OpenMesh::IO::Options options;
  struct Quiet {  // OpenMesh's console messages are replaced by ours
    Quiet() {
      omerr().disable();
      omlog().disable();
      omout().disable();
    }
    ~Quiet() {
      omerr().enable();
      omlog().enable();
      omout().enable();
    }
  } quiet;
  bool ok = false;
  try {
    if (ascii) {
      std::istringstream stream{std::string(contents)};
      ok = OpenMesh::IO::IOManager().read(stream, "stla", importer, options);
    }
    if (!ok) {
      soup = PolygonSoup();
      check_stl_header(contents, name);
      options += OpenMesh::IO::Options::Binary;
      std::istringstream stream{std::string(contents)};
      ok = OpenMesh::IO::IOManager().read(stream, "stlb", importer, options);
    }
  } catch (const Error&) {
    throw;  // a limit of our own, with its message
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok)
    throw Error(cat(name, ": not a readable STL file (OpenMesh could not parse it); check that it is an ASCII STL "
                          "starting with `solid` or a binary STL whose triangle count matches its size"));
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

namespace {

PolygonSoup read_soup(std::string_view contents, MeshFormat format, const std::string& display_name) {
  if (contents.size() > kMaxFileBytes)
    throw Error(cat(display_name, ": the mesh is ", contents.size() >> 20, " MiB; Metamorph reads meshes up to ",
                    kMaxFileBytes >> 20, " MiB (see docs/limits.md). Decimate the mesh first"));
  std::string stem = std::filesystem::path(display_name).stem().string();
  if (stem.empty()) stem = "mesh";
  switch (format) {
    case MeshFormat::kObj: return read_obj(contents, display_name, stem);
    case MeshFormat::kOff: return read_off(contents, display_name, stem);
    case MeshFormat::kPly: return read_ply(contents, display_name, stem);
    case MeshFormat::kStl: return read_stl(contents, display_name, stem);
  }
  MM_ASSERT(false, "unknown mesh format");
  return {};
}

}  // namespace

LoadedMesh load_mesh_from_memory(std::string_view contents, MeshFormat format, const std::string& display_name) {
  LoadedMesh mesh = validate_and_build(read_soup(contents, format, display_name), display_name);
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
  // One read of the announced size (a character at a time through istreambuf_iterator was a seventh
  // of the loading time), then whatever follows if the file grew meanwhile.
  std::string contents;
  if (!ec) {
    contents.resize(size);
    in.read(contents.data(), static_cast<std::streamsize>(size));
    contents.resize(static_cast<size_t>(in.gcount()));
  }
  if (!in.bad()) {
    in.clear();
    contents.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) throw Error(cat(path.string(), ": read error"));
  PolygonSoup soup = read_soup(contents, format, name);
  std::string().swap(contents);  // the text's memory back before validation allocates its own
  LoadedMesh mesh = validate_and_build(std::move(soup), name);
  mesh.path = path.string();
  return mesh;
}

namespace {

// OBJ text written in pieces of about 64 KiB to `sink` (a callable taking a std::string_view), so a
// large frame never exists as one string. Numbers as `%.17g` (std::to_chars, the same digits as the
// stream with setprecision(17) this replaced, without its per-number cost).
template <typename Sink, typename Position>
void write_obj_text(Sink&& sink, const TriMesh& mesh, Position&& position, const std::vector<std::string>& group_names,
                    const std::vector<int>& face_group, const std::string& header_comment) {
  std::string buffer;
  buffer.reserve(1 << 17);
  auto flush_if_full = [&] {
    if (buffer.size() >= (1 << 16)) {
      sink(std::string_view(buffer));
      buffer.clear();
    }
  };
  char number[64];
  auto append_double = [&](double x) {
    const auto r = std::to_chars(number, number + sizeof number, x, std::chars_format::general, 17);
    buffer.append(number, r.ptr);
  };
  auto append_int = [&](int x) {
    const auto r = std::to_chars(number, number + sizeof number, x);
    buffer.append(number, r.ptr);
  };
  // Every line of the comment (as std::getline splits it) as "# line".
  for (size_t pos = 0; pos < header_comment.size();) {
    size_t end = header_comment.find('\n', pos);
    if (end == std::string::npos) end = header_comment.size();
    buffer.append("# ").append(header_comment, pos, end - pos).append("\n");
    pos = end + 1;
  }
  for (auto v : mesh.vertices()) {
    const auto& p = position(v.idx());
    buffer.append("v ");
    append_double(p[0]);
    buffer.push_back(' ');
    append_double(p[1]);
    buffer.push_back(' ');
    append_double(p[2]);
    buffer.push_back('\n');
    flush_if_full();
  }
  // Faces by group (faces without a valid group last, as "ungrouped"), each group in face order:
  // a counting sort instead of a list per group.
  const size_t n_groups = group_names.size() + 1;
  std::vector<size_t> start(n_groups + 1, 0);
  std::vector<int> group_of(mesh.n_faces());
  for (auto f : mesh.faces()) {
    const int g = f.idx() < static_cast<int>(face_group.size()) ? face_group[f.idx()] : -1;
    group_of[f.idx()] = g >= 0 && g < static_cast<int>(group_names.size()) ? g : static_cast<int>(group_names.size());
    ++start[group_of[f.idx()] + 1];
  }
  for (size_t g = 0; g < n_groups; ++g) start[g + 1] += start[g];
  std::vector<int> order(mesh.n_faces());
  {
    std::vector<size_t> fill(start.begin(), start.end() - 1);
    for (size_t f = 0; f < group_of.size(); ++f) order[fill[group_of[f]]++] = static_cast<int>(f);
  }
  for (size_t g = 0; g < n_groups; ++g) {
    if (start[g] == start[g + 1]) continue;
    buffer.append("g ").append(g < group_names.size() ? group_names[g] : std::string("ungrouped")).append("\n");
    for (size_t i = start[g]; i < start[g + 1]; ++i) {
      buffer.push_back('f');
      for (auto v : mesh.fv_range(mesh.face_handle(order[i]))) {
        buffer.push_back(' ');
        append_int(v.idx() + 1);
      }
      buffer.push_back('\n');
      flush_if_full();
    }
  }
  if (!buffer.empty()) sink(std::string_view(buffer));
}

}  // namespace

std::string obj_text(const TriMesh& mesh, const std::vector<std::string>& group_names, const std::vector<int>& face_group,
                     const std::string& header_comment) {
  std::string text;
  write_obj_text([&](std::string_view piece) { text.append(piece); }, mesh,
                 [&](int v) { return mesh.point(mesh.vertex_handle(v)); }, group_names, face_group, header_comment);
  return text;
}

void write_obj(const std::filesystem::path& path, const TriMesh& mesh, const std::vector<std::string>& group_names,
               const std::vector<int>& face_group, const std::string& header_comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(cat(path.string(), ": cannot be opened for writing"));
  write_obj_text([&](std::string_view piece) { out.write(piece.data(), static_cast<std::streamsize>(piece.size())); }, mesh,
                 [&](int v) { return mesh.point(mesh.vertex_handle(v)); }, group_names, face_group, header_comment);
  if (!out) throw Error(cat(path.string(), ": write failed (disk full?)"));
}

void write_obj(const std::filesystem::path& path, const TriMesh& connectivity, std::span<const Eigen::Vector3d> positions,
               const std::vector<std::string>& group_names, const std::vector<int>& face_group,
               const std::string& header_comment) {
  MM_ASSERT(positions.size() == connectivity.n_vertices(), "frame positions do not match the mesh's vertices");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(cat(path.string(), ": cannot be opened for writing"));
  write_obj_text([&](std::string_view piece) { out.write(piece.data(), static_cast<std::streamsize>(piece.size())); },
                 connectivity, [&](int v) -> const Eigen::Vector3d& { return positions[v]; }, group_names, face_group,
                 header_comment);
  if (!out) throw Error(cat(path.string(), ": write failed (disk full?)"));
}

}  // namespace mm
