#include "perception/learned_detector.h"

#include "perception/crop_cnn.h"
#include "perception/motion_cue.h"
#include "perception/spot_proposals.h"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#ifndef LASERBT_PERCEPTION_MODELS_DIR
#error "LASERBT_PERCEPTION_MODELS_DIR must be defined by perception/CMakeLists.txt"
#endif

namespace laserbt::perception {

namespace {

// The crop sides a model of unknown crop size is probed with [px].
constexpr int kMinCropProbe = 8;
constexpr int kMaxCropProbe = 64;
constexpr int kCropProbeStep = 8;
// LearnedDetectorParams::look_radius_px: at 3 a verified crop costs 13 more crops.
constexpr int kMaxLookRadiusPx = 3;
constexpr int kMaxClippedCores = 4;  // crops per frame at clipped cores, at most
constexpr int kMaxProposalsOption = 64;  // the largest proposals=N of a detector name

// Silences OpenCV's log while it lives (restores the level it found).
class SilentOpenCvLog {
 public:
  SilentOpenCvLog()
      : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~SilentOpenCvLog() { cv::utils::logging::setLogLevel(level_); }
  SilentOpenCvLog(const SilentOpenCvLog&) = delete;
  SilentOpenCvLog& operator=(const SilentOpenCvLog&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
};

/// Runs `net` once on `probe`. A model that cannot take that input is a setup mistake: the
/// message is `failure` and OpenCV's reason.
cv::Mat probeForward(cv::dnn::Net& net, const cv::Mat& probe, const std::string& failure) {
  try {
    net.setInput(probe);
    return net.forward();
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(failure + " (OpenCV: " + e.msg + ")");
  }
}

std::string shapeOf(const cv::Mat& m) {
  std::ostringstream s;
  s << "[";
  for (int i = 0; i < m.dims; ++i) s << (i ? ", " : "") << m.size[i];
  s << "]";
  return s.str();
}

// Reads an ONNX file; missing and unparsable files are setup mistakes.
cv::dnn::Net loadOnnx(const std::string& what, const std::string& path) {
  if (path.empty()) throw std::invalid_argument(what + ": no model file given");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(what + ": model file '" + path + "' does not exist");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(what + ": model file '" + path +
                                "' is not a readable ONNX model (OpenCV: " + e.msg + ")");
  }
  if (net.empty()) {
    throw std::invalid_argument(what + ": model file '" + path + "' holds no network");
  }
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

// `text` as a number when the whole of it is one (std::stod alone accepts "0.5x").
std::optional<double> wholeNumber(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return v;
}

double sigmoid(float logit) { return 1.0 / (1.0 + std::exp(-static_cast<double>(logit))); }

// Two blank (grey) crops of side `side`: the layout probe of a crop network.
cv::Mat blankCrops(int side) {
  const int sizes[] = {2, 3, side, side};
  return cv::Mat(4, sizes, CV_32F, cv::Scalar(0.5));
}

// The crop-network output for the two crops of blankCrops(): (logit, dx, dy) per crop.
bool isCropOutput(const cv::Mat& out) {
  return out.dims == 2 && out.size[0] == 2 && out.size[1] == 3;
}

// True when the network takes blank crops of side `side` and gives the crop-network output;
// `out` is what it gave (empty when OpenCV refused the input).
bool acceptsCrops(cv::dnn::Net& net, int side, cv::Mat& out) {
  try {
    net.setInput(blankCrops(side));
    out = net.forward();
  } catch (const cv::Exception&) {
    out.release();
    return false;
  }
  return isCropOutput(out);
}

// The crop side of a crop network: `crop_px` when it is given (> 0) and the model takes it,
// else the one side in 8, 16, ..., 64 the model takes (a network with a dense head fixes its
// input size). Anything else is a layout error naming the file. OpenCV's own log lines about
// refused sizes are silenced while probing: the error says what was wrong.
int checkedCropSide(cv::dnn::Net& net, const std::string& path, int crop_px,
                    const std::string& what = "learned detector") {
  const std::string file =
      what + ": model file '" + path + "' does not have the crop-network layout: ";
  cv::Mat out;
  if (crop_px > 0) {
    const std::string side = std::to_string(crop_px);
    const std::string expected =
        "expected input [N, 3, " + side + ", " + side + "] and output [N, 3] (spot logit, dx, dy)";
    out = probeForward(
        net, blankCrops(crop_px),
        file + expected + "; running it on a [2, 3, " + side + ", " + side + "] input failed");
    if (!isCropOutput(out)) {
      throw std::invalid_argument(file + expected + ", found output " + shapeOf(out) +
                                  " for N = 2");
    }
    return crop_px;
  }
  std::vector<int> sides;
  std::string outputs;
  {
    const SilentOpenCvLog quiet;
    for (int side = kMinCropProbe; side <= kMaxCropProbe; side += kCropProbeStep) {
      if (acceptsCrops(net, side, out)) {
        sides.push_back(side);
      } else if (!out.empty()) {
        outputs +=
            (outputs.empty() ? "" : ", ") + shapeOf(out) + " for side " + std::to_string(side);
      }
    }
  }
  if (sides.empty()) {
    throw std::invalid_argument(
        file + "expected input [N, 3, S, S] with S one of 8, 16, ..., 64 and output [N, 3] " +
        "(spot logit, dx, dy); " +
        (outputs.empty() ? "it refused every such input" : "it gave " + outputs + " for N = 2"));
  }
  if (sides.size() > 1) {
    std::string list;
    for (int side : sides) list += (list.empty() ? "" : ", ") + std::to_string(side);
    throw std::invalid_argument(what + ": model file '" + path +
                                "' takes crops of several sides (" + list +
                                "): set LearnedDetectorParams::crop_px to the one it was "
                                "trained on");
  }
  return sides.front();
}

// ---------------------------------------------------------------------------------------------
// "learned" / "combined": ranked proposals (perception/spot_proposals.h) + crop network.
class LearnedDetector final : public SpotDetector {
 public:
  explicit LearnedDetector(const LearnedDetectorParams& params)
      : p_(validated(params)),
        proposer_(defaultProposalRankerModel(),
                  {p_.background_window_px, p_.min_peak, p_.suppress_radius_px}) {
    net_ = loadOnnx("learned detector", p_.model_path);
    checkLayout();
    if (p_.own_forward) own_net_ = ownForward(net_, p_.model_path, p_.crop_px, "learned detector");
    if (p_.add_classical_candidates) classical_ = makeClassicalDetector(p_.classical);
    if (!p_.verifier_path.empty()) {
      const std::string what = "learned detector, verifier";
      verifier_ = loadOnnx(what, p_.verifier_path);
      verifier_side_ = checkedCropSide(verifier_, p_.verifier_path, 0, what);
      if (p_.own_forward)
        own_verifier_ = ownForward(verifier_, p_.verifier_path, verifier_side_, what);
    }
    if (p_.motion_proposals > 0) {
      MotionCueParams m = p_.motion;
      m.max_peaks = p_.motion_proposals;
      motion_ = std::make_unique<MotionCue>(m);
    }
  }

  void reset() override {
    if (motion_) motion_->reset();
  }

  std::string name() const override {
    const std::string base = p_.add_classical_candidates ? "combined" : "learned";
    std::string named =
        p_.model_path == defaultLearnedModelPath() ? base : base + ":" + p_.model_path;
    const LearnedDetectorParams defaults;
    const auto number = [](double v) {
      std::ostringstream s;
      s << v;
      return s.str();
    };
    if (p_.verifier_path.empty()) {
      named += ",verifier=none";
    } else {
      if (p_.verifier_path != defaultVerifierModelPath()) named += ",verifier=" + p_.verifier_path;
      if (p_.verifier_weight != defaults.verifier_weight)
        named += ",verifier_weight=" + number(p_.verifier_weight);
      if (p_.look_radius_px != defaults.look_radius_px)
        named += ",look_radius=" + std::to_string(p_.look_radius_px);
      if (p_.look_radius_px > 0 && p_.look_weight != defaults.look_weight)
        named += ",look_weight=" + number(p_.look_weight);
    }
    if (p_.clipped_cores != defaults.clipped_cores)
      named += ",cores=" + std::to_string(p_.clipped_cores);
    const int default_proposals =
        p_.add_classical_candidates ? combinedDetectorParams().proposals : defaults.proposals;
    if (p_.proposals != default_proposals) named += ",proposals=" + std::to_string(p_.proposals);
    if (!p_.own_forward) named += ",forward=opencv";
    return p_.motion_proposals > 0 ? named + "+motion" : named;
  }

  DetectStatus detect(const drivers::ColorImage& image,
                      std::vector<SpotCandidate>& candidates) override {
    candidates.clear();
    if (!image.wellFormed()) {
      return DetectStatus::kInvalidImage;
    }
    centres_.clear();
    proposeSpots(image);  // none for an image smaller than 2x2
    if (classical_) {
      classical_->detect(image, classical_candidates_);
      for (const SpotCandidate& c : classical_candidates_) {
        addClassicalCentre(static_cast<int>(std::lround(c.pixel.x())),
                           static_cast<int>(std::lround(c.pixel.y())), c.confidence);
      }
    }
    if (motion_) {
      motion_->observe(image, motion_peaks_);
      for (const MotionPeak& m : motion_peaks_) addMotionCentre(m);
    }
    if (centres_.empty()) return DetectStatus::kOk;
    runNetwork(image, centres_, out_);
    // The verifier crops at the refined pixel itself, so with one the second look is not taken
    // (the same figures on validation, one forward pass fewer: perception/models/README.md).
    if (verifier_.empty()) {
      recentre(image);
    } else {
      verify(image);
    }
    refine(candidates);
    return DetectStatus::kOk;
  }

 private:
  struct Centre {
    int x = 0, y = 0;       // full-resolution crop centre [px]
    double prior = -1.0;    // classical confidence, negative without a classical candidate
    bool proposal = false;  // a ranked proposal (else a classical candidate's own crop)
    double motion = 0.0;    // height of a motion peak here [noise units], 0 without one
  };

  // The parameters, checked before any member is built from them (the proposer checks its
  // own again: it is usable alone).
  static const LearnedDetectorParams& validated(const LearnedDetectorParams& p) {
    const auto bad = [](const std::string& what) {
      throw std::invalid_argument("learned detector: " + what);
    };
    if (p.crop_px != 0 && (p.crop_px < 4 || p.crop_px % 2 != 0)) {
      bad("crop_px must be 0 (from the model) or even and >= 4, got " + std::to_string(p.crop_px));
    }
    if (p.background_window_px < 3 || p.background_window_px % 2 == 0) {
      bad("background_window_px must be odd and >= 3, got " +
          std::to_string(p.background_window_px));
    }
    if (p.proposals < 0 || p.max_candidates < 1) {
      bad("proposals must be >= 0 and max_candidates >= 1, got " + std::to_string(p.proposals) +
          " and " + std::to_string(p.max_candidates));
    }
    if (p.clipped_cores < 0 || p.clipped_cores > kMaxClippedCores) {
      bad("clipped_cores must be 0 to " + std::to_string(kMaxClippedCores) + ", got " +
          std::to_string(p.clipped_cores));
    }
    try {
      checkClippedCoreParams(p.cores);
    } catch (const std::invalid_argument& e) {
      bad(e.what());
    }
    if (p.motion_proposals < 0 || !(p.motion_lift_snr >= 0.0) ||
        !(p.motion_lift_floor >= 0.0 && p.motion_lift_floor <= 1.0)) {
      std::ostringstream s;
      s << "motion_proposals and motion_lift_snr must be >= 0 and motion_lift_floor in [0, 1], "
           "got "
        << p.motion_proposals << ", " << p.motion_lift_snr << " and " << p.motion_lift_floor;
      bad(s.str());
    }
    if (!(p.verify_min_confidence >= 0.0 && p.verify_min_confidence <= 1.0) ||
        !(p.verifier_weight >= 0.0 && p.verifier_weight <= 1.0)) {
      std::ostringstream s;
      s << "verify_min_confidence and verifier_weight must be in [0, 1], got "
        << p.verify_min_confidence << " and " << p.verifier_weight;
      bad(s.str());
    }
    if (p.look_radius_px < 0 || p.look_radius_px > kMaxLookRadiusPx ||
        !(p.look_weight >= 0.0 && p.look_weight <= 1.0)) {
      std::ostringstream s;
      s << "look_radius_px must be 0 to " << kMaxLookRadiusPx << " and look_weight in [0, 1], got "
        << p.look_radius_px << " and " << p.look_weight;
      bad(s.str());
    }
    if (!(p.recentre_min_confidence >= 0.0 && p.recentre_min_confidence <= 1.0) ||
        !(p.recentre_min_offset_px >= 0.0)) {
      std::ostringstream s;
      s << "recentre_min_confidence must be in [0, 1] and recentre_min_offset_px >= 0, got "
        << p.recentre_min_confidence << " and " << p.recentre_min_offset_px;
      bad(s.str());
    }
    return p;
  }

  void checkLayout() { p_.crop_px = checkedCropSide(net_, p_.model_path, p_.crop_px); }

  // Our own forward pass of `net` when it is of the crop-network family, else none (OpenCV DNN
  // runs it). Both passes must agree on probe crops: pseudo-random bytes and flat grey, white
  // and black crops. The tolerance is far above float rounding (about 1e-5 on the shipped
  // models) and far below anything that moves a decision.
  static std::unique_ptr<CropCnn> ownForward(cv::dnn::Net& net, const std::string& path, int side,
                                             const std::string& what) {
    std::optional<CropCnnLayers> layers = readCropCnnLayers(path, side);
    if (!layers) return nullptr;
    std::unique_ptr<CropCnn> own;
    try {
      own = std::make_unique<CropCnn>(std::move(*layers));
    } catch (const std::invalid_argument&) {
      return nullptr;  // a width our kernels do not take: OpenCV DNN runs it
    }
    constexpr int kProbes = 5;
    const std::size_t crop = static_cast<std::size_t>(side) * side * 3;
    std::vector<std::uint8_t> bytes(kProbes * crop);
    std::uint32_t state = 12345u;
    for (std::size_t i = 0; i < 2 * crop; ++i) {
      state = state * 1664525u + 1013904223u;  // a fixed LCG: the same probe on every load
      bytes[i] = static_cast<std::uint8_t>(state >> 24);
    }
    std::fill(bytes.begin() + 2 * crop, bytes.begin() + 3 * crop, 128);
    std::fill(bytes.begin() + 3 * crop, bytes.begin() + 4 * crop, 255);
    std::fill(bytes.begin() + 4 * crop, bytes.end(), 0);
    const int sizes[] = {kProbes, 3, side, side};
    cv::Mat blob(4, sizes, CV_32F);
    fillBlob(bytes.data(), kProbes, side, blob.ptr<float>());
    const cv::Mat expected =
        probeForward(net, blob, what + ": model file '" + path + "' failed on the probe crops");
    std::vector<float> got(kProbes * 3);
    own->forward(bytes.data(), kProbes, got.data());
    for (int i = 0; i < kProbes * 3; ++i) {
      const float e = expected.ptr<float>()[i];
      if (!(std::abs(got[static_cast<std::size_t>(i)] - e) <= 1e-3f * (1.0f + std::abs(e)))) {
        std::ostringstream s;
        s << what << ": model file '" << path << "': laserbt's forward pass gives "
          << got[static_cast<std::size_t>(i)] << " where OpenCV DNN gives " << e << " (probe crop "
          << i / 3 << ", output " << i % 3 << "); select forward=opencv to run it with OpenCV DNN";
        throw std::invalid_argument(s.str());
      }
    }
    return own;
  }

  // `n` crops of side `s`, B, G, R bytes per pixel (CropCnn's input) -> the [n, 3, s, s] blob of
  // their values / 255 that OpenCV DNN is given.
  static void fillBlob(const std::uint8_t* bytes, int n, int s, float* blob) {
    const std::size_t plane = static_cast<std::size_t>(s) * s;
    for (int i = 0; i < n; ++i) {
      const std::uint8_t* crop = bytes + static_cast<std::size_t>(i) * plane * 3;
      float* dst = blob + static_cast<std::size_t>(i) * plane * 3;
      for (std::size_t o = 0; o < plane; ++o) {
        for (int c = 0; c < 3; ++c) dst[c * plane + o] = crop[o * 3 + c] * (1.0f / 255.0f);
      }
    }
  }

  // A ranked proposal is judged by the network alone, as in "learned", even beside a classical
  // candidate; only a place no proposal reached must also convince the classical model (the
  // geometric mean in refine()). Dropping proposals beside classical candidates instead cost 9
  // of 958 validation spots (perception/models/README.md). A classical candidate within 1 px of
  // a proposal (the proposals sit on every other pixel) shares its crop and may only raise its
  // confidence; classical candidates closer than the proposals' separation share one crop.
  void addClassicalCentre(int cx, int cy, double confidence) {
    for (Centre& c : centres_) {
      const int dx = std::abs(c.x - cx), dy = std::abs(c.y - cy);
      if (c.proposal && dx <= 1 && dy <= 1) {
        c.prior = std::max(c.prior, confidence);
        return;
      }
      if (!c.proposal && dx <= 2 * p_.suppress_radius_px && dy <= 2 * p_.suppress_radius_px) {
        return;
      }
    }
    centres_.push_back({cx, cy, confidence, false});
  }

  // A motion peak is one more place to look, judged like a ranked proposal, and its height may
  // lift the network's confidence there (refine()): it says that light a pointer could have
  // added appeared, not that it is a spot (motion_cue.h). A crop within 1 px already covers it.
  void addMotionCentre(const MotionPeak& m) {
    const int cx = static_cast<int>(std::lround(m.pixel.x()));
    const int cy = static_cast<int>(std::lround(m.pixel.y()));
    for (Centre& c : centres_) {
      if (std::abs(c.x - cx) <= 1 && std::abs(c.y - cy) <= 1) {
        c.motion = std::max(c.motion, m.snr);
        c.proposal = true;
        return;
      }
    }
    centres_.push_back({cx, cy, -1.0, true, m.snr});
  }

  // The proposer already keeps its proposals apart (suppress_radius_px).
  // The clipped cores (LearnedDetectorParams::clipped_cores) come from the same maps.
  void proposeSpots(const drivers::ColorImage& image) {
    proposer_.propose(image, p_.proposals, proposals_);
    for (const auto& q : proposals_) centres_.push_back({q[0], q[1], -1.0, true});
    if (p_.clipped_cores <= 0) return;
    proposer_.clippedCores(p_.cores, p_.clipped_cores + static_cast<int>(proposals_.size()),
                           cores_);
    const int r = 2 * p_.suppress_radius_px;
    int added = 0;
    for (const auto& q : cores_) {
      if (added >= p_.clipped_cores) break;
      const bool near = std::any_of(proposals_.begin(), proposals_.end(), [&](const auto& t) {
        return std::abs(q[0] - t[0]) <= r && std::abs(q[1] - t[1]) <= r;
      });
      if (near) continue;
      centres_.push_back({q[0], q[1], -1.0, true});
      ++added;
    }
  }

  // Crops at `centres` -> out: one row (logit, dx, dy) per centre.
  void runNetwork(const drivers::ColorImage& image, const std::vector<Centre>& centres,
                  cv::Mat& out) {
    runNet(net_, own_net_.get(), p_.crop_px, image, centres, out);
  }
  // Crops of side `s` at `centres` (edges replicated) through `own` when given, else `net`
  // -> out.
  void runNet(cv::dnn::Net& net, CropCnn* own, int s, const drivers::ColorImage& image,
              const std::vector<Centre>& centres, cv::Mat& out) {
    const int n = static_cast<int>(centres.size());
    const std::size_t crop_bytes = static_cast<std::size_t>(s) * s * 3;
    crops_.resize(static_cast<std::size_t>(n) * crop_bytes);
    for (int i = 0; i < n; ++i) {
      const int cx = centres[static_cast<std::size_t>(i)].x;
      const int cy = centres[static_cast<std::size_t>(i)].y;
      std::uint8_t* crop = crops_.data() + static_cast<std::size_t>(i) * crop_bytes;
      const int x0 = cx - s / 2;
      const bool inside = x0 >= 0 && x0 + s <= image.width;
      for (int j = 0; j < s; ++j) {
        const int y = std::clamp(cy - s / 2 + j, 0, image.height - 1);
        const std::uint8_t* row = image.bgr.data() + static_cast<std::size_t>(y) * image.width * 3;
        std::uint8_t* dst = crop + static_cast<std::size_t>(j) * s * 3;
        if (inside) {
          std::copy(row + static_cast<std::size_t>(x0) * 3,
                    row + static_cast<std::size_t>(x0 + s) * 3, dst);
          continue;
        }
        for (int i2 = 0; i2 < s; ++i2) {
          const int x = std::clamp(x0 + i2, 0, image.width - 1);
          std::copy(row + static_cast<std::size_t>(x) * 3,
                    row + static_cast<std::size_t>(x) * 3 + 3,
                    dst + static_cast<std::size_t>(i2) * 3);
        }
      }
    }
    if (own != nullptr) {
      out.create(n, 3, CV_32F);
      own->forward(crops_.data(), n, out.ptr<float>());
      return;
    }
    const int sizes[] = {n, 3, s, s};
    blob_.create(4, sizes, CV_32F);
    fillBlob(crops_.data(), n, s, blob_.ptr<float>());
    net.setInput(blob_);
    net.forward().copyTo(out);
  }

  // The crops of out_ with a confidence of at least `min_confidence` and a refined spot at least
  // `min_offset_px` from the crop centre, centred again at the refined pixel: second_ (their
  // row in out_ in second_rows_). False when there is none.
  bool lookAgain(const drivers::ColorImage& image, double min_confidence, double min_offset_px) {
    second_.clear();
    second_rows_.clear();
    for (int i = 0; i < out_.size[0]; ++i) {
      const float* o = out_.ptr<float>(i);
      if (sigmoid(o[0]) < min_confidence) continue;
      if (std::hypot(o[1], o[2]) < min_offset_px) continue;
      Centre c = centres_[static_cast<std::size_t>(i)];
      c.x = std::clamp(c.x + static_cast<int>(std::lround(o[1])), 0, image.width - 1);
      c.y = std::clamp(c.y + static_cast<int>(std::lround(o[2])), 0, image.height - 1);
      second_.push_back(c);
      second_rows_.push_back(i);
    }
    return !second_.empty();
  }

  // A second look where the network put the spot off the crop centre: the crop is taken again
  // centred at the refined pixel, and that view's output replaces the first (not the larger of
  // the two: on validation that added false positives). The network's confidence can swing
  // from 0.03 to 0.8 between crops a pixel or two apart on a faint or ambiguous spot; the
  // centred view is the one its training saw most. Validation (perception/models/README.md):
  // recall 0.934 -> 0.941, false-positive rate 0.0129 -> 0.0103 for "combined".
  void recentre(const drivers::ColorImage& image) {
    if (p_.recentre_min_confidence <= 0.0) return;
    if (!lookAgain(image, p_.recentre_min_confidence, p_.recentre_min_offset_px)) return;
    runNetwork(image, second_, second_out_);
    for (std::size_t j = 0; j < second_.size(); ++j) {
      float* first = out_.ptr<float>(second_rows_[j]);
      const float* again = second_out_.ptr<float>(static_cast<int>(j));
      centres_[static_cast<std::size_t>(second_rows_[j])] = second_[j];
      std::copy(again, again + 3, first);
    }
  }

  // The verifier (LearnedDetectorParams::verifier_path) re-judges the crops the first network
  // did not rule out, centred at its refined pixel.
  void verify(const drivers::ColorImage& image) {
    if (!lookAgain(image, p_.verify_min_confidence, 0.0)) return;
    runNet(verifier_, own_verifier_.get(), verifier_side_, image, second_, second_out_);
    lookAround(image);
    for (std::size_t j = 0; j < second_.size(); ++j) {
      float* first = out_.ptr<float>(second_rows_[j]);
      const float* again = second_out_.ptr<float>(static_cast<int>(j));
      const auto w = static_cast<float>(p_.verifier_weight);
      first[0] = (1.0f - w) * first[0] + w * again[0];
    }
  }

  // The first network on the crops centred at each second_ pixel and at the pixels up to
  // look_radius_px from it along each axis (a plus): its position in out_ becomes their mean,
  // its logit the weighted mean of its first view's and theirs (look_weight). A neighbour
  // beyond the image edge is clamped to it, as the crops' pixels are.
  void lookAround(const drivers::ColorImage& image) {
    const int r = p_.look_radius_px;
    if (r <= 0) return;
    const std::size_t n = second_.size();
    around_.clear();
    const auto add = [&](int dx, int dy) {
      for (const Centre& c : second_) {
        Centre v = c;
        v.x = std::clamp(c.x + dx, 0, image.width - 1);
        v.y = std::clamp(c.y + dy, 0, image.height - 1);
        around_.push_back(v);
      }
    };
    add(0, 0);
    for (int d = 1; d <= r; ++d) {
      add(-d, 0);
      add(d, 0);
      add(0, -d);
      add(0, d);
    }
    runNetwork(image, around_, around_out_);
    const std::size_t views = around_.size() / n;
    for (std::size_t j = 0; j < n; ++j) {
      double logit = 0.0, x = 0.0, y = 0.0;
      for (std::size_t v = 0; v < views; ++v) {
        const std::size_t k = v * n + j;
        const float* o = around_out_.ptr<float>(static_cast<int>(k));
        logit += o[0];
        x += around_[k].x + o[1];
        y += around_[k].y + o[2];
      }
      const auto count = static_cast<double>(views);
      const Centre& c = centres_[static_cast<std::size_t>(second_rows_[j])];
      float* first = out_.ptr<float>(second_rows_[j]);
      const auto w = static_cast<float>(p_.look_weight);
      first[0] = (1.0f - w) * first[0] + w * static_cast<float>(logit / count);
      first[1] = static_cast<float>(x / count - c.x);
      first[2] = static_cast<float>(y / count - c.y);
    }
  }

  void refine(std::vector<SpotCandidate>& candidates) {
    refined_.clear();
    for (int i = 0; i < out_.size[0]; ++i) {
      const float* o = out_.ptr<float>(i);
      const Centre& centre = centres_[static_cast<std::size_t>(i)];
      const double network = sigmoid(o[0]);
      double confidence = network;
      if (centre.prior >= 0.0) {
        // Combined: a classical candidate must convince both models (geometric mean); at a
        // proposal the network's own confidence stands.
        const double both = std::sqrt(network * centre.prior);
        confidence = centre.proposal ? std::max(network, both) : both;
      }
      if (centre.motion > 0.0 && p_.motion_lift_snr > 0.0 && network >= p_.motion_lift_floor) {
        // Light a pointer could have added, newly, where the network does not rule a spot out.
        confidence = std::max(confidence, centre.motion / (centre.motion + p_.motion_lift_snr));
      }
      if (confidence < p_.min_confidence) continue;
      SpotCandidate c;
      c.pixel = Eigen::Vector2d(centre.x + o[1], centre.y + o[2]);
      c.confidence = confidence;
      refined_.push_back(c);
    }
    std::stable_sort(
        refined_.begin(), refined_.end(),
        [](const SpotCandidate& a, const SpotCandidate& b) { return a.confidence > b.confidence; });
    const double r2 = p_.merge_radius_px * p_.merge_radius_px;
    for (const SpotCandidate& c : refined_) {
      if (static_cast<int>(candidates.size()) >= p_.max_candidates) break;
      const bool dup = std::any_of(candidates.begin(), candidates.end(), [&](const auto& k) {
        return (k.pixel - c.pixel).squaredNorm() <= r2;
      });
      if (!dup) candidates.push_back(c);
    }
  }

  LearnedDetectorParams p_;
  cv::dnn::Net net_;
  std::unique_ptr<SpotDetector> classical_;
  std::vector<SpotCandidate> classical_candidates_, refined_;
  std::vector<Centre> centres_, second_, around_;
  std::vector<int> second_rows_;
  SpotProposer proposer_;
  std::vector<std::array<int, 2>> proposals_, cores_;
  std::unique_ptr<MotionCue> motion_;
  std::vector<MotionPeak> motion_peaks_;
  cv::Mat blob_, out_, second_out_, around_out_;
  std::vector<std::uint8_t> crops_;
  cv::dnn::Net verifier_;
  int verifier_side_ = 0;
  std::unique_ptr<CropCnn> own_net_, own_verifier_;  // none: OpenCV DNN runs that network
};

// ---------------------------------------------------------------------------------------------
// "yolov5:PATH".
class YoloV5Detector final : public SpotDetector {
 public:
  explicit YoloV5Detector(const YoloV5DetectorParams& params) : p_(params) {
    if (p_.input_width <= 0 || p_.input_height <= 0 || p_.max_candidates < 1 ||
        !(p_.nms_iou_threshold > 0.0 && p_.nms_iou_threshold <= 1.0)) {
      throw std::invalid_argument(
          "yolov5 detector: input size must be positive (got " + std::to_string(p_.input_width) +
          "x" + std::to_string(p_.input_height) + "), max_candidates >= 1 (got " +
          std::to_string(p_.max_candidates) + ") and nms_iou_threshold in (0, 1] (got " +
          std::to_string(p_.nms_iou_threshold) + ")");
    }
    net_ = loadOnnx("yolov5 detector", p_.model_path);
    checkLayout();
  }

  std::string name() const override { return "yolov5:" + p_.model_path; }

  DetectStatus detect(const drivers::ColorImage& image,
                      std::vector<SpotCandidate>& candidates) override {
    candidates.clear();
    if (!image.wellFormed()) {
      return DetectStatus::kInvalidImage;
    }
    const LetterboxGeometry g =
        computeLetterbox(image.width, image.height, p_.input_width, p_.input_height, p_.letterbox);
    const cv::Mat bgr(image.height, image.width, CV_8UC3,
                      const_cast<std::uint8_t*>(image.bgr.data()));
    input_.create(p_.input_height, p_.input_width, CV_8UC3);
    input_.setTo(cv::Scalar(114, 114, 114));
    cv::resize(bgr, resized_, cv::Size(g.resized_width, g.resized_height), 0, 0, cv::INTER_LINEAR);
    resized_.copyTo(input_(cv::Rect(g.pad_left, g.pad_top, g.resized_width, g.resized_height)));
    cv::dnn::blobFromImage(input_, blob_, 1.0 / 255.0, cv::Size(), cv::Scalar(), p_.swap_rb, false,
                           CV_32F);
    net_.setInput(blob_);
    const cv::Mat out = net_.forward();
    decode(out, g, candidates);
    return DetectStatus::kOk;
  }

 private:
  void checkLayout() {
    const std::string expected = "expected input [1, 3, " + std::to_string(p_.input_height) + ", " +
                                 std::to_string(p_.input_width) +
                                 "] and output [1, boxes, 5 + classes] (cx, cy, w, h, "
                                 "objectness, class scores)";
    const int sizes[] = {1, 3, p_.input_height, p_.input_width};
    cv::Mat probe(4, sizes, CV_32F, cv::Scalar(114.0 / 255.0));
    const cv::Mat out = probeForward(net_, probe,
                                     "yolov5 detector: model file '" + p_.model_path +
                                         "' does not have the YOLOv5 layout: " + expected +
                                         "; running it on that input failed");
    if (out.dims != 3 || out.size[0] != 1 || out.size[2] < 6) {
      throw std::invalid_argument("yolov5 detector: model file '" + p_.model_path +
                                  "' does not have the YOLOv5 layout: " + expected +
                                  ", found output " + shapeOf(out));
    }
    classes_ = out.size[2] - 5;
    if (p_.class_id >= classes_) {
      throw std::invalid_argument("yolov5 detector: class_id " + std::to_string(p_.class_id) +
                                  " but model file '" + p_.model_path + "' has " +
                                  std::to_string(classes_) + " classes");
    }
  }

  void decode(const cv::Mat& out, const LetterboxGeometry& g,
              std::vector<SpotCandidate>& candidates) {
    boxes_.clear();
    scores_.clear();
    const int rows = out.size[1], cols = out.size[2];
    const float* data = out.ptr<float>();
    for (int i = 0; i < rows; ++i) {
      const float* r = data + static_cast<std::size_t>(i) * cols;
      const float objectness = r[4];
      if (objectness < p_.confidence_threshold) continue;
      float cls = 0.0f;
      if (p_.class_id >= 0) {
        cls = r[5 + p_.class_id];
      } else {
        cls = *std::max_element(r + 5, r + cols);
      }
      const float confidence = objectness * cls;
      if (confidence < p_.confidence_threshold) continue;
      boxes_.emplace_back(r[0] - 0.5 * r[2], r[1] - 0.5 * r[3], r[2], r[3]);
      scores_.push_back(confidence);
    }
    keep_.clear();
    cv::dnn::NMSBoxes(boxes_, scores_, static_cast<float>(p_.confidence_threshold),
                      static_cast<float>(p_.nms_iou_threshold), keep_);
    std::stable_sort(keep_.begin(), keep_.end(), [&](int a, int b) {
      return scores_[static_cast<std::size_t>(a)] > scores_[static_cast<std::size_t>(b)];
    });
    for (const int k : keep_) {
      if (static_cast<int>(candidates.size()) >= p_.max_candidates) break;
      const cv::Rect2d& b = boxes_[static_cast<std::size_t>(k)];
      SpotCandidate c;
      c.pixel = g.toImage(Eigen::Vector2d(b.x + 0.5 * b.width, b.y + 0.5 * b.height));
      c.confidence = scores_[static_cast<std::size_t>(k)];
      c.radius_px = 0.25 * (b.width / g.scale_x + b.height / g.scale_y);
      candidates.push_back(c);
    }
  }

  YoloV5DetectorParams p_;
  cv::dnn::Net net_;
  int classes_ = 0;
  cv::Mat input_, resized_, blob_;
  std::vector<cv::Rect2d> boxes_;
  std::vector<float> scores_;
  std::vector<int> keep_;
};

}  // namespace

std::string defaultLearnedModelPath() {
  return std::string(LASERBT_PERCEPTION_MODELS_DIR) + "/spot_crop_cnn.onnx";
}

std::string defaultVerifierModelPath() {
  return std::string(LASERBT_PERCEPTION_MODELS_DIR) + "/spot_crop_cnn32.onnx";
}

Eigen::Vector2d LetterboxGeometry::toImage(const Eigen::Vector2d& input) const {
  return {(input.x() - pad_left) / scale_x - 0.5, (input.y() - pad_top) / scale_y - 0.5};
}

Eigen::Vector2d LetterboxGeometry::toInput(const Eigen::Vector2d& image_pixel) const {
  return {(image_pixel.x() + 0.5) * scale_x + pad_left,
          (image_pixel.y() + 0.5) * scale_y + pad_top};
}

LetterboxGeometry computeLetterbox(int image_width, int image_height, int input_width,
                                   int input_height, bool keep_aspect) {
  if (image_width <= 0 || image_height <= 0 || input_width <= 0 || input_height <= 0) {
    throw std::invalid_argument("computeLetterbox: sizes must be positive, got image " +
                                std::to_string(image_width) + "x" + std::to_string(image_height) +
                                ", input " + std::to_string(input_width) + "x" +
                                std::to_string(input_height));
  }
  LetterboxGeometry g;
  if (!keep_aspect) {
    g.resized_width = input_width;
    g.resized_height = input_height;
  } else {
    // YOLOv5: one scale for both axes, the scaled image centred, padding split evenly.
    const double r = std::min(static_cast<double>(input_width) / image_width,
                              static_cast<double>(input_height) / image_height);
    g.resized_width = std::clamp(static_cast<int>(std::lround(image_width * r)), 1, input_width);
    g.resized_height = std::clamp(static_cast<int>(std::lround(image_height * r)), 1, input_height);
    g.pad_left = (input_width - g.resized_width) / 2;
    g.pad_top = (input_height - g.resized_height) / 2;
  }
  g.scale_x = static_cast<double>(g.resized_width) / image_width;
  g.scale_y = static_cast<double>(g.resized_height) / image_height;
  return g;
}

YoloV5DetectorParams parseYoloV5Spec(const std::string& spec) {
  YoloV5DetectorParams p;
  std::vector<std::string> parts;
  std::stringstream ss(spec);
  for (std::string part; std::getline(ss, part, ',');) parts.push_back(part);
  if (parts.empty() || parts.front().empty()) {
    throw std::invalid_argument("yolov5 detector spec '" + spec + "': no model file given");
  }
  p.model_path = parts.front();
  const auto bad = [&](const std::string& entry, const std::string& why) {
    throw std::invalid_argument("yolov5 detector spec '" + spec + "': entry '" + entry + "' " +
                                why +
                                " (known keys: input=WxH, letterbox=0|1, rgb=0|1, conf, iou, "
                                "class, max)");
  };
  const auto number = [&](const std::string& entry, const std::string& text) {
    const std::optional<double> v = wholeNumber(text);
    if (!v) bad(entry, "has a value that is not a number");
    return *v;
  };
  const auto integer = [&](const std::string& entry, const std::string& text) {
    const double v = number(entry, text);
    if (v != std::floor(v)) bad(entry, "has a value that is not an integer");
    return static_cast<int>(v);
  };
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& entry = parts[i];
    const auto eq = entry.find('=');
    if (eq == std::string::npos) bad(entry, "is not KEY=VALUE");
    const std::string key = entry.substr(0, eq), value = entry.substr(eq + 1);
    if (key == "input") {
      const auto x = value.find('x');
      if (x == std::string::npos) bad(entry, "must be WxH");
      p.input_width = integer(entry, value.substr(0, x));
      p.input_height = integer(entry, value.substr(x + 1));
    } else if (key == "letterbox" || key == "rgb") {
      if (value != "0" && value != "1") bad(entry, "must be 0 or 1");
      (key == "letterbox" ? p.letterbox : p.swap_rb) = value == "1";
    } else if (key == "conf") {
      p.confidence_threshold = number(entry, value);
    } else if (key == "iou") {
      p.nms_iou_threshold = number(entry, value);
    } else if (key == "class") {
      p.class_id = integer(entry, value);
    } else if (key == "max") {
      p.max_candidates = integer(entry, value);
    } else {
      bad(entry, "has an unknown key");
    }
  }
  return p;
}

void applyLearnedDetectorOptions(const std::string& options, const std::string& name,
                                 LearnedDetectorParams& p) {
  const auto bad = [&](const std::string& entry, const std::string& why) {
    return std::invalid_argument("spot detector '" + name + "': option '" + entry + "' " + why +
                                 "; options are verifier=PATH, verifier=none, "
                                 "verifier_weight=W (0 to 1), look_radius=R (0 to 3), "
                                 "look_weight=W (0 to 1), cores=N (0 to " +
                                 std::to_string(kMaxClippedCores) + "), proposals=N (0 to " +
                                 std::to_string(kMaxProposalsOption) +
                                 ") and forward=own|opencv");
  };
  // A count: a whole number from 0 to `most`, the whole of the value.
  const auto count = [&](const std::string& entry, const std::string& value, int most) {
    const std::optional<double> n = wholeNumber(value);
    if (!n || !(*n >= 0.0 && *n <= most) || *n != std::floor(*n)) {
      throw bad(entry, "is not a whole number from 0 to " + std::to_string(most));
    }
    return static_cast<int>(*n);
  };
  // A weight: a number from 0 to 1, the whole of the value.
  const auto weight = [&](const std::string& entry, const std::string& value) {
    const std::optional<double> w = wholeNumber(value);
    if (!w || !(*w >= 0.0 && *w <= 1.0)) throw bad(entry, "is not 0 to 1");
    return *w;
  };
  std::size_t start = 0;
  while (start <= options.size()) {
    const auto end = std::min(options.find(',', start), options.size());
    const std::string entry = options.substr(start, end - start);
    const auto eq = entry.find('=');
    const std::string key = entry.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : entry.substr(eq + 1);
    if (eq == std::string::npos || value.empty()) throw bad(entry, "needs KEY=VALUE");
    if (key == "forward") {
      if (value != "own" && value != "opencv") throw bad(entry, "is not own or opencv");
      p.own_forward = value == "own";
    } else if (key == "verifier") {
      p.verifier_path = value == "none" ? std::string() : value;
    } else if (key == "look_radius") {
      p.look_radius_px = count(entry, value, kMaxLookRadiusPx);
    } else if (key == "cores") {
      p.clipped_cores = count(entry, value, kMaxClippedCores);
    } else if (key == "proposals") {
      p.proposals = count(entry, value, kMaxProposalsOption);
    } else if (key == "look_weight") {
      p.look_weight = weight(entry, value);
    } else if (key == "verifier_weight") {
      p.verifier_weight = weight(entry, value);
    } else {
      throw bad(entry, "is unknown");
    }
    start = end + 1;
  }
}

LearnedDetectorParams combinedDetectorParams(const std::string& model_path) {
  LearnedDetectorParams p;
  p.model_path = model_path;
  p.add_classical_candidates = true;
  p.proposals = 8;
  // The ranked proposals already cover what the classical stage's later seeds found: its 12
  // strongest seeds (of 48 when it runs alone) lose nothing on validation and save 0.3 ms.
  p.classical.max_seeds = 12;
  return p;
}

int learnedModelCropSide(const std::string& model_path) {
  cv::dnn::Net net = loadOnnx("learned detector", model_path);
  return checkedCropSide(net, model_path, 0);
}

std::unique_ptr<SpotDetector> makeLearnedDetector(const LearnedDetectorParams& params) {
  return std::make_unique<LearnedDetector>(params);
}

std::unique_ptr<SpotDetector> makeYoloV5Detector(const YoloV5DetectorParams& params) {
  return std::make_unique<YoloV5Detector>(params);
}

}  // namespace laserbt::perception
