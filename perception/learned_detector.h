#pragma once
// Learned spot detectors on ONNX models (perception/models/README.md), read and checked with
// OpenCV DNN; the crop networks run on laserbt's own forward pass (perception/crop_cnn.h) unless
// LearnedDetectorParams::own_forward is false:
//  - "learned": local maxima of half-resolution top-hat maps, ranked by a small MLP
//    (perception/spot_proposals.h), the best verified by a small CNN on a full-resolution
//    crop (24x24 for the default model; the side is read from the model) that outputs a spot
//    logit and a sub-pixel offset; where it does not rule a spot out, a second network (the
//    verifier, 32x32 crops) judges a crop centred at the refined pixel too, and the mean of the
//    two logits decides (without a verifier: a second look centred at the refined pixel);
//    the centres of up to 2 clipped cores (a spot that clips flat on bright paper makes no
//    proposal) are cropped too;
//  - "combined": the same network, also fed the classical detector's candidates;
//  - "yolov5:PATH": a YOLOv5-layout detection model (e.g. the reference's weights exported to
//    ONNX): letterboxed input, rows (cx, cy, w, h, objectness, class scores...), threshold, NMS.
// Models are loaded and checked at construction: a missing, corrupt or wrong-layout file throws
// std::invalid_argument naming the file and what was expected vs found, never at the first frame.

#include <Eigen/Core>

#include <memory>
#include <string>

#include "perception/motion_cue.h"
#include "perception/spot_detector.h"
#include "perception/spot_proposals.h"

namespace laserbt::perception {

/// The checked-in crop network: perception/models/spot_crop_cnn.onnx (absolute path).
std::string defaultLearnedModelPath();

/// The checked-in verifier: perception/models/spot_crop_cnn32.onnx, the crop network trained on
/// 32x32 crops (absolute path).
std::string defaultVerifierModelPath();

/// Parameters of the "learned" / "combined" detectors. The proposal fields must match the
/// training tools (tools/spot_proposals.py, class ProposalParams) for the shipped models.
struct LearnedDetectorParams {
  std::string model_path = defaultLearnedModelPath();  ///< ONNX file, crop-network layout
  /// Crop side [px]; the network's input is [N, 3, crop, crop] BGR in 0..1, crop centred at an
  /// integer pixel (cx, cy) covering x in [cx - crop/2, cx + crop/2 - 1] (edges replicated).
  /// 0: the side the model takes, found at load among 8, 16, ..., 64 (a model that takes none
  /// of them, or several, is an error); so "learned:PATH" runs a model of any such crop size.
  int crop_px = 0;
  int background_window_px = 5;  ///< top-hat (opening) square side at half resolution [px], odd
  /// Proposals: every peak (local maximum) of at least `min_peak` of the half-resolution
  /// top-hats of the red excess R - max(G, B), of v = (2 R + min(G, B)) / 3 and of the largest
  /// of the three channels' own top-hats is scored by the proposal ranker (a small MLP,
  /// perception/spot_proposals.h); the `proposals` best are cropped.
  int min_peak = 6;
  int proposals = 16;
  /// Also crop the `clipped_cores` largest clipped cores (spot_proposals.h, ClippedCoreParams)
  /// not within 2 suppress_radius_px of a ranked proposal, judged like one: a spot on paper
  /// just below clipping whose core clips in all three channels makes no top-hat peak
  /// (perception/models/README.md, "Clipped cores"). 0 turns it off ("cores=0").
  int clipped_cores = 2;
  ClippedCoreParams cores{};
  int suppress_radius_px = 3;    ///< proposals closer than this (half res, Chebyshev) merge [px]
  double min_confidence = 0.3;   ///< candidates below this are dropped, 0..1
  double merge_radius_px = 3.0;  ///< refined candidates closer than this merge [px]
  /// Second look, without a verifier: a crop whose network confidence is at least this and whose
  /// refined spot is at least `recentre_min_offset_px` from its centre is cropped again at the
  /// refined pixel, and the second output replaces the first. 0 turns it off. Chosen on
  /// validation. With a verifier (below) it is not taken: the verifier crops there itself.
  double recentre_min_confidence = 0.1;
  double recentre_min_offset_px = 1.0;
  int max_candidates = 8;  ///< at most this many candidates are returned
  /// A second crop network, the verifier (ONNX, crop-network layout, its own crop side): where
  /// the first network's confidence is at least `verify_min_confidence`, a crop centred at its
  /// refined pixel goes through the verifier too, and the spot logit becomes
  /// (1 - verifier_weight) x the first network's + verifier_weight x the verifier's. The
  /// position stays the first network's. Two networks trained apart disagree most on what
  /// neither has learned well, so the mean rules out distractors that fooled one of them
  /// (perception/models/README.md, "The verifier"). Empty: no verifier.
  std::string verifier_path = defaultVerifierModelPath();
  double verify_min_confidence = 0.1;
  double verifier_weight = 0.5;
  /// The look-around (the default since 15 Dec 2026; 0 turns it off). Where the verifier is
  /// asked, the first network also judges the 4 r + 1 crops centred at the refined pixel and
  /// at the pixels up to r = `look_radius_px` from it along each axis (a plus). Its refined
  /// position becomes their mean, and its logit (1 - look_weight) x its first view's +
  /// look_weight x their mean. Its word on a faint dot depends on where in the crop the dot
  /// sits, to the pixel (max pooling is not shift invariant), and its offset from one crop is
  /// noisy; the neighbourhood smooths both. At r = 1 it finds more spots of the hard sets at
  /// the same false-positive rate, and on the dwell clips as many targets or more
  /// (perception/models/README.md, "The look-around"). Not used without a verifier.
  int look_radius_px = 1;
  double look_weight = 0.5;
  /// Which code runs the crop networks: our own forward pass (perception/crop_cnn.h) for every
  /// network of the family tools/train_learned_detector.py trains, checked at load against
  /// OpenCV DNN on probe crops (a disagreement beyond float rounding is an error naming the
  /// file); OpenCV DNN for any other network, and for all when false ("forward=opencv").
  bool own_forward = true;
  /// Also verify the classical detector's candidates (the "combined" detector); where no
  /// ranked proposal is, their confidence is the geometric mean of the network's and the
  /// classical one.
  bool add_classical_candidates = false;
  ClassicalDetectorParams classical{};  ///< used when combined
  /// Also crop the strongest places where light newly appeared in the image stream
  /// (perception/motion_cue.h), at most this many per frame, judged like the ranked proposals
  /// and lifted as below. 0 turns the cue off; then every image is judged on its own.
  int motion_proposals = 0;
  MotionCueParams motion{};  ///< the cue's settings (its max_peaks is motion_proposals)
  /// At a motion peak of `snr` noise units the confidence is raised to snr / (snr +
  /// motion_lift_snr) where that is higher and the network gives at least motion_lift_floor:
  /// light a pointer could have added, newly, where the network does not rule a spot out (a
  /// small red dot on a dark surface looks like an LED in one image; an LED does not appear).
  /// 0: no lift, the peaks are only places to look.
  double motion_lift_snr = 0.0;
  double motion_lift_floor = 0.03;
};

/// The "combined" detector's parameters: the candidates of the classical detector limited to
/// its 12 strongest seeds, plus the 8 best ranked proposals (16 for "learned"). Chosen on the
/// validation sets only (hard seeds 5002 and 5004 with the 2000 frames without a spot of 5006:
/// pooled recall 0.941, false-positive rate 0.0103; perception/models/README.md). A ranked
/// proposal is judged by the network alone; a place only the classical detector found by the
/// geometric mean of both confidences.
LearnedDetectorParams combinedDetectorParams(
    const std::string& model_path = defaultLearnedModelPath());

/// Applies the options of a learned detector's name, the part after its first ',':
/// "KEY=VALUE[,KEY=VALUE]..." with verifier=PATH (another verifier), verifier=none (no
/// verifier), verifier_weight=W (0..1), look_radius=R (0..3, look_radius_px), look_weight=W
/// (0..1), cores=N (0..4, clipped_cores), proposals=N (0..64, proposals) and
/// forward=own|opencv (own_forward). `name` is the
/// whole detector name, for messages.
/// Throws std::invalid_argument naming the name, the entry and the valid options.
void applyLearnedDetectorOptions(const std::string& options, const std::string& name,
                                 LearnedDetectorParams& p);

/// The "+motion" detectors ("combined+motion", "learned+motion", with or without :PATH): at
/// most 2 motion peaks cropped per frame, and the lift of LearnedDetectorParams at 8 noise
/// units (a peak of 10 or more passes the pipeline's gate of 0.55). Chosen on the tuning clips
/// 8101 and 8103 (perception/DETECTOR.md, "The motion cue").
inline constexpr int kDefaultMotionProposals = 2;
inline constexpr double kDefaultMotionLiftSnr = 8.0;

/// Parameters of a YOLOv5-layout detector.
struct YoloV5DetectorParams {
  std::string model_path;  ///< ONNX file; output [1, boxes, 5 + classes] (required)
  int input_width = 640;   ///< network input width [px]
  int input_height = 640;  ///< network input height [px]
  /// true: scale keeping the aspect ratio and pad with grey 114 (YOLOv5's letterbox);
  /// false: stretch the image to the input size.
  bool letterbox = true;
  bool swap_rb = true;                 ///< feed RGB (YOLOv5 convention) instead of BGR
  double confidence_threshold = 0.25;  ///< objectness x class score at least this, 0..1
  double nms_iou_threshold = 0.45;     ///< boxes overlapping a better one above this IoU drop
  int class_id = -1;                   ///< class that means "spot"; -1: the best class of a box
  int max_candidates = 8;              ///< at most this many candidates are returned
};

/// Where an image of image_width x image_height lands in a network input (all in pixels).
struct LetterboxGeometry {
  double scale_x = 1.0;    ///< input px per image px along x
  double scale_y = 1.0;    ///< input px per image px along y (== scale_x when letterboxed)
  int pad_left = 0;        ///< grey columns left of the image in the input [px]
  int pad_top = 0;         ///< grey rows above the image in the input [px]
  int resized_width = 0;   ///< width of the scaled image inside the input [px]
  int resized_height = 0;  ///< height of the scaled image inside the input [px]
  /// Input coordinates (continuous, pixel i covers [i, i+1), as YOLOv5 boxes) to an image pixel
  /// (pixel centres at integers, as SpotCandidate::pixel).
  Eigen::Vector2d toImage(const Eigen::Vector2d& input) const;
  /// Inverse of toImage.
  Eigen::Vector2d toInput(const Eigen::Vector2d& image_pixel) const;
};

/// YOLOv5's letterbox (keep_aspect) or a plain stretch. Throws std::invalid_argument on a
/// non-positive size.
LetterboxGeometry computeLetterbox(int image_width, int image_height, int input_width,
                                   int input_height, bool keep_aspect);

/// Parses the part after "yolov5:" of a detector name (config files and --detector):
/// "PATH[,KEY=VALUE]..." with keys input=WxH (input_width x input_height), letterbox=0|1,
/// rgb=0|1 (swap_rb), conf=C (confidence_threshold), iou=I (nms_iou_threshold), class=K
/// (class_id), max=N (max_candidates); omitted keys keep their defaults. Example:
/// "yolov5:/models/best.onnx,input=320x320,conf=0.4". Throws std::invalid_argument naming the
/// spec and the offending entry.
YoloV5DetectorParams parseYoloV5Spec(const std::string& spec);

/// "learned" (or "combined" with add_classical_candidates). Throws std::invalid_argument for a
/// missing, corrupt or wrong-layout model and for invalid parameters.
std::unique_ptr<SpotDetector> makeLearnedDetector(const LearnedDetectorParams& params = {});

/// The crop side [px] the crop network in `model_path` takes (one of 8, 16, ..., 64). Throws
/// std::invalid_argument, naming the file, for a missing or unreadable file or another layout.
int learnedModelCropSide(const std::string& model_path);

/// "yolov5:PATH". Throws std::invalid_argument for a missing, corrupt or wrong-layout model and
/// for invalid parameters.
std::unique_ptr<SpotDetector> makeYoloV5Detector(const YoloV5DetectorParams& params);

}  // namespace laserbt::perception
