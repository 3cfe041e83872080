// libFuzzer target: one glTF/GLB file through render::LoadModel, the loader behind every
// `intruder.model`. LoadModel reads a path and caches nothing (ModelCache is separate and
// unused here), so each input is written over the same file in a private temporary folder:
// .glb when it starts with the GLB magic, else .gltf. Relative URIs resolve in that empty
// folder; the seeds are self-contained files. A model that loads must keep the invariants
// the renderer relies on.

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "daasim/render/model.h"
#include "fuzz_util.h"

namespace {

std::string g_dir;

void RemoveDir() {
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
}

const std::string& Dir() {
  if (g_dir.empty()) {
    std::string templ = (std::filesystem::temp_directory_path() / "daasim_gltf_fuzz.XXXXXX");
    if (!mkdtemp(templ.data())) daasim::fuzz::Finding("cannot create a temporary folder");
    g_dir = templ;
    std::atexit(RemoveDir);
  }
  return g_dir;
}

void CheckModel(const daasim::render::Model& m) {
  using daasim::fuzz::Finding;
  if (m.vertices.empty() || m.vertices.size() % 3 != 0)
    Finding("model has " + std::to_string(m.vertices.size()) + " vertices, not whole triangles");
  if (!(m.bounding_radius > 0) || !std::isfinite(m.bounding_radius))
    Finding("model bounding radius " + std::to_string(m.bounding_radius));
  for (const daasim::render::ModelVertex& v : m.vertices) {
    double len2 = 0;
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(v.position[c]) || !std::isfinite(v.normal[c]))
        Finding("non-finite vertex position or normal");
      len2 += static_cast<double>(v.normal[c]) * v.normal[c];
    }
    if (std::abs(std::sqrt(len2) - 1) > 1e-3)
      Finding("normal of length " + std::to_string(std::sqrt(len2)));
    if (!(v.albedo >= 0 && v.albedo <= 1)) Finding("albedo " + std::to_string(v.albedo));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = Dir() + (glb ? "/model.glb" : "/model.gltf");
  // Only this input's file: a URI must not reach the previous input.
  std::remove((Dir() + (glb ? "/model.gltf" : "/model.glb")).c_str());
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!f) fuzz::Finding("cannot write " + path);
  }
  render::Model model;
  if (fuzz::LoadsOrRejects([&] { model = render::LoadModel(path); })) CheckModel(model);
  return 0;
}
