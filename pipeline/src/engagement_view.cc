#include "daasim/pipeline/engagement_view.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/render/model.h"

namespace daasim::pipeline {
namespace {

glm::dmat3 ToGlm(const Eigen::Matrix3d& m) {
  glm::dmat3 g;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) g[c][r] = m(r, c);  // glm is column-major: g[col][row]
  }
  return g;
}

glm::dvec3 ToGlm(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

render::Intrinsics ToRenderIntrinsics(const sim::CameraIntrinsics& k) {
  render::Intrinsics r;
  r.width = k.width;
  r.height = k.height;
  r.fx = k.fx;
  r.fy = k.fy;
  r.cx = k.cx;
  r.cy = k.cy;
  r.k1 = k.k1;
  r.k2 = k.k2;
  return r;
}

render::View SceneView(const scenarios::ScenarioConfig& config,
                       const sim::CameraIntrinsics& intrinsics) {
  render::View view = config.scene;
  view.intrinsics = ToRenderIntrinsics(intrinsics);
  view.scene_seed = Rng::DeriveSeed(config.seed, 101);
  view.noise_seed = Rng::DeriveSeed(config.seed, 102);
  view.instances.assign(1, render::ModelInstance{});
  return view;
}

ObjectModels ObjectModelsOf(const scenarios::ScenarioConfig& config) {
  ObjectModels m;
  for (const scenarios::TrafficSetup& t : config.traffic) {
    m.traffic_paths.push_back(scenarios::AircraftModelPath(t.aircraft, config.source_dir));
    const sim::AirframeDims d = sim::PresetAirframe(t.aircraft.airframe);
    m.traffic_size_m.push_back(std::max(d.span_m, d.length_m));
  }
  m.bird_port = scenarios::BirdModelPath(true);
  m.bird_starboard = scenarios::BirdModelPath(false);
  m.bird_span_m = config.sim.birds.wingspan_m;
  return m;
}

namespace {
// Instances of the objects beside the main intruder (truth.objects).
void AddObjectInstances(const sim::FrameTruth& truth, const ObjectModels& models,
                        render::View* view) {
  const glm::dmat3 M_B = glm::transpose(render::ModelFromBody());
  size_t traffic = 0;
  for (const sim::ObjectTruth& o : truth.objects) {
    const Eigen::Matrix3d R_WB = o.state.R_WB();
    if (o.object_class == sim::ObjectClass::kAircraft) {
      DAASIM_CHECK(traffic < models.traffic_paths.size());
      render::ModelInstance& m = view->instances.emplace_back();
      m.model_path = models.traffic_paths[traffic];
      m.R_WM = ToGlm(R_WB) * M_B;
      m.p_WM = ToGlm(o.state.p_W);
      m.size_m = models.traffic_size_m[traffic++];
      continue;
    }
    // A wing rises when turned about the body's forward axis: the port one (body -y) by
    // +dihedral, the starboard one by -dihedral (body z is down). Each wing model is centred
    // on its own centroid, placed a quarter span out along the turned wing.
    const double r = sim::kBirdWingCentroidSpan * models.bird_span_m;
    for (const bool port : {true, false}) {
      const double a = port ? o.dihedral_rad : -o.dihedral_rad;
      Eigen::Matrix3d Rx;
      Rx << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
      const Eigen::Vector3d centre_B = Rx * Eigen::Vector3d(0, port ? -r : r, 0);
      render::ModelInstance& m = view->instances.emplace_back();
      m.model_path = port ? models.bird_port : models.bird_starboard;
      m.R_WM = ToGlm(Eigen::Matrix3d(R_WB * Rx)) * M_B;
      m.p_WM = ToGlm(Eigen::Vector3d(o.state.p_W + R_WB * centre_B));
      m.scale = models.bird_span_m;  // the wings are modelled for a 1 m span
      m.size_m = 0;
    }
  }
}
}  // namespace

void UpdateView(const sim::FrameTruth& truth, const sim::FrameTruth* previous, double frame_dt_s,
                const std::string& intruder_model_path, const sim::AirframeDims& intruder_dims,
                render::View* view, const ObjectModels* objects) {
  view->R_WC = ToGlm(truth.camera.R_WC);
  view->p_WC = ToGlm(truth.camera.p_WC);
  view->frame_index = static_cast<uint64_t>(truth.frame);
  view->instances.resize(1);
  render::ModelInstance& m = view->instances[0];
  m.model_path = intruder_model_path;
  m.R_WM = ToGlm(truth.intruder.R_WB()) * glm::transpose(render::ModelFromBody());
  m.p_WM = ToGlm(truth.intruder.p_W);
  m.size_m = std::max(intruder_dims.span_m, intruder_dims.length_m);
  if (objects) AddObjectInstances(truth, *objects, view);
  // Camera angular rate in its own frame, from the last two poses: what smears the image
  // during the exposure when motion blur is on.
  glm::dvec3 omega_C(0.0);
  if (previous && frame_dt_s > 0) {
    const Eigen::Matrix3d d = previous->camera.R_WC.transpose() * truth.camera.R_WC;
    // Rotation vector (log map) of d; frame-to-frame rotations are far below pi.
    const double angle = std::acos(std::clamp((d.trace() - 1.0) / 2.0, -1.0, 1.0));
    const Eigen::Vector3d skew(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
    const double scale = angle < 1e-9 ? 0.5 : angle / (2.0 * std::sin(angle));
    const Eigen::Vector3d w = skew * (scale / frame_dt_s);
    omega_C = {w.x(), w.y(), w.z()};
  }
  view->sensor.omega_C_radps = omega_C;
}

namespace {
// Half the image box's diagonal: how far from the centre a declaration is still on the
// object (0 out of view).
double HalfExtentPx(const sim::ObjectImage& o) {
  const double w = o.bbox_px.u_max - o.bbox_px.u_min, h = o.bbox_px.v_max - o.bbox_px.v_min;
  return o.in_view ? 0.5 * std::sqrt(w * w + h * h) : 0;
}
}  // namespace

eval::TruthSample ToTruthSample(const sim::FrameTruth& t) {
  eval::TruthSample s;
  ToTruthSample(t, &s);
  return s;
}

void ToTruthSample(const sim::FrameTruth& t, eval::TruthSample* s) {
  s->frame = t.frame;
  s->t_s = t.t_s;
  s->centre = t.centre_px;
  s->half_extent_px = HalfExtentPx(t);
  s->in_view = t.in_view;
  s->range_m = t.range_m;
  s->time_to_impact_s = t.tti_s;
  s->id = sim::kMainIntruderId;
  s->others.resize(t.objects.size());  // keeps its capacity: no allocation once grown
  for (size_t i = 0; i < t.objects.size(); ++i) {
    const sim::ObjectTruth& o = t.objects[i];
    eval::ObjectSample& x = s->others[i];
    x.id = o.id;
    x.bird = o.object_class == sim::ObjectClass::kBird;
    x.centre = o.centre_px;
    x.half_extent_px = HalfExtentPx(o);
    x.in_view = o.in_view;
    x.range_m = o.range_m;
  }
  s->horizon = eval::HorizonGeometry{};
}

eval::HorizonGeometry HorizonGeometryOf(const sim::CameraIntrinsics& k,
                                        const sim::CameraPose& camera,
                                        const sim::HorizonConfig& horizon) {
  eval::HorizonGeometry g;
  g.known = true;
  g.camera = k.pinhole();
  g.R_WC = camera.R_WC;
  g.elevation_rad = horizon.HorizonElevationRad(camera.p_WC.z());
  return g;
}

}  // namespace daasim::pipeline
