#include "daasim/render/model.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "daasim/core/error.h"

namespace daasim::render {
namespace {

constexpr uint64_t kMaxFileBytes = 512ull << 20;
constexpr size_t kMaxTriangles = 4'000'000;
constexpr int kMaxNodeDepth = 64;

// Every problem found while reading one file becomes this, then a daasim::Error.
struct Bad {
  std::string problem;
};
[[noreturn]] void Fail(const std::string& problem) { throw Bad{problem}; }

int ComponentSize(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

// A checked view of one accessor's elements: every byte it will read lies inside its
// buffer view and buffer.
struct AccessorView {
  const unsigned char* base = nullptr;
  size_t stride = 0, count = 0;
  int component_type = 0, components = 0;
  bool normalized = false;

  double Get(size_t i, int c) const {
    const unsigned char* p =
        base + i * stride + static_cast<size_t>(c) * ComponentSize(component_type);
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? p[0] / 255.0 : p[0];
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const int8_t s = static_cast<int8_t>(p[0]);
        return normalized ? std::max(s / 127.0, -1.0) : s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? s / 65535.0 : s;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? std::max(s / 32767.0, -1.0) : s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t s;
        std::memcpy(&s, p, 4);
        return s;
      }
      case TINYGLTF_COMPONENT_TYPE_INT: {
        int32_t s;
        std::memcpy(&s, p, 4);
        return s;
      }
    }
    return 0;
  }
};

AccessorView CheckAccessor(const tinygltf::Model& m, int index, const std::string& what) {
  const std::string name = what + " accessor " + std::to_string(index);
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    Fail(what + " refers to accessor " + std::to_string(index) + ", but the file has " +
         std::to_string(m.accessors.size()));
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.sparse.isSparse) Fail(name + " is sparse (not supported)");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size()))
    Fail(name + " refers to bufferView " + std::to_string(a.bufferView) + ", but the file has " +
         std::to_string(m.bufferViews.size()));
  const tinygltf::BufferView& bv = m.bufferViews[a.bufferView];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size()))
    Fail("bufferView " + std::to_string(a.bufferView) + " refers to buffer " +
         std::to_string(bv.buffer) + ", but the file has " + std::to_string(m.buffers.size()));
  const tinygltf::Buffer& buf = m.buffers[bv.buffer];
  const uint64_t buf_size = buf.data.size();
  if (buf_size == 0) Fail("buffer " + std::to_string(bv.buffer) + " has no data (missing .bin?)");
  const uint64_t bv_off = bv.byteOffset, bv_len = bv.byteLength;
  if (bv_off > buf_size || bv_len > buf_size - bv_off)
    Fail("bufferView " + std::to_string(a.bufferView) + " (offset " + std::to_string(bv_off) +
         ", length " + std::to_string(bv_len) + ") exceeds buffer " + std::to_string(bv.buffer) +
         " of " + std::to_string(buf_size) + " bytes");
  const int csize = ComponentSize(a.componentType), ncomp = ComponentCount(a.type);
  if (csize == 0 || ncomp == 0) Fail(name + " has an invalid componentType or type");
  if (a.count == 0) Fail(name + " has count 0");
  const uint64_t elem = static_cast<uint64_t>(csize) * ncomp;
  const uint64_t stride = bv.byteStride == 0 ? elem : static_cast<uint64_t>(bv.byteStride);
  if (stride < elem || stride > 252)
    Fail(name + ": byteStride " + std::to_string(stride) + " is invalid for " +
         std::to_string(elem) + "-byte elements");
  const uint64_t acc_off = a.byteOffset, count = a.count;
  if (count > (std::numeric_limits<uint64_t>::max() / 2) / stride)
    Fail(name + " count " + std::to_string(count) + " is too large");
  const uint64_t need = acc_off + (count - 1) * stride + elem;
  if (acc_off > bv_len || need > bv_len)
    Fail(name + " (offset " + std::to_string(acc_off) + ", count " + std::to_string(count) +
         ", stride " + std::to_string(stride) + ") needs " + std::to_string(need) +
         " bytes, but bufferView " + std::to_string(a.bufferView) + " has " +
         std::to_string(bv_len));
  AccessorView v;
  v.base = buf.data.data() + bv_off + acc_off;
  v.stride = stride;
  v.count = count;
  v.component_type = a.componentType;
  v.components = ncomp;
  v.normalized = a.normalized;
  return v;
}

double Luminance(const std::vector<double>& rgba) {
  if (rgba.size() < 3) return 1.0;
  return 0.2126 * rgba[0] + 0.7152 * rgba[1] + 0.0722 * rgba[2];
}

// Mean luminance of a decoded image (sRGB decoded to linear), 1 when it is not usable.
double ImageMeanLuminance(const tinygltf::Image& img) {
  const int w = img.width, h = img.height, n = img.component;
  if (w <= 0 || h <= 0 || n < 1 || img.bits != 8) return 1.0;
  if (img.image.size() != static_cast<size_t>(w) * h * n) return 1.0;
  double lut[256];
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    lut[i] = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  }
  double sum = 0;
  const size_t px = static_cast<size_t>(w) * h;
  for (size_t i = 0; i < px; ++i) {
    const unsigned char* p = &img.image[i * n];
    sum += n >= 3 ? 0.2126 * lut[p[0]] + 0.7152 * lut[p[1]] + 0.0722 * lut[p[2]] : lut[p[0]];
  }
  return sum / static_cast<double>(px);
}

double MaterialAlbedo(const tinygltf::Model& m, int material) {
  if (material < 0) return 0.8;  // glTF default material is white; keep it a bit grey
  if (material >= static_cast<int>(m.materials.size()))
    Fail("primitive refers to material " + std::to_string(material) + ", but the file has " +
         std::to_string(m.materials.size()));
  const auto& pbr = m.materials[material].pbrMetallicRoughness;
  for (double c : pbr.baseColorFactor)
    if (!std::isfinite(c))
      Fail("material " + std::to_string(material) + " has a non-finite baseColorFactor");
  double albedo = std::clamp(Luminance(pbr.baseColorFactor), 0.0, 1.0);
  const int tex = pbr.baseColorTexture.index;
  if (tex >= 0) {
    if (tex >= static_cast<int>(m.textures.size()))
      Fail("material " + std::to_string(material) + " refers to texture " + std::to_string(tex) +
           ", but the file has " + std::to_string(m.textures.size()));
    const int src = m.textures[tex].source;
    if (src >= static_cast<int>(m.images.size()))
      Fail("texture " + std::to_string(tex) + " refers to image " + std::to_string(src) +
           ", but the file has " + std::to_string(m.images.size()));
    if (src >= 0) albedo *= ImageMeanLuminance(m.images[src]);
  }
  return albedo;
}

glm::dmat4 NodeTransform(const tinygltf::Node& n, int index) {
  glm::dmat4 T(1.0);
  auto finite = [&](const std::vector<double>& v) {
    for (double x : v)
      if (!std::isfinite(x)) Fail("node " + std::to_string(index) + " has a non-finite transform");
  };
  if (n.matrix.size() == 16) {
    finite(n.matrix);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) T[c][r] = n.matrix[c * 4 + r];
    return T;
  }
  if (!n.matrix.empty()) Fail("node " + std::to_string(index) + " matrix must have 16 numbers");
  finite(n.translation);
  finite(n.rotation);
  finite(n.scale);
  if (n.translation.size() == 3)
    T[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1);
  if (n.rotation.size() == 4) {
    double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (len < 1e-12) Fail("node " + std::to_string(index) + " has a zero rotation quaternion");
    x /= len;
    y /= len;
    z /= len;
    w /= len;
    const glm::dmat3 R(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
                       2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y));
    T = T * glm::dmat4(R);
  }
  if (n.scale.size() == 3)
    T = T * glm::dmat4(glm::dmat3(glm::dvec3(n.scale[0], 0, 0), glm::dvec3(0, n.scale[1], 0),
                                  glm::dvec3(0, 0, n.scale[2])));
  return T;
}

void AddPrimitive(const tinygltf::Model& m, const tinygltf::Primitive& prim, const glm::dmat4& T,
                  const std::string& where, std::vector<ModelVertex>* out) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode < 0 || mode > 6) Fail(where + " has invalid mode " + std::to_string(mode));
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    return;  // points and lines have no area to render
  auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) Fail(where + " has no POSITION attribute");
  const AccessorView pos = CheckAccessor(m, pos_it->second, where + " POSITION");
  if (pos.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || pos.components != 3)
    Fail(where + " POSITION must be float VEC3");
  AccessorView nrm;
  bool has_normals = false;
  if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
    nrm = CheckAccessor(m, it->second, where + " NORMAL");
    if (nrm.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || nrm.components != 3)
      Fail(where + " NORMAL must be float VEC3");
    if (nrm.count != pos.count)
      Fail(where + " NORMAL count " + std::to_string(nrm.count) + " differs from POSITION count " +
           std::to_string(pos.count));
    has_normals = true;
  }
  // Read every index first: an index >= the vertex count rejects the file before use.
  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    const AccessorView iv = CheckAccessor(m, prim.indices, where + " indices");
    if (iv.components != 1 || (iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                               iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                               iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      Fail(where + " indices must be unsigned byte/short/int scalars");
    idx.resize(iv.count);
    for (size_t i = 0; i < iv.count; ++i) {
      const double k = iv.Get(i, 0);
      if (k >= static_cast<double>(pos.count))
        Fail(where + " index " + std::to_string(static_cast<uint64_t>(k)) + " at position " +
             std::to_string(i) + " is out of range (" + std::to_string(pos.count) + " vertices)");
      idx[i] = static_cast<uint32_t>(k);
    }
  } else {
    if (pos.count > std::numeric_limits<uint32_t>::max()) Fail(where + " has too many vertices");
    idx.resize(pos.count);
    for (size_t i = 0; i < pos.count; ++i) idx[i] = static_cast<uint32_t>(i);
  }
  if (mode == TINYGLTF_MODE_TRIANGLES && idx.size() % 3 != 0)
    Fail(where + " triangle list has " + std::to_string(idx.size()) +
         " vertices/indices, not a multiple of 3");
  if (idx.size() < 3) Fail(where + " has fewer than 3 vertices");
  // Triangle list of indices (strips and fans unrolled).
  std::vector<uint32_t> tri;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    tri = std::move(idx);
  } else {
    for (size_t i = 2; i < idx.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        tri.insert(tri.end(), {idx[0], idx[i - 1], idx[i]});
      } else if (i % 2 == 0) {
        tri.insert(tri.end(), {idx[i - 2], idx[i - 1], idx[i]});
      } else {
        tri.insert(tri.end(), {idx[i - 1], idx[i - 2], idx[i]});
      }
    }
  }
  if (out->size() / 3 + tri.size() / 3 > kMaxTriangles)
    Fail("more than " + std::to_string(kMaxTriangles) + " triangles");
  const float albedo = static_cast<float>(MaterialAlbedo(m, prim.material));
  const glm::dmat3 L(T);
  const glm::dmat3 N = glm::transpose(glm::inverse(L));
  const bool flip = glm::determinant(L) < 0;
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    glm::dvec3 p[3], n[3];
    for (int k = 0; k < 3; ++k) {
      const size_t vi = tri[t + (flip ? 2 - k : k)];
      const glm::dvec3 pm(pos.Get(vi, 0), pos.Get(vi, 1), pos.Get(vi, 2));
      if (!std::isfinite(pm.x) || !std::isfinite(pm.y) || !std::isfinite(pm.z))
        Fail(where + " POSITION " + std::to_string(vi) + " is not finite");
      p[k] = glm::dvec3(T * glm::dvec4(pm, 1.0));
      if (has_normals) n[k] = N * glm::dvec3(nrm.Get(vi, 0), nrm.Get(vi, 1), nrm.Get(vi, 2));
    }
    const glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double face_len = glm::length(face);
    for (int k = 0; k < 3; ++k) {
      const double len = glm::length(n[k]);
      // Missing, zero or non-finite normals are repaired with the face normal.
      if (!has_normals || !std::isfinite(len) || len < 1e-6) {
        n[k] = face_len > 0 ? face / face_len : glm::dvec3(0, 1, 0);
      } else {
        n[k] /= len;
      }
      ModelVertex v;
      for (int c = 0; c < 3; ++c) {
        v.position[c] = static_cast<float>(p[k][c]);
        v.normal[c] = static_cast<float>(n[k][c]);
      }
      v.albedo = albedo;
      out->push_back(v);
    }
  }
}

void Flatten(const tinygltf::Model& m, Model* model) {
  int scene = m.defaultScene;
  if (m.scenes.empty()) Fail("the file has no scene to render");
  if (scene < 0) scene = 0;
  if (scene >= static_cast<int>(m.scenes.size()))
    Fail("default scene " + std::to_string(scene) + " does not exist");
  std::vector<char> on_path(m.nodes.size(), 0);
  std::function<void(int, const glm::dmat4&, int)> visit = [&](int ni, const glm::dmat4& parent,
                                                               int depth) {
    if (ni < 0 || ni >= static_cast<int>(m.nodes.size()))
      Fail("scene refers to node " + std::to_string(ni) + ", but the file has " +
           std::to_string(m.nodes.size()));
    if (on_path[ni])
      Fail("node " + std::to_string(ni) + " is its own ancestor (cyclic node graph)");
    if (depth > kMaxNodeDepth) Fail("node hierarchy deeper than " + std::to_string(kMaxNodeDepth));
    on_path[ni] = 1;
    const tinygltf::Node& n = m.nodes[ni];
    const glm::dmat4 T = parent * NodeTransform(n, ni);
    if (n.mesh >= 0) {
      if (n.mesh >= static_cast<int>(m.meshes.size()))
        Fail("node " + std::to_string(ni) + " refers to mesh " + std::to_string(n.mesh) +
             ", but the file has " + std::to_string(m.meshes.size()));
      const auto& prims = m.meshes[n.mesh].primitives;
      for (size_t p = 0; p < prims.size(); ++p)
        AddPrimitive(m, prims[p], T,
                     "mesh " + std::to_string(n.mesh) + " primitive " + std::to_string(p),
                     &model->vertices);
    }
    for (int c : n.children) visit(c, T, depth + 1);
    on_path[ni] = 0;
  };
  for (int root : m.scenes[scene].nodes) visit(root, glm::dmat4(1.0), 0);
  if (model->vertices.empty()) Fail("the scene has no triangle geometry");
}

// File access for tinygltf: regular files only, size-limited, no shell-style path
// expansion (its default uses wordexp) and no writing.
bool SafeFileExists(const std::string& path, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
std::string SafeExpandFilePath(const std::string& path, void*) { return path; }
bool SafeReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                       void*) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (err) *err += "not a regular file: " + path;
    return false;
  }
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxFileBytes) {
    if (err) *err += "unreadable or too large: " + path;
    return false;
  }
  std::ifstream f(path, std::ios::binary);
  out->resize(size);
  if (size > 0 &&
      !f.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    if (err) *err += "read failed: " + path;
    return false;
  }
  return true;
}
bool RefuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled";
  return false;
}

}  // namespace

double Model::MaxExtent() const {
  const glm::dvec3 e = bbox_max - bbox_min;
  return std::max({e.x, e.y, e.z});
}

Model LoadModel(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error("model file not found", "", path);
  const uint64_t size = fs::file_size(path, ec);
  if (ec || size == 0) throw Error("model file is empty or unreadable", "", path);
  if (size > kMaxFileBytes) throw Error("model file is too large", ToText(size) + " bytes", path);
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".gltf" && ext != ".glb") throw Error("model must be a .gltf or .glb file", ext, path);

  Model model;
  model.path = path;
  try {
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(
        {&SafeFileExists, &SafeExpandFilePath, &SafeReadWholeFile, &RefuseWrite, nullptr});
    tinygltf::Model gm;
    std::string err, warn;
    bool ok = false;
    try {
      ok = ext == ".glb" ? loader.LoadBinaryFromFile(&gm, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&gm, &err, &warn, path);
    } catch (const std::exception& e) {
      Fail(std::string("glTF parser failed: ") + e.what());
    }
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      std::replace(err.begin(), err.end(), '\n', ';');
      Fail("not a valid glTF 2.0 file: " + (err.empty() ? std::string("parse failed") : err));
    }
    Flatten(gm, &model);
  } catch (const Bad& b) {
    throw Error(b.problem, "", path);
  } catch (const std::bad_alloc&) {
    throw Error("out of memory while loading the model", "", path);
  }
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  double r = 0;
  for (const ModelVertex& v : model.vertices) {
    const glm::dvec3 p(v.position[0], v.position[1], v.position[2]);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    r = std::max(r, glm::length(p));
  }
  model.bbox_min = lo;
  model.bbox_max = hi;
  model.bounding_radius = r;
  if (!(r > 0) || !std::isfinite(r)) throw Error("model geometry has zero size", "", path);
  return model;
}

std::shared_ptr<const Model> ModelCache::Get(const std::string& path) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = models_.find(path);
    if (it != models_.end()) return it->second;
  }
  auto model = std::make_shared<const Model>(LoadModel(path));
  std::lock_guard<std::mutex> lock(mu_);
  return models_.emplace(path, std::move(model)).first->second;
}

glm::dmat3 ModelFromBody() {
  // Columns: body x (forward) = model +Z; body y (right) = model −X; body z (down) = −Y.
  return glm::dmat3(glm::dvec3(0, 0, 1), glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0));
}

}  // namespace daasim::render
