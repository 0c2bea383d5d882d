#pragma once
// Laser-spot detectors: a colour image in, zero or more candidates out, best first.
// Detectors are chosen by name (DESIGN.md: "classical", later "learned", "yolov5:PATH").

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

/// One possible spot in a colour image.
struct SpotCandidate {
  Eigen::Vector2d pixel{0.0, 0.0};  ///< centre [px], x right, y down, pixel centres at integers
  double confidence = 0.0;          ///< 0..1, comparable between candidates of one detector
  double radius_px = 0.0;           ///< apparent radius of the spot (core plus halo) [px]
};

/// Why detect() produced what it produced.
enum class DetectStatus {
  kOk,            ///< image was searched; the candidate list may be empty
  kInvalidImage,  ///< width/height not positive or the buffer size is not 3 * width * height
};

/// A spot detector. Not thread-safe: one instance per camera thread (it keeps scratch buffers
/// so that detection does not allocate once warmed up).
class SpotDetector {
 public:
  virtual ~SpotDetector() = default;
  /// Name as used in config and on the command line.
  virtual std::string name() const = 0;
  /// Replaces `candidates` with the candidates found in `image`, sorted by decreasing
  /// confidence. On kInvalidImage the list is empty.
  virtual DetectStatus detect(const drivers::ColorImage& image,
                              std::vector<SpotCandidate>& candidates) = 0;
  /// Forgets what earlier images taught the detector, for a detector that also learns from the
  /// image sequence (the motion cue of the "+motion" detectors): call it when the stream
  /// starts again. A detector that judges every image on its own does nothing.
  virtual void reset() {}
};

/// Number of features the classical detector scores (see perception/DETECTOR.md).
inline constexpr std::size_t kClassicalFeatureCount = 23;

/// One depth-2 tree of the classical detector's confidence model (log-odds units): the root
/// splits on feature `feature` (x < `threshold`: the "below" side), each side then splits on
/// its own feature and threshold, and the tree adds the value of the leaf reached:
/// leaf[0] below/below, leaf[1] below/above, leaf[2] above/below, leaf[3] above/above.
/// Depth 2 lets the model use pairs of features together (a white core means "spot" on wood
/// and "highlight" on red lacquer), which a sum of one-feature stumps cannot.
struct ScoreTree {
  int feature = 0;
  double threshold = 0.0;
  int below_feature = 0;
  double below_threshold = 0.0;
  int above_feature = 0;
  double above_threshold = 0.0;
  std::array<double, 4> leaf{};
};

/// The shipped confidence model (perception/classical_detector_model.cpp).
std::vector<ScoreTree> defaultClassicalModel();
double defaultClassicalModelBias();

/// Parameters of the classical detector (see perception/DETECTOR.md for the method).
struct ClassicalDetectorParams {
  /// Seeds are found at half resolution on the brightness v = (2 R + min(G, B)) / 3.
  int seed_min_red = 60;         ///< seed pixel: v at least this [0..255]
  int seed_min_contrast = 16;    ///< seed: white top-hat of v at least this [0..255]
  int seed_min_chroma = 14;      ///< seed: top-hat of the red excess R - max(G, B) at least this
  int background_window_px = 5;  ///< top-hat square side at half resolution [px], odd
  double min_radius_px = 0.8;    ///< smallest accepted blob radius [px]
  double max_radius_px = 14.0;   ///< largest accepted blob radius [px], at most 1000
  double min_confidence = 0.3;   ///< candidates below this are dropped, 0..1
  int max_seeds = 48;            ///< at most this many seeds (strongest first) are measured
  int max_candidates = 8;        ///< at most this many candidates are returned
  /// Confidence model: boosted depth-2 trees over the feature vector (DETECTOR.md lists the
  /// features), confidence = 1 / (1 + exp(-(bias + sum of tree outputs))). The default was
  /// fitted on rendered tuning sets whose seeds DETECTOR.md records.
  double model_bias = defaultClassicalModelBias();
  std::vector<ScoreTree> model = defaultClassicalModel();
};

/// Parameters of the HSV-threshold baseline (one global threshold, largest contour).
struct HsvBaselineParams {
  int hue_band = 10;        ///< accepted hue distance from red, OpenCV hue units (0..180)
  int min_saturation = 70;  ///< [0..255]
  int min_value = 180;      ///< [0..255]
};

/// The classical robust detector.
std::unique_ptr<SpotDetector> makeClassicalDetector(const ClassicalDetectorParams& params = {});
/// The plain HSV-threshold + largest-contour baseline (for benchmarks; not robust).
std::unique_ptr<SpotDetector> makeHsvBaselineDetector(const HsvBaselineParams& params = {});

/// Detector by name (default parameters): "classical", "hsv_baseline", "learned" (the checked-in
/// crop network, its candidates verified by the checked-in 32x32 network), "learned:PATH"
/// (another first crop-network ONNX file), "combined" (the network also verifying the classical
/// candidates), any of the last four with options ",verifier=PATH" (another verifier),
/// ",verifier=none" (the first network alone), ",verifier_weight=W", ",look_radius=R",
/// ",look_weight=W" (the look-around, radius 1 by default, 0: off), ",cores=N" (crops at up to
/// N clipped cores, 2 by default, 0: off), ",proposals=N" (ranked proposals cropped, 8 in
/// "combined" and 16 in "learned" by default) or ",forward=opencv"
/// (OpenCV DNN runs the networks instead of laserbt's own forward pass;
/// LearnedDetectorParams),
/// and/or "+motion" at the end (also using where light newly appeared in the stream:
/// learned_detector.h, motion_cue.h), e.g. "combined,verifier=none+motion"; or
/// "yolov5:PATH[,KEY=VALUE]..." (a YOLOv5-layout ONNX
/// file, 640x640 letterboxed unless the keys say otherwise: parseYoloV5Spec in
/// perception/learned_detector.h). Throws std::invalid_argument naming the
/// unknown detector and the known ones, or a model file that is missing, corrupt or of the
/// wrong layout.
std::unique_ptr<SpotDetector> makeSpotDetector(const std::string& name);

}  // namespace laserbt::perception
