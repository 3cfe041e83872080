// The scene: sky gradient and sun, terrain and horizon dip, clouds, seeding; and pictures
// for people to look at (written to the build folder).
#include <gtest/gtest.h>

#include <cmath>

#include "render_test_util.h"

namespace daasim::render {
namespace {
using testing::PaperView;
using testing::SharedRenderer;

double RowMean(const ImageF& img, int r) {
  double s = 0;
  for (int c = 0; c < img.width(); ++c) s += img.at(r, c);
  return s / img.width();
}

TEST(RenderScene, SkyBrighterTowardsHorizonAndSun) {
  View v = PaperView();
  v.terrain.enabled = false;
  v.R_WC = LookRotation({0, std::cos(0.35), std::sin(0.35)});  // pitched up 20°
  v.sun.azimuth_deg = 0;                                       // sun ahead (north)
  v.sun.elevation_deg = 60;
  ImageF img;
  SharedRenderer().RenderRadiance(v, &img);
  // Rows go from ~40° elevation (top) to ~0° (bottom): radiance rises towards the horizon.
  EXPECT_GT(RowMean(img, 700), RowMean(img, 400));
  EXPECT_GT(RowMean(img, 400), RowMean(img, 50) - 0.02);  // sun glow may lift the top a bit
  // Turning away from the sun darkens the same elevations.
  v.R_WC = LookRotation({0, -std::cos(0.35), std::sin(0.35)});
  ImageF away;
  SharedRenderer().RenderRadiance(v, &away);
  EXPECT_GT(RowMean(img, 300), RowMean(away, 300) + 0.01);
}

TEST(RenderScene, HorizonDipMatchesCurvedEarth) {
  for (double h : {450.0, 3000.0}) {
    View v = PaperView();
    v.p_WC.z = h;
    v.atmosphere.haze = false;
    v.terrain.mean_albedo = 0.05;
    v.terrain.field_contrast = 0;
    ImageF img;
    SharedRenderer().RenderRadiance(v, &img);
    const double R = v.terrain.earth_radius_m;
    const double dip = std::acos(R / (R + h));
    const double v_pred = v.intrinsics.cy + v.intrinsics.fy * std::tan(dip);
    // First row (going down) where the terrain darkens the column.
    int r_found = -1;
    for (int r = 384; r < 768; ++r) {
      if (img.at(r, 512) < 0.5 * (img.at(370, 512) + img.at(767, 512))) {
        r_found = r;
        break;
      }
    }
    EXPECT_NEAR(r_found, v_pred, 1.5) << "altitude " << h;
    v.terrain.curved_earth = false;
    SharedRenderer().RenderRadiance(v, &img);
    EXPECT_GT(img.at(int(v.intrinsics.cy) - 2, 512), img.at(int(v.intrinsics.cy) + 3, 512) + 0.1);
  }
}

TEST(RenderScene, CloudCoverageControlsCloudFraction) {
  for (double coverage : {0.2, 0.5, 0.8}) {
    View v = PaperView();
    v.terrain.enabled = false;
    v.atmosphere.haze = false;
    v.sky.sun_glow = 0;
    v.sky.sun_side = 0;
    v.R_WC = LookRotation({0, 0.2, 1});  // looking up at the layer
    CloudLayer c;
    c.altitude_m = 1500;
    c.coverage = coverage;
    c.contrast = 0.3;
    c.feature_size_m = 400;
    c.softness = 0.02;
    v.clouds = {c};
    ImageF with, without;
    SharedRenderer().RenderRadiance(v, &with);
    v.clouds.clear();
    SharedRenderer().RenderRadiance(v, &without);
    int cloudy = 0;
    for (size_t i = 0; i < with.size(); ++i) cloudy += with.data()[i] > without.data()[i] * 1.05f;
    const double frac = double(cloudy) / with.size();
    EXPECT_NEAR(frac, coverage, 0.15) << "coverage " << coverage;
  }
}

TEST(RenderScene, SameSeedSameBytesOtherSeedDiffers) {
  View v = PaperView();
  v.clouds = {CloudLayer{}};
  v.instances.push_back(
      {testing::AssetPath("uav_boomerang.glb"), LookRotation({1, 0, 0}), {0, 300, 450}, 1.0, 0.0});
  Image8 a, b, c;
  SharedRenderer().Render(v, &a);
  SharedRenderer().Render(v, &b);
  EXPECT_TRUE(a == b);
  v.scene_seed = 2;
  SharedRenderer().Render(v, &c);
  EXPECT_FALSE(a == c);
  v.scene_seed = 1;
  v.frame_index = 1;
  SharedRenderer().Render(v, &c);
  EXPECT_FALSE(a == c);  // new noise per frame
}

TEST(RenderScene, RowsSharedByTwoThreadsGiveTheSameBytes) {
  View v = PaperView();
  v.clouds = {CloudLayer{}};
  v.instances.push_back(
      {testing::AssetPath("uav_boomerang.glb"), LookRotation({1, 0, 0}), {0, 300, 450}, 1.0, 0.0});
  Image8 one, two;
  SharedRenderer().Render(v, &one);
  Renderer r2(RendererOptions{0, 2, nullptr});
  r2.Render(v, &two);
  EXPECT_TRUE(one == two);
}

// Pictures for people: a full scene at 450 m, and close views of the three models.
TEST(RenderScene, WritesPictures) {
  View v = PaperView();
  v.R_WC = LookRotation({0, 1, -0.03});
  CloudLayer c1;
  c1.altitude_m = 1200;
  c1.coverage = 0.35;
  CloudLayer c2;
  c2.altitude_m = 3000;
  c2.coverage = 0.2;
  c2.feature_size_m = 2000;
  c2.contrast = 0.15;
  v.clouds = {c1, c2};
  v.atmosphere.visibility_km = 25;
  v.instances.push_back(
      {testing::AssetPath("uav_boomerang.glb"), glm::dmat3(1.0), {40, 600, 460}, 1.0, 0.0});
  // Nose towards the camera-ish: body x pointing south-west.
  const glm::dmat3 R_WB = glm::dmat3(glm::normalize(glm::dvec3(-0.5, -1, 0)),
                                     glm::normalize(glm::dvec3(-1, 0.5, 0)), glm::dvec3(0, 0, -1));
  v.instances[0].R_WM = R_WB * glm::transpose(ModelFromBody());
  v.instances.push_back(
      {testing::AssetPath("cessna172.glb"), v.instances[0].R_WM, {-90, 500, 470}, 1.0, 0.0});
  Image8 img;
  SharedRenderer().Render(v, &img);
  testing::WritePng(img, testing::OutPath("render_scene.png"));
  v.instances.pop_back();
  v.instances[0].p_WM = {-100, 2000, 470};
  v.instances.push_back(
      {testing::AssetPath("cessna172.glb"), v.instances[0].R_WM, {150, 1500, 500}, 1.0, 0.0});
  SharedRenderer().Render(v, &img);
  testing::WritePng(img, testing::OutPath("render_scene_far.png"));
  const char* names[] = {"uav_boomerang.glb", "cessna172.glb", "quadcopter.glb"};
  const double range[] = {4.0, 20.0, 0.8};
  for (int i = 0; i < 3; ++i) {
    View m = PaperView();
    m.R_WC = LookRotation({0, 1, -0.2});
    m.instances = {{testing::AssetPath(names[i]),
                    v.instances[0].R_WM,
                    {0, range[i], 450 - 0.2 * range[i]},
                    1.0,
                    0.0}};
    SharedRenderer().Render(m, &img);
    testing::WritePng(img, testing::OutPath(std::string("render_model_") + names[i] + ".png"));
    ASSERT_TRUE(SharedRenderer().last_instance_stats()[0].visible);
  }
}

}  // namespace
}  // namespace daasim::render
