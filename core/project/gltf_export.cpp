#include "core/project/gltf_export.h"

// libtinygltf carries the implementation; images are neither written nor read here.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "core/base/error.h"

namespace mm {

namespace {

// Appends `bytes` to the buffer at a 4-byte boundary; returns the offset.
size_t append(std::vector<unsigned char>& buffer, const void* bytes, size_t n) {
  while (buffer.size() % 4) buffer.push_back(0);
  const size_t offset = buffer.size();
  const auto* p = static_cast<const unsigned char*>(bytes);
  buffer.insert(buffer.end(), p, p + n);
  return offset;
}

int add_view(tinygltf::Model& model, size_t offset, size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, size_t offset, int component, size_t count, int type,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = offset;
  a.componentType = component;
  a.count = count;
  a.type = type;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

void bounds(const std::vector<float>& xyz, std::vector<double>& lo, std::vector<double>& hi) {
  lo.assign(3, std::numeric_limits<double>::infinity());
  hi.assign(3, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < xyz.size(); ++i) {
    lo[i % 3] = std::min<double>(lo[i % 3], xyz[i]);
    hi[i % 3] = std::max<double>(hi[i % 3], xyz[i]);
  }
  if (xyz.empty()) lo = hi = {0, 0, 0};
}

void check_animation(const MorphAnimation& a) {
  if (a.frames.size() < 2) throw Error("a glTF morph needs at least 2 frames (the source and the target)");
  if (a.times.size() != a.frames.size())
    throw Error(cat("a glTF morph needs one time per frame (", a.frames.size(), " frames, ", a.times.size(), " times)"));
  const size_t n = a.n_vertices();
  if (n == 0 || a.triangles.empty()) throw Error("the morph has no vertices or no triangles to export");
  for (size_t i = 0; i < a.frames.size(); ++i) {
    if (a.frames[i].size() != n)
      throw Error(cat("frame ", i, " has ", a.frames[i].size(), " vertices, frame 0 has ", n));
    if (i > 0 && !(a.times[i] > a.times[i - 1])) throw Error(cat("frame times must increase (frame ", i, ")"));
    for (const auto& p : a.frames[i])
      if (!p.allFinite()) throw Error(cat("frame ", i, " has a vertex that is not finite"));
  }
  if (a.face_group.size() != a.triangles.size())
    throw Error(cat("face_group has ", a.face_group.size(), " entries for ", a.triangles.size(), " triangles"));
  for (const auto& t : a.triangles)
    for (int v : t)
      if (v < 0 || static_cast<size_t>(v) >= n) throw Error(cat("a triangle names vertex ", v, " of ", n));
  for (int g : a.face_group)
    if (g < 0 || static_cast<size_t>(g) >= a.group_names.size())
      throw Error(cat("a triangle names group ", g, " of ", a.group_names.size()));
}

tinygltf::Value string_array(const std::vector<std::string>& names) {
  tinygltf::Value::Array array;
  for (const auto& s : names) array.emplace_back(s);
  return tinygltf::Value(std::move(array));
}

std::string frame_name(size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04zu", i);
  return name;
}

}  // namespace

std::string glb_bytes(const MorphAnimation& a) {
  check_animation(a);
  const size_t n = a.n_vertices(), n_targets = a.frames.size() - 1;
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Metamorph";
  std::vector<unsigned char> data;

  // Base positions (frame 0).
  std::vector<float> base(n * 3);
  for (size_t v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c) base[v * 3 + c] = static_cast<float>(a.frames[0][v][c]);
  std::vector<double> lo, hi;
  bounds(base, lo, hi);
  const int base_view = add_view(model, append(data, base.data(), base.size() * 4), base.size() * 4,
                                 TINYGLTF_TARGET_ARRAY_BUFFER);
  const int base_accessor =
      add_accessor(model, base_view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3, lo, hi);

  // Morph targets: frame k as a displacement from the float base, so base + displacement rounds to
  // the float nearest frame k.
  std::vector<float> displacement(n * 3 * n_targets);
  for (size_t k = 0; k < n_targets; ++k)
    for (size_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c)
        displacement[(k * n + v) * 3 + c] = static_cast<float>(a.frames[k + 1][v][c] - double(base[v * 3 + c]));
  const int target_view = add_view(model, append(data, displacement.data(), displacement.size() * 4),
                                   displacement.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<int> target_accessors;
  for (size_t k = 0; k < n_targets; ++k) {
    std::vector<float> part(displacement.begin() + static_cast<long>(k * n * 3),
                            displacement.begin() + static_cast<long>((k + 1) * n * 3));
    bounds(part, lo, hi);
    target_accessors.push_back(
        add_accessor(model, target_view, k * n * 12, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3, lo, hi));
  }

  // Indices, grouped by meta-component.
  std::vector<std::vector<std::uint32_t>> by_group(a.group_names.size());
  for (size_t f = 0; f < a.triangles.size(); ++f)
    for (int v : a.triangles[f]) by_group[a.face_group[f]].push_back(static_cast<std::uint32_t>(v));
  std::vector<std::uint32_t> indices;
  std::vector<std::pair<size_t, size_t>> ranges(by_group.size());  // offset (bytes in the view), count
  for (size_t g = 0; g < by_group.size(); ++g) {
    ranges[g] = {indices.size() * 4, by_group[g].size()};
    indices.insert(indices.end(), by_group[g].begin(), by_group[g].end());
  }
  const int index_view = add_view(model, append(data, indices.data(), indices.size() * 4), indices.size() * 4,
                                  TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

  tinygltf::Mesh mesh;
  mesh.name = a.name;
  std::vector<std::string> names;
  for (size_t k = 1; k < a.frames.size(); ++k) names.push_back(frame_name(k));
  mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", string_array(names)}});
  mesh.weights.assign(n_targets, 0.0);
  for (size_t g = 0; g < by_group.size(); ++g) {
    if (by_group[g].empty()) continue;
    tinygltf::Material material;
    material.name = a.group_names[g];
    const Colour c = g < a.group_colours.size() ? a.group_colours[g] : Colour{0.7f, 0.7f, 0.7f};
    material.pbrMetallicRoughness.baseColorFactor = {c[0], c[1], c[2], 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    model.materials.push_back(material);
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = static_cast<int>(model.materials.size()) - 1;
    primitive.attributes["POSITION"] = base_accessor;
    primitive.indices = add_accessor(model, index_view, ranges[g].first, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                     ranges[g].second, TINYGLTF_TYPE_SCALAR);
    for (int t : target_accessors) primitive.targets.push_back({{"POSITION", t}});
    primitive.extras = tinygltf::Value(tinygltf::Value::Object{{"component", tinygltf::Value(a.group_names[g])}});
    mesh.primitives.push_back(primitive);
  }
  model.meshes.push_back(mesh);

  // The weights animation.
  std::vector<float> times(a.times.begin(), a.times.end());
  std::vector<float> weights(a.frames.size() * n_targets, 0.0f);
  for (size_t k = 1; k < a.frames.size(); ++k) weights[k * n_targets + (k - 1)] = 1.0f;
  const int time_view = add_view(model, append(data, times.data(), times.size() * 4), times.size() * 4, 0);
  const int weight_view = add_view(model, append(data, weights.data(), weights.size() * 4), weights.size() * 4, 0);
  tinygltf::Animation animation;
  animation.name = "morph";
  tinygltf::AnimationSampler sampler;
  sampler.input = add_accessor(model, time_view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, times.size(), TINYGLTF_TYPE_SCALAR,
                               {times.front()}, {times.back()});
  sampler.output = add_accessor(model, weight_view, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, weights.size(),
                                TINYGLTF_TYPE_SCALAR);
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  animation.channels.push_back(channel);
  model.animations.push_back(animation);

  tinygltf::Buffer buffer;
  while (data.size() % 4) data.push_back(0);
  buffer.data = std::move(data);
  model.buffers.push_back(std::move(buffer));
  tinygltf::Node node;
  node.name = a.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = a.name;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true)) throw Error("tinygltf could not write the .glb");
  return out.str();
}

void write_glb(const std::filesystem::path& path, const MorphAnimation& animation) {
  write_file_atomically(path, glb_bytes(animation));
}

namespace {

// Reads accessor `index` as floats (FLOAT) or integers (UNSIGNED_INT/SHORT/BYTE), checking that it
// lies inside its view and buffer.
struct AccessorReader {
  const tinygltf::Model& model;
  const std::string& what;

  const tinygltf::Accessor& accessor(int index, const std::string& use) const {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
      throw Error(cat(what, ": ", use, " names accessor ", index, " of ", model.accessors.size()));
    const auto& a = model.accessors[index];
    if (a.sparse.isSparse) throw Error(cat(what, ": accessor ", index, " (", use, ") is sparse, which is not supported"));
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model.bufferViews.size())
      throw Error(cat(what, ": accessor ", index, " (", use, ") names buffer view ", a.bufferView));
    const auto& view = model.bufferViews[a.bufferView];
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size())
      throw Error(cat(what, ": buffer view ", a.bufferView, " names buffer ", view.buffer));
    if (view.byteOffset + view.byteLength > model.buffers[view.buffer].data.size())
      throw Error(cat(what, ": buffer view ", a.bufferView, " runs past the end of its buffer"));
    const int stride = a.ByteStride(view);
    const int element = tinygltf::GetComponentSizeInBytes(a.componentType) * tinygltf::GetNumComponentsInType(a.type);
    if (stride <= 0 || element <= 0) throw Error(cat(what, ": accessor ", index, " has an invalid type or stride"));
    if (a.count > 0 && a.byteOffset + (a.count - 1) * stride + element > view.byteLength)
      throw Error(cat(what, ": accessor ", index, " (", use, ") runs past the end of buffer view ", a.bufferView));
    return a;
  }

  const unsigned char* element(const tinygltf::Accessor& a, size_t i) const {
    const auto& view = model.bufferViews[a.bufferView];
    return model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset + i * a.ByteStride(view);
  }

  std::vector<float> floats(int index, int type, const std::string& use) const {
    const auto& a = accessor(index, use);
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.type != type)
      throw Error(cat(what, ": accessor ", index, " (", use, ") is not of float ", type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "SCALAR"));
    const int k = tinygltf::GetNumComponentsInType(type);
    std::vector<float> out(a.count * k);
    for (size_t i = 0; i < a.count; ++i) std::memcpy(out.data() + i * k, element(a, i), 4 * k);
    return out;
  }

  std::vector<std::uint32_t> indices(int index, const std::string& use) const {
    const auto& a = accessor(index, use);
    if (a.type != TINYGLTF_TYPE_SCALAR) throw Error(cat(what, ": indices accessor ", index, " is not SCALAR"));
    std::vector<std::uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = element(a, i);
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&out[i], p, 4); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t s; std::memcpy(&s, p, 2); out[i] = s; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = *p; break;
        default: throw Error(cat(what, ": indices accessor ", index, " has component type ", a.componentType));
      }
    }
    return out;
  }
};

}  // namespace

GlbContents read_glb_bytes(const std::string& bytes, const std::string& what) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  if (!loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                   static_cast<unsigned int>(bytes.size())))
    throw Error(cat(what, ": not a valid glTF binary (", err.empty() ? warn : err, ")"));
  GlbContents out;
  out.accessors = static_cast<int>(model.accessors.size());
  out.buffer_views = static_cast<int>(model.bufferViews.size());
  out.buffers = static_cast<int>(model.buffers.size());
  out.meshes = static_cast<int>(model.meshes.size());
  out.materials = static_cast<int>(model.materials.size());
  out.animations = static_cast<int>(model.animations.size());
  if (model.meshes.size() != 1) throw Error(cat(what, ": expected one mesh, found ", model.meshes.size()));
  const auto& mesh = model.meshes[0];
  if (mesh.primitives.empty()) throw Error(cat(what, ": the mesh has no primitives"));
  AccessorReader reader{model, what};
  MorphAnimation& anim = out.animation;
  anim.name = mesh.name;

  // The shared vertex set and targets.
  const auto& first = mesh.primitives[0];
  if (!first.attributes.count("POSITION")) throw Error(cat(what, ": primitive 0 has no POSITION"));
  const int position = first.attributes.at("POSITION");
  std::vector<int> targets;
  for (const auto& t : first.targets) {
    if (!t.count("POSITION")) throw Error(cat(what, ": a morph target has no POSITION"));
    targets.push_back(t.at("POSITION"));
  }
  out.morph_targets = static_cast<int>(targets.size());
  const auto base = reader.floats(position, TINYGLTF_TYPE_VEC3, "POSITION");
  const size_t n = base.size() / 3;
  auto require_bounds = [&](int index, const std::string& use) {
    const auto& a = model.accessors[index];
    if (a.minValues.size() != 3 || a.maxValues.size() != 3)
      throw Error(cat(what, ": ", use, " accessor ", index, " lacks min/max (required for POSITION)"));
  };
  require_bounds(position, "POSITION");
  std::vector<std::vector<float>> displacement;
  for (size_t k = 0; k < targets.size(); ++k) {
    displacement.push_back(reader.floats(targets[k], TINYGLTF_TYPE_VEC3, cat("morph target ", k)));
    require_bounds(targets[k], cat("morph target ", k));
    if (displacement.back().size() != base.size())
      throw Error(cat(what, ": morph target ", k, " has ", displacement.back().size() / 3, " vertices, POSITION ", n));
  }
  if (mesh.extras.IsObject() && mesh.extras.Has("targetNames")) {
    const auto& names = mesh.extras.Get("targetNames");
    for (size_t i = 0; i < names.ArrayLen(); ++i) out.target_names.push_back(names.Get(static_cast<int>(i)).Get<std::string>());
  }
  if (!out.target_names.empty() && out.target_names.size() != targets.size())
    throw Error(cat(what, ": mesh.extras.targetNames has ", out.target_names.size(), " names for ", targets.size(), " targets"));

  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const auto& prim = mesh.primitives[p];
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
      throw Error(cat(what, ": primitive ", p, " is not a triangle list"));
    if (!prim.attributes.count("POSITION") || prim.attributes.at("POSITION") != position)
      throw Error(cat(what, ": primitive ", p, " does not share the vertex set of primitive 0"));
    if (prim.targets.size() != targets.size())
      throw Error(cat(what, ": primitive ", p, " has ", prim.targets.size(), " morph targets, primitive 0 has ", targets.size()));
    for (size_t k = 0; k < targets.size(); ++k)
      if (!prim.targets[k].count("POSITION") || prim.targets[k].at("POSITION") != targets[k])
        throw Error(cat(what, ": primitive ", p, " morph target ", k, " differs from primitive 0's"));
    const auto idx = reader.indices(prim.indices, cat("primitive ", p, " indices"));
    if (idx.size() % 3) throw Error(cat(what, ": primitive ", p, " has ", idx.size(), " indices, not a multiple of 3"));
    for (auto i : idx)
      if (i >= n) throw Error(cat(what, ": primitive ", p, " names vertex ", i, " of ", n));
    std::string group = cat("primitive ", p);
    if (prim.extras.IsObject() && prim.extras.Has("component")) group = prim.extras.Get("component").Get<std::string>();
    anim.group_names.push_back(group);
    if (prim.material >= 0 && static_cast<size_t>(prim.material) < model.materials.size()) {
      const auto& c = model.materials[prim.material].pbrMetallicRoughness.baseColorFactor;
      anim.group_colours.push_back({float(c[0]), float(c[1]), float(c[2])});
    } else {
      anim.group_colours.push_back({0.7f, 0.7f, 0.7f});
    }
    for (size_t i = 0; i < idx.size(); i += 3) {
      anim.triangles.push_back({int(idx[i]), int(idx[i + 1]), int(idx[i + 2])});
      anim.face_group.push_back(static_cast<int>(p));
    }
  }
  out.primitives = static_cast<int>(mesh.primitives.size());

  // Frames at the key times of the weights animation.
  auto frame_from = [&](const float* w) {
    std::vector<Eigen::Vector3d> frame(n);
    for (size_t v = 0; v < n; ++v) {
      float p[3] = {base[v * 3], base[v * 3 + 1], base[v * 3 + 2]};
      for (size_t k = 0; k < targets.size(); ++k)
        if (w[k] != 0)
          for (int c = 0; c < 3; ++c) p[c] += w[k] * displacement[k][v * 3 + c];
      frame[v] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    return frame;
  };
  if (model.animations.empty()) {
    std::vector<float> zero(targets.size(), 0.0f);
    anim.frames.push_back(frame_from(zero.data()));
    anim.times.push_back(0);
    return out;
  }
  const auto& animation = model.animations[0];
  const tinygltf::AnimationChannel* weights_channel = nullptr;
  for (const auto& c : animation.channels)
    if (c.target_path == "weights") weights_channel = &c;
  if (!weights_channel) throw Error(cat(what, ": the animation has no weights channel"));
  if (weights_channel->target_node < 0 || static_cast<size_t>(weights_channel->target_node) >= model.nodes.size() ||
      model.nodes[weights_channel->target_node].mesh != 0)
    throw Error(cat(what, ": the weights channel does not target the mesh's node"));
  if (weights_channel->sampler < 0 || static_cast<size_t>(weights_channel->sampler) >= animation.samplers.size())
    throw Error(cat(what, ": the weights channel names sampler ", weights_channel->sampler));
  const auto& sampler = animation.samplers[weights_channel->sampler];
  const auto times = reader.floats(sampler.input, TINYGLTF_TYPE_SCALAR, "animation input");
  const auto weights = reader.floats(sampler.output, TINYGLTF_TYPE_SCALAR, "animation output");
  const size_t per_key = sampler.interpolation == "CUBICSPLINE" ? 3 * targets.size() : targets.size();
  if (weights.size() != times.size() * per_key)
    throw Error(cat(what, ": the animation has ", weights.size(), " weights for ", times.size(), " keys x ",
                    targets.size(), " targets"));
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1])) throw Error(cat(what, ": animation key times do not increase at key ", i));
  for (size_t i = 0; i < times.size(); ++i) {
    const float* w = weights.data() + i * per_key + (sampler.interpolation == "CUBICSPLINE" ? targets.size() : 0);
    anim.frames.push_back(frame_from(w));
    anim.times.push_back(times[i]);
  }
  return out;
}

GlbContents read_glb(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat(path.string(), ": cannot open the file"));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return read_glb_bytes(bytes, path.string());
}

}  // namespace mm
