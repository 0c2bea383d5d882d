#pragma once
// Ranked spot proposals for the learned detector (perception/models/README.md): every local
// maximum of three half-resolution top-hat maps is a candidate, a small MLP scores it from 15
// cheap measurements around it, and the best-scored candidates, kept apart, are where the crop
// network looks; from the same maps, the clipped cores (ClippedCoreParams) are places to look
// that make no top-hat peak. The Python mirror of the ranked proposals is
// tools/spot_proposals.py; the model is fitted by tools/train_proposal_ranker.py. OpenCV stays
// inside the .cpp.

#include <array>
#include <memory>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

/// The candidate-scoring MLP: z = (log1p(feature) - mean) / scale, dense layers with ReLU
/// between them, one output (a logit; only its order matters).
struct ProposalRankerModel {
  struct Layer {
    int inputs = 0;
    int outputs = 0;
    std::vector<float> weights;  ///< row-major, outputs x inputs
    std::vector<float> bias;     ///< outputs
  };
  std::vector<float> mean;   ///< per feature
  std::vector<float> scale;  ///< per feature, > 0
  std::vector<Layer> layers;
};

/// The shipped ranker (perception/proposal_ranker_model.cpp, generated).
ProposalRankerModel defaultProposalRankerModel();

/// Number of features per candidate (tools/spot_proposals.py, FEATURE_NAMES).
inline constexpr int kProposalFeatures = 15;

struct SpotProposalParams {
  int background_window_px = 5;  ///< top-hat (opening) square side at half resolution [px], odd
  int min_peak = 6;              ///< a candidate's own top-hat value at least this [0..255]
  int suppress_radius_px = 3;    ///< half-res Chebyshev distance between proposals [px]
};

/// Clipped cores: a spot on bright paper in bright light can clip all three channels over a
/// disk wider than the top-hat window, on paper that is itself just below clipping. Its core is
/// flat, so it makes no top-hat peak and no proposal; but among paper that clips in one or two
/// channels it is the compact patch that clips in all three (perception/models/README.md,
/// "Clipped cores"). A core is a connected patch (8-neighbours) of half-resolution pixels whose
/// B, G and R (2x2 averages) are all at least `min_level`, of `min_area_px` to `max_area_px`
/// pixels filling at least `min_fill` of its bounding box, and whose ring (the half-resolution
/// pixels up to 2 away, outside it) is bright: min(B, G, R) at least `ring_level` in at least
/// `min_ring_share` of it. Where the surroundings are darker the top-hats see the core anyway.
struct ClippedCoreParams {
  int min_level = 253;          ///< [0..255]
  int min_area_px = 3;          ///< half-resolution pixels, >= 1
  int max_area_px = 150;        ///< >= min_area_px; larger clipped patches are paper or objects
  double min_fill = 0.35;       ///< area / bounding-box area, 0..1 (not a line or an outline)
  int ring_level = 225;         ///< [0..255]
  double min_ring_share = 0.9;  ///< 0..1
};

/// Throws std::invalid_argument naming the fields when a ClippedCoreParams is outside its ranges.
void checkClippedCoreParams(const ClippedCoreParams& params);

/// Scores candidates and returns the best ones. One instance per thread (it keeps buffers).
class SpotProposer {
 public:
  /// Throws std::invalid_argument for inconsistent model shapes or invalid parameters.
  SpotProposer(ProposalRankerModel model, const SpotProposalParams& params);
  ~SpotProposer();
  SpotProposer(const SpotProposer&) = delete;
  SpotProposer& operator=(const SpotProposer&) = delete;

  /// Up to `count` full-resolution crop centres (2x + 1, 2y + 1 of a half-resolution pixel),
  /// best score first (ties in row-major order), each more than suppress_radius_px half-res
  /// pixels (Chebyshev) from those before. `image` must be well formed and at least 2x2.
  void propose(const drivers::ColorImage& image, int count, std::vector<std::array<int, 2>>& out);

  /// Up to `count` full-resolution centres (the centroid, rounded) of the clipped cores of the
  /// image of the last propose() call that found its maps (count > 0, image well formed and at
  /// least 2x2; otherwise none), largest first (ties in row-major order of their first pixel).
  /// Throws std::invalid_argument for parameters outside their ranges.
  void clippedCores(const ClippedCoreParams& params, int count,
                    std::vector<std::array<int, 2>>& out);

  /// Candidates of the last propose() call (before ranking and suppression).
  int lastCandidateCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::perception
