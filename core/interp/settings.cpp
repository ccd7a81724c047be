#include "core/interp/settings.h"

#include <algorithm>
#include <cmath>

#include "core/base/error.h"
#include "core/project/json_reader.h"
#include "core/project/project.h"

namespace mm {

using nlohmann::json;

const char* method_name(InterpolationMethod m) {
  switch (m) {
    case InterpolationMethod::kSkeleton:
      return "skeleton";
    case InterpolationMethod::kLinear:
      return "linear";
    case InterpolationMethod::kGradient:
      return "gradient";
  }
  return "?";
}
const char* binding_name(BindingKind b) {
  switch (b) {
    case BindingKind::kSingle: return "single";
    case BindingKind::kDouble: return "double";
    case BindingKind::kSmooth: return "smooth";
  }
  return "double";
}
const char* blend_name(BlendMode b) {
  switch (b) {
    case BlendMode::kNone: return "none";
    case BlendMode::kTopology: return "topology";
    case BlendMode::kDistance: return "distance";
  }
  return "none";
}

double TimeWarp::operator()(double t) const {
  t = std::clamp(t, 0.0, 1.0);
  if (!curve.empty()) {
    // Built per call: warps are evaluated once per frame per component.
    std::vector<double> ts, fs;
    for (const auto& p : curve) {
      ts.push_back(p.x());
      fs.push_back(p.y());
    }
    return std::clamp(ScalarCurve(std::move(ts), std::move(fs), CurveKind::kSpline)(t), 0.0, 1.0);
  }
  if (ease_in == 0 && ease_out == 0) return t;
  if (t == 0.0 || t == 1.0) return t;
  const double m0 = 1.0 - ease_in, m1 = 1.0 - ease_out;
  const double t2 = t * t, t3 = t2 * t;
  return std::clamp((t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) + (t3 - t2) * m1, 0.0, 1.0);
}

void check_time_warp(const TimeWarp& w) {
  if (!(w.ease_in >= 0 && w.ease_in <= 1)) throw Error(cat("ease_in must be in [0, 1]; found ", w.ease_in));
  if (!(w.ease_out >= 0 && w.ease_out <= 1)) throw Error(cat("ease_out must be in [0, 1]; found ", w.ease_out));
  if (w.curve.empty()) return;
  if (w.curve.size() < 2) throw Error("a time-warp curve needs at least the points (0, 0) and (1, 1)");
  if (w.curve.front() != Eigen::Vector2d(0, 0) || w.curve.back() != Eigen::Vector2d(1, 1))
    throw Error("a time-warp curve starts at (0, 0) and ends at (1, 1), so that the morph starts at the source and ends at the target");
  for (size_t i = 0; i < w.curve.size(); ++i) {
    if (!w.curve[i].allFinite() || w.curve[i].y() < 0 || w.curve[i].y() > 1)
      throw Error(cat("time-warp point ", i, ": f must be a number in [0, 1]"));
    if (i > 0 && !(w.curve[i].x() > w.curve[i - 1].x()))
      throw Error(cat("time-warp point ", i, ": t must increase from point to point"));
  }
}

namespace {

TimeWarp read_warp(const JsonReader& r) {
  r.keys({"ease_in", "ease_out", "curve"});
  TimeWarp w;
  if (auto e = r.optional("ease_in")) w.ease_in = e->number();
  if (auto e = r.optional("ease_out")) w.ease_out = e->number();
  if (auto c = r.optional("curve")) {
    c->expect_array();
    for (size_t i = 0; i < c->size(); ++i) {
      auto p = c->index(i);
      p.expect_array();
      if (p.size() != 2) p.fail("a time-warp point is [t, f]");
      w.curve.emplace_back(p.index(0).number(), p.index(1).number());
    }
    if (w.ease_in != 0 || w.ease_out != 0) r.fail("a time warp is either an ease (ease_in, ease_out) or a curve, not both");
  }
  try {
    check_time_warp(w);
  } catch (const Error& e) {
    r.fail(e.what());
  }
  return w;
}

json warp_json(const TimeWarp& w) {
  if (!w.curve.empty()) {
    json points = json::array();
    for (const auto& p : w.curve) points.push_back({p.x(), p.y()});
    return {{"curve", points}};
  }
  return {{"ease_in", w.ease_in}, {"ease_out", w.ease_out}};
}

template <typename T>
T choose(const JsonReader& r, std::initializer_list<std::pair<const char*, T>> options) {
  const std::string s = r.string();
  std::string list;
  for (const auto& [name, value] : options) {
    if (s == name) return value;
    list += cat(list.empty() ? "" : ", ", "\"", name, "\"");
  }
  r.fail(cat("unknown value `", s, "`; use ", list));
}

std::vector<std::string> sorted_names(const JsonReader& r) {
  auto names = r.string_list();
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

InterpolationSettings interpolation_settings_from_json(const json& section, const std::string& file) {
  InterpolationSettings s;
  if (section.is_null()) return s;
  JsonReader r(section, file, "interpolation");
  r.keys({"method", "binding", "blend", "blend_hops", "blend_distance", "translation", "rotation", "fit_twist", "time_warp",
          "component_time_warps"});
  if (auto v = r.optional("method"))
    s.method = choose<InterpolationMethod>(*v, {{"skeleton", InterpolationMethod::kSkeleton}, {"linear", InterpolationMethod::kLinear}, {"gradient", InterpolationMethod::kGradient}});
  if (auto v = r.optional("binding"))
    s.binding = choose<BindingKind>(*v, {{"single", BindingKind::kSingle}, {"double", BindingKind::kDouble}, {"smooth", BindingKind::kSmooth}});
  if (auto v = r.optional("blend"))
    s.blend = choose<BlendMode>(*v, {{"topology", BlendMode::kTopology}, {"distance", BlendMode::kDistance}, {"none", BlendMode::kNone}});
  if (auto v = r.optional("blend_hops")) {
    s.blend_hops = v->integer();
    if (s.blend_hops < 1) v->fail("blend_hops is a number of edges, at least 1");
  }
  if (auto v = r.optional("blend_distance")) {
    s.blend_distance = v->number();
    if (!(s.blend_distance > 0)) v->fail("blend_distance is positive");
  }
  if (auto v = r.optional("translation"))
    s.translation = choose<CurveKind>(*v, {{"linear", CurveKind::kLinear}, {"spline", CurveKind::kSpline}});
  if (auto v = r.optional("rotation"))
    s.rotation = choose<CurveKind>(*v, {{"slerp", CurveKind::kLinear}, {"spline", CurveKind::kSpline}});
  if (auto v = r.optional("fit_twist")) s.fit_twist = v->boolean();
  if (auto v = r.optional("time_warp")) s.time_warp = read_warp(*v);
  if (auto list = r.optional("component_time_warps")) {
    list->expect_array();
    for (size_t i = 0; i < list->size(); ++i) {
      auto item = list->index(i);
      item.keys({"bone", "warp"});
      ComponentTimeWarp cw;
      auto bone = item.at("bone");
      bone.keys({"source", "target"});
      if (auto src = bone.optional("source")) cw.bone.source = sorted_names(*src);
      if (auto tgt = bone.optional("target")) cw.bone.target = sorted_names(*tgt);
      if (cw.bone.source.empty() && cw.bone.target.empty()) bone.fail("a meta-bone names at least one component");
      cw.warp = read_warp(item.at("warp"));
      for (const auto& other : s.component_time_warps)
        if (other.bone == cw.bone) item.fail(cat("a second time warp for meta-bone ", describe(cw.bone)));
      s.component_time_warps.push_back(std::move(cw));
    }
  }
  return s;
}

json interpolation_settings_to_json(const InterpolationSettings& s) {
  if (s == InterpolationSettings{}) return nullptr;
  json j = {{"method", method_name(s.method)},
            {"binding", binding_name(s.binding)},
            {"blend", blend_name(s.blend)},
            {"blend_hops", s.blend_hops},
            {"blend_distance", s.blend_distance},
            {"translation", s.translation == CurveKind::kLinear ? "linear" : "spline"},
            {"rotation", s.rotation == CurveKind::kLinear ? "slerp" : "spline"},
            {"fit_twist", s.fit_twist},
            {"time_warp", warp_json(s.time_warp)}};
  json list = json::array();
  for (const auto& cw : s.component_time_warps)
    list.push_back({{"bone", {{"source", cw.bone.source}, {"target", cw.bone.target}}}, {"warp", warp_json(cw.warp)}});
  j["component_time_warps"] = list;
  return j;
}

InterpolationSettings interpolation_settings(const Project& project, const std::string& file) {
  return interpolation_settings_from_json(project.interpolation, file);
}

}  // namespace mm
