#pragma once
// glTF 2.0 models (.gltf/.glb through tinygltf) flattened to one triangle list in the
// model frame. Every index, accessor and buffer view is bounds-checked here before any
// data is read; a broken file throws one daasim::Error naming the file and the problem.

#include <glm/glm.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace daasim::render {

// One vertex of the flattened triangle list (model units, model frame).
struct ModelVertex {
  float position[3];
  float normal[3];
  float albedo;  // grey base colour: luminance(baseColorFactor) × mean texture luminance
};

struct Model {
  std::string path;
  std::vector<ModelVertex> vertices;  // 3 per triangle
  glm::dvec3 bbox_min{0.0}, bbox_max{0.0};
  double bounding_radius = 0.0;  // about the model origin
  double MaxExtent() const;      // largest bbox side, model units
};

// Loads and validates a model. Throws daasim::Error(problem, detail, path).
Model LoadModel(const std::string& path);

// Models loaded once per path, shared between renders (thread-safe).
class ModelCache {
 public:
  std::shared_ptr<const Model> Get(const std::string& path);

 private:
  std::mutex mu_;
  std::unordered_map<std::string, std::shared_ptr<const Model>> models_;
};

// The glTF model frame is +Y up, +Z forward, +X left. The aircraft body frame B is x
// forward, y right, z down. Returns R_MB (columns: body axes in model coordinates), so
// R_WM = R_WB · transpose(ModelFromBody()).
glm::dmat3 ModelFromBody();

}  // namespace daasim::render
