// Real-world glTF files from $DAASIM_EXTERNAL_GLTF (skipped when unset): the samples
// render; every file of the validator and assimp edge-case sets either loads as sane
// geometry or is rejected with one daasim::Error naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "daasim/core/error.h"
#include "render_test_util.h"

namespace daasim::render {
namespace {
namespace fs = std::filesystem;

std::string Root() {
  const char* r = std::getenv("DAASIM_EXTERNAL_GLTF");
  return r ? r : "";
}

#define REQUIRE_EXTERNAL() \
  if (Root().empty() || !fs::is_directory(Root())) GTEST_SKIP() << "DAASIM_EXTERNAL_GLTF unset"

// Renders the model 2 m across at 40 m and checks it changes the image.
void ExpectRenders(const std::string& rel) {
  const std::string path = Root() + "/" + rel;
  View v = testing::FlatView(0.6);
  v.sun.irradiance = 0.6;
  v.sun.ambient = 0.3;
  v.instances = {{path, LookRotation({0.3, 1, -0.2}), {0, 40, 450}, 1.0, 2.0}};
  ImageF with, without;
  testing::SharedRenderer().RenderRadiance(v, &with);
  const InstanceStats st = testing::SharedRenderer().last_instance_stats()[0];
  EXPECT_TRUE(st.visible) << rel;
  EXPECT_GT(st.mesh_weight, 0.99) << rel;
  v.instances.clear();
  testing::SharedRenderer().RenderRadiance(v, &without);
  double changed = 0;
  for (size_t i = 0; i < with.size(); ++i)
    changed += std::abs(with.data()[i] - without.data()[i]) > 1e-3;
  EXPECT_GT(changed, 200) << rel << ": the model should cover many pixels";
}

TEST(RenderExternalGltf, SamplesRender) {
  REQUIRE_EXTERNAL();
  for (const char* rel :
       {"khronos-sample-models/Box/glTF-Embedded/Box.gltf",
        "khronos-sample-models/BoxTextured/glTF/BoxTextured.gltf",
        "khronos-sample-models/BoxTextured/glTF-Embedded/BoxTextured.gltf",
        "khronos-sample-models/BoxTextured/glTF-Binary/BoxTextured.glb",
        "khronos-sample-models/Cube/glTF/Cube.gltf", "cesium-air/Cesium_Air.glb"}) {
    SCOPED_TRACE(rel);
    ExpectRenders(rel);
  }
}

// Files that must be rejected (broken in a way that matters for rendering).
const char* kMustReject[] = {
    "assimp-gltf2-edge-cases/IndexOutOfRange/IndexOutOfRange.gltf",
    "assimp-gltf2-edge-cases/IndexOutOfRange/AllIndicesOutOfRange.gltf",
    "assimp-gltf2-edge-cases/MissingBin/BoxTextured.gltf",
    "assimp-gltf2-edge-cases/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
    "assimp-gltf2-edge-cases/IncorrectVertexArrays/Cube.gltf",
    "assimp-gltf2-edge-cases/RecursiveNodes/RecursiveNodes.gltf",
    "assimp-gltf2-edge-cases/TestNoRootNode/NoScene.gltf",
    "assimp-gltf2-edge-cases/TestNoRootNode/SceneWithoutNodes.gltf",
    "assimp-gltf2-edge-cases/SchemaFailures/sceneWrongType.gltf",
    "gltf-validator/glb/invalid_magic.glb",
    "gltf-validator/glb/truncated_chunk_data.glb",
    "gltf-validator/glb/empty_file.glb",
    "gltf-validator/mesh_data/index_buffer_oob.gltf",
    "gltf-validator/buffer_view/invalid_length.gltf",
};

TEST(RenderExternalGltf, BrokenFilesRejectedCleanly) {
  REQUIRE_EXTERNAL();
  int loaded = 0, rejected = 0;
  std::vector<std::string> must(std::begin(kMustReject), std::end(kMustReject));
  for (const char* set : {"gltf-validator", "assimp-gltf2-edge-cases", "tinygltf-test-models",
                          "gltf-asset-generator"}) {
    const fs::path dir = fs::path(Root()) / set;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) {
      const std::string rel = fs::relative(p, Root()).string();
      try {
        const Model m = LoadModel(p.string());
        ++loaded;
        EXPECT_FALSE(m.vertices.empty()) << rel;
        EXPECT_TRUE(std::isfinite(m.bounding_radius) && m.bounding_radius > 0) << rel;
        EXPECT_EQ(std::count(must.begin(), must.end(), rel), 0) << rel << " should be rejected";
      } catch (const Error& e) {
        ++rejected;
        EXPECT_EQ(e.where(), p.string()) << rel;  // names the file
        EXPECT_FALSE(e.problem().empty()) << rel;
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
      }
    }
  }
  RecordProperty("loaded", loaded);
  RecordProperty("rejected", rejected);
  EXPECT_GT(rejected, 100);
  std::printf("external glTF edge cases: %d loaded, %d rejected\n", loaded, rejected);
}

}  // namespace
}  // namespace daasim::render
