#pragma once
// Close-minus-open (CMO) preprocessing, Lai, Mejias & Ford 2011 §3.1:
//   CMO_s(I) = closing(I, s) - opening(I, s), closing = erode(dilate), opening = dilate(erode)
//   Y = min(CMO_vertical(I), CMO_horizontal(I))
// with 1-D flat structuring elements of odd length (5 in the paper), centred, and
// replicated borders. close >= I >= open, so Y is in [0, 255] and fits 8 bits.
//
// Border: every one of the four erode/dilate steps replicates the border of *its own*
// input (the intermediate image for the second step), exactly as
// cv::morphologyEx(..., cv::BORDER_REPLICATE) does. This is not the same as padding the
// input once. See docs/detector_cmo_viterbi.md.

#include <cstdint>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/parallel.h"

namespace daasim::detector {

struct CmoConfig {
  int length = 5;       // structuring-element length in pixels: odd, >= 3
  int num_threads = 1;  // row strips run in parallel by CmoFilter and Cmo(); >= 1
  void Validate() const;
};

// Y = min(CMO_v, CMO_h) of `in` into `out` (resized to match). Runs on
// config.num_threads threads; with more than one it starts (and joins) a pool per call,
// so per-frame callers that want threads should use CmoFilter or the pool overload.
// Needs a few rows of scratch per call (about (2·length + 7)·width bytes per strip).
void Cmo(const Image8& in, Image8* out, const CmoConfig& config = {});
Image8 Cmo(const Image8& in, const CmoConfig& config = {});

// The same on the threads of `pool` (config.num_threads is ignored): one row strip each.
void Cmo(const Image8& in, Image8* out, WorkerPool& pool, const CmoConfig& config = {});

// Per-frame CMO with its own worker pool and scratch: no allocation and no thread
// creation after the first frame of a given width.
class CmoFilter {
 public:
  explicit CmoFilter(const CmoConfig& config = {});
  ~CmoFilter();
  CmoFilter(const CmoFilter&) = delete;
  CmoFilter& operator=(const CmoFilter&) = delete;

  // Y of `in` into `out` (resized to match).
  void Apply(const Image8& in, Image8* out);
  // Y of `in` into an image the filter owns, valid until the next Apply.
  const Image8& Apply(const Image8& in);

  const CmoConfig& config() const { return config_; }

 private:
  CmoConfig config_;
  WorkerPool pool_;
  std::vector<std::vector<uint8_t>> scratch_;  // one per strip
  Image8 out_;
};

// Straightforward per-pixel reference (scalar, no tricks, full intermediate images);
// the tests hold Cmo to it and to OpenCV.
Image8 CmoReference(const Image8& in, const CmoConfig& config = {});

}  // namespace daasim::detector
