// The horizon split costs no heap allocation per scored frame: its geometry is plain data
// (it was a std::function whose captures outgrew the small buffer, one or two allocations
// a frame); nor does refilling one truth sample with a scene's further objects. Counts
// every operator new of this binary.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>

#include "daasim/eval/metrics.h"
#include "daasim/pipeline/engagement_view.h"
#include "daasim/sim/simulation.h"

namespace {
std::atomic<long> g_allocations{0};
// Where the probe's std::function goes, so its allocation cannot be elided.
std::function<bool(double, double)> g_kept;
}  // namespace

// new takes from malloc, so delete gives back to free (GCC cannot see that they pair).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace daasim::pipeline {
namespace {

TEST(HorizonGeometry, AScoredFramesHorizonAllocatesNothing) {
  sim::SimConfig c = sim::PresetEngagement("paper1_head_on");
  c.camera.mount.pitch_deg = -6;
  sim::Simulation s(c, 5);
  const sim::CameraIntrinsics k = c.camera.Intrinsics();
  const sim::FrameTruth t = s.Frame(40);
  const eval::TruthSample base = ToTruthSample(t);  // the intruder alone: no `others`
  Eigen::Matrix3d H_out_from_raw = Eigen::Matrix3d::Identity();
  H_out_from_raw(0, 2) = 2.5;

  // What run.cc's DetectorFrameTruth does per frame for the horizon, then a copy of the
  // sample and the split of a few declarations.
  const long before = g_allocations.load();
  int above = 0;
  for (int frame = 0; frame < 10; ++frame) {
    eval::TruthSample ts = base;
    ts.horizon = HorizonGeometryOf(k, t.camera, c.horizon);
    ts.horizon.H_rendered_from_scored = H_out_from_raw.inverse();
    const eval::TruthSample copy = ts;
    for (int v = 0; v < k.height; v += 64) above += eval::AboveHorizon(copy.horizon, 500, v);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(above, 0);
  EXPECT_LT(above, 10 * (k.height + 63) / 64);
  // The counter counts: a std::function with the old captures allocates.
  const long probe = g_allocations.load();
  g_kept = [k, R = t.camera.R_WC](double u, double) { return u < R(0, 0) * k.fx; };
  EXPECT_GT(g_allocations.load() - probe, 0);
  g_kept = nullptr;
}

TEST(TruthSample, RefillingOneWithFurtherObjectsAllocatesNothingOnceGrown) {
  sim::Simulation s(sim::PresetEngagement("paper1_head_on"), 5);
  sim::FrameTruth t = s.Frame(40);
  t.objects.resize(3);
  for (int i = 0; i < 3; ++i) {
    t.objects[i].id = 2 + i;
    t.objects[i].object_class = i == 1 ? sim::ObjectClass::kBird : sim::ObjectClass::kAircraft;
    t.objects[i].centre_px = {100.0 + i, 200.0};
    t.objects[i].in_view = true;
    t.objects[i].range_m = 300.0 + i;
  }
  eval::TruthSample ts;
  ToTruthSample(t, &ts);  // grows `others` once

  const long before = g_allocations.load();
  for (int frame = 0; frame < 10; ++frame) ToTruthSample(t, &ts);
  EXPECT_EQ(g_allocations.load() - before, 0);

  const eval::TruthSample fresh = ToTruthSample(t);
  ASSERT_EQ(ts.others.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(ts.others[i].id, fresh.others[i].id);
    EXPECT_EQ(ts.others[i].bird, i == 1);
    EXPECT_EQ(ts.others[i].centre.u, fresh.others[i].centre.u);
    EXPECT_EQ(ts.others[i].range_m, fresh.others[i].range_m);
  }
  EXPECT_EQ(ts.centre.u, fresh.centre.u);
  EXPECT_EQ(ts.frame, 40);
  // A frame with fewer objects leaves none of the earlier ones behind.
  t.objects.resize(1);
  ToTruthSample(t, &ts);
  EXPECT_EQ(ts.others.size(), 1u);
}

}  // namespace
}  // namespace daasim::pipeline
