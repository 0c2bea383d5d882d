#include "perception/learned_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/scene.h"
#include "perception/crop_cnn.h"
#include "perception/motion_cue.h"
#include "synthetic_images.h"
#include "tests/error_message.h"
#include "tests/scratch_dir.h"

namespace laserbt::perception {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace laserbt::perception::testing;
using laserbt::test_support::errorOf;

const std::string kModels = LASERBT_PERCEPTION_MODELS_DIR;
const std::string kTinyYolo = kModels + "/tiny_yolov5_layout.onnx";
const std::string kCrop32 = kModels + "/spot_crop_cnn32.onnx";

// Pure red disc of radius r [px] centred at (cx, cy) (pixel centres at integers).
void drawRedDisc(drivers::ColorImage& img, double cx, double cy, double r) {
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (std::hypot(x - cx, y - cy) > r) continue;
      std::uint8_t* p = &img.bgr[3 * (static_cast<std::size_t>(y) * img.width + x)];
      p[0] = 0;
      p[1] = 0;
      p[2] = 255;
    }
  }
}

TEST(Letterbox, LandscapeImageIsScaledToFitAndPaddedTopAndBottom) {
  const LetterboxGeometry g = computeLetterbox(640, 480, 128, 128, true);
  EXPECT_DOUBLE_EQ(g.scale_x, 0.2);
  EXPECT_DOUBLE_EQ(g.scale_y, 0.2);
  EXPECT_EQ(g.resized_width, 128);
  EXPECT_EQ(g.resized_height, 96);
  EXPECT_EQ(g.pad_left, 0);
  EXPECT_EQ(g.pad_top, 16);
  // Input pixel (continuous) 42, 50 is image column 42 / 0.2 - 0.5, row (50 - 16) / 0.2 - 0.5.
  const Eigen::Vector2d p = g.toImage({42.0, 50.0});
  EXPECT_NEAR(p.x(), 209.5, 1e-12);
  EXPECT_NEAR(p.y(), 169.5, 1e-12);
  EXPECT_TRUE(g.toInput(p).isApprox(Eigen::Vector2d(42.0, 50.0), 1e-12));
  // The image's corners land on the padded band's edges.
  EXPECT_TRUE(g.toInput({-0.5, -0.5}).isApprox(Eigen::Vector2d(0.0, 16.0), 1e-12));
  EXPECT_TRUE(g.toInput({639.5, 479.5}).isApprox(Eigen::Vector2d(128.0, 112.0), 1e-12));
}

TEST(Letterbox, PortraitImagePadsLeftAndRightAndUpscales) {
  const LetterboxGeometry g = computeLetterbox(300, 600, 640, 640, true);
  EXPECT_DOUBLE_EQ(g.scale_x, 320.0 / 300.0);
  EXPECT_EQ(g.resized_width, 320);
  EXPECT_EQ(g.resized_height, 640);
  EXPECT_EQ(g.pad_left, 160);
  EXPECT_EQ(g.pad_top, 0);
}

TEST(Letterbox, StretchKeepsNoAspectAndNoPadding) {
  const LetterboxGeometry g = computeLetterbox(640, 480, 320, 320, false);
  EXPECT_DOUBLE_EQ(g.scale_x, 0.5);
  EXPECT_DOUBLE_EQ(g.scale_y, 320.0 / 480.0);
  EXPECT_EQ(g.pad_left, 0);
  EXPECT_EQ(g.pad_top, 0);
  const Eigen::Vector2d p{123.25, 77.5};
  EXPECT_TRUE(g.toImage(g.toInput(p)).isApprox(p, 1e-12));
}

TEST(Letterbox, NonPositiveSizeThrowsWithTheSizes) {
  EXPECT_EQ(errorOf([] { computeLetterbox(0, 480, 640, 640, true); }),
            "computeLetterbox: sizes must be positive, got image 0x480, input 640x640");
}

YoloV5DetectorParams tinyYolo() {
  YoloV5DetectorParams p;
  p.model_path = kTinyYolo;
  p.input_width = 128;
  p.input_height = 128;
  return p;
}

TEST(YoloV5Detector, DecodesTheTinyLayoutModelBoxToThePixel) {
  auto d = makeYoloV5Detector(tinyYolo());
  EXPECT_EQ(d->name(), "yolov5:" + kTinyYolo);
  auto img = uniformImage(640, 480, 128, 128, 128);
  // Centre of grid cell (10, 12) of the stride-4 grid: input (42, 50) -> image (209.5, 169.5).
  drawRedDisc(img, 209.5, 169.5, 8.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].pixel.x(), 209.5, 1e-3);
  EXPECT_NEAR(c[0].pixel.y(), 169.5, 1e-3);
  EXPECT_GT(c[0].confidence, 0.9);
  EXPECT_NEAR(c[0].radius_px, 0.25 * (24.0 / 0.2 + 24.0 / 0.2), 1e-6);  // 24 x 24 input px box
}

TEST(YoloV5Detector, NmsKeepsOneBoxPerBlobAndSortsByConfidence) {
  auto d = makeYoloV5Detector(tinyYolo());
  auto img = uniformImage(640, 480, 128, 128, 128);
  // A larger blob lights up a 3x3 block of cells whose 24 px boxes overlap: NMS keeps one.
  drawRedDisc(img, 409.5, 289.5, 16.0);
  // A weaker (less red) blob filling one cell far away: its own box, ranked second.
  for (int y = 60; y < 80; ++y) {
    for (int x = 80; x < 100; ++x) {
      std::uint8_t* p = &img.bgr[3 * (static_cast<std::size_t>(y) * img.width + x)];
      p[0] = 100;
      p[1] = 100;
      p[2] = 138;
    }
  }
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_LT((c[0].pixel - Eigen::Vector2d(409.5, 289.5)).norm(), 1e-3);
  EXPECT_LT((c[1].pixel - Eigen::Vector2d(89.5, 69.5)).norm(), 1e-3);
  EXPECT_GT(c[0].confidence, 0.99);
  EXPECT_GT(c[1].confidence, 0.5);
  EXPECT_LT(c[1].confidence, 0.95);
}

TEST(YoloV5Detector, ConfidenceThresholdDropsWeakBoxes) {
  auto img = uniformImage(640, 480, 128, 128, 128);
  std::vector<SpotCandidate> c;
  auto d = makeYoloV5Detector(tinyYolo());
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  EXPECT_TRUE(c.empty());
  // Class 1 of the tiny model always scores sigmoid(-5) ~ 0.0067: below any useful threshold.
  drawRedDisc(img, 209.5, 169.5, 8.0);
  YoloV5DetectorParams p = tinyYolo();
  p.class_id = 1;
  auto d1 = makeYoloV5Detector(p);
  ASSERT_EQ(d1->detect(img, c), DetectStatus::kOk);
  EXPECT_TRUE(c.empty());
  p.confidence_threshold = 0.005;
  auto d2 = makeYoloV5Detector(p);
  ASSERT_EQ(d2->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].confidence, 1.0 / (1.0 + std::exp(5.0)), 1e-3);
}

TEST(YoloV5Detector, InvalidImageGivesStatusAndNoCandidates) {
  auto d = makeYoloV5Detector(tinyYolo());
  drivers::ColorImage bad;
  bad.width = 10;
  bad.height = 10;
  std::vector<SpotCandidate> c{SpotCandidate{}};
  EXPECT_EQ(d->detect(bad, c), DetectStatus::kInvalidImage);
  EXPECT_TRUE(c.empty());
}

TEST(YoloV5Spec, PathAloneKeepsTheDefaults) {
  const YoloV5DetectorParams p = parseYoloV5Spec("/m/best.onnx");
  EXPECT_EQ(p.model_path, "/m/best.onnx");
  EXPECT_EQ(p.input_width, 640);
  EXPECT_EQ(p.input_height, 640);
  EXPECT_TRUE(p.letterbox);
  EXPECT_DOUBLE_EQ(p.confidence_threshold, 0.25);
}

TEST(YoloV5Spec, KeysSetTheParameters) {
  const YoloV5DetectorParams p = parseYoloV5Spec(
      "/m/best.onnx,input=320x256,letterbox=0,rgb=0,conf=0.4,iou=0.5,class=2,max=3");
  EXPECT_EQ(p.input_width, 320);
  EXPECT_EQ(p.input_height, 256);
  EXPECT_FALSE(p.letterbox);
  EXPECT_FALSE(p.swap_rb);
  EXPECT_DOUBLE_EQ(p.confidence_threshold, 0.4);
  EXPECT_DOUBLE_EQ(p.nms_iou_threshold, 0.5);
  EXPECT_EQ(p.class_id, 2);
  EXPECT_EQ(p.max_candidates, 3);
}

TEST(YoloV5Spec, BadEntriesAreNamed) {
  const std::string keys =
      " (known keys: input=WxH, letterbox=0|1, rgb=0|1, conf, iou, class, max)";
  EXPECT_EQ(errorOf([] { parseYoloV5Spec("m.onnx,size=3"); }),
            "yolov5 detector spec 'm.onnx,size=3': entry 'size=3' has an unknown key" + keys);
  EXPECT_EQ(errorOf([] { parseYoloV5Spec("m.onnx,conf=high"); }),
            "yolov5 detector spec 'm.onnx,conf=high': entry 'conf=high' has a value that is not "
            "a number" +
                keys);
  EXPECT_EQ(errorOf([] { parseYoloV5Spec("m.onnx,input=320"); }),
            "yolov5 detector spec 'm.onnx,input=320': entry 'input=320' must be WxH" + keys);
  EXPECT_EQ(errorOf([] { parseYoloV5Spec(",conf=0.3"); }),
            "yolov5 detector spec ',conf=0.3': no model file given");
}

TEST(YoloV5Spec, DetectorByNameUsesTheSpec) {
  auto d = makeSpotDetector("yolov5:" + kTinyYolo + ",input=128x128");
  auto img = uniformImage(640, 480, 128, 128, 128);
  drawRedDisc(img, 209.5, 169.5, 8.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].pixel.x(), 209.5, 1e-3);
}

class ModelFileErrors : public ::testing::Test {
 protected:
  test_support::ScratchDir scratch_;  // one per test: ctest runs these tests in parallel
  const std::filesystem::path& dir_ = scratch_.path();
};

TEST_F(ModelFileErrors, MissingFileIsNamed) {
  const std::string path = (dir_ / "nope.onnx").string();
  EXPECT_EQ(errorOf([&] { makeLearnedDetector({.model_path = path}); }),
            "learned detector: model file '" + path + "' does not exist");
  EXPECT_EQ(errorOf([&] { makeYoloV5Detector({.model_path = path}); }),
            "yolov5 detector: model file '" + path + "' does not exist");
  EXPECT_EQ(errorOf([&] { makeSpotDetector("yolov5:" + path); }),
            "yolov5 detector: model file '" + path + "' does not exist");
  EXPECT_EQ(errorOf([] { makeYoloV5Detector({}); }), "yolov5 detector: no model file given");
}

TEST_F(ModelFileErrors, CorruptFileIsNotReadableOnnx) {
  const std::string path = (dir_ / "corrupt.onnx").string();
  std::ofstream(path) << "this is not a protobuf\x01\x02\x03";
  EXPECT_THAT(errorOf([&] { makeLearnedDetector({.model_path = path}); }),
              StartsWith("learned detector: model file '" + path +
                         "' is not a readable ONNX model (OpenCV: "));
  EXPECT_THAT(errorOf([&] { makeSpotDetector("learned:" + path); }),
              StartsWith("learned detector: model file '" + path + "' is not a readable ONNX"));
}

TEST_F(ModelFileErrors, YoloModelIsTheWrongLayoutForTheCropNetwork) {
  // Probed for its crop side (crop_px = 0), it takes none of 8, 16, ..., 64.
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.model_path = kTinyYolo}); }),
            "learned detector: model file '" + kTinyYolo +
                "' does not have the crop-network layout: expected input [N, 3, S, S] with S one "
                "of 8, 16, ..., 64 and output [N, 3] (spot logit, dx, dy); it refused every such "
                "input");
  EXPECT_THAT(errorOf([] { makeLearnedDetector({.model_path = kTinyYolo, .crop_px = 24}); }),
              StartsWith("learned detector: model file '" + kTinyYolo +
                         "' does not have the crop-network layout: expected input [N, 3, 24, "
                         "24] and output [N, 3] (spot logit, dx, dy)"));
}

TEST(LearnedDetector, CropSideIsReadFromTheModel) {
  EXPECT_EQ(learnedModelCropSide(defaultLearnedModelPath()), 24);
  EXPECT_EQ(learnedModelCropSide(kCrop32), 32);
  EXPECT_THAT(errorOf([] { learnedModelCropSide(kTinyYolo); }),
              HasSubstr("does not have the crop-network layout"));
}

TEST_F(ModelFileErrors, CropSideTheModelDoesNotTake) {
  // The checked-in network has a dense head: it takes its own crop side and no other.
  const std::string crop = defaultLearnedModelPath();
  const int own = learnedModelCropSide(crop);
  EXPECT_GE(own, 8);
  const int other = own + 8;
  const std::string side = std::to_string(other);
  EXPECT_THAT(errorOf([&] { makeLearnedDetector({.model_path = crop, .crop_px = other}); }),
              StartsWith("learned detector: model file '" + crop +
                         "' does not have the crop-network layout: expected input [N, 3, " + side +
                         ", " + side +
                         "] and output [N, 3] (spot logit, dx, dy); running "
                         "it on a [2, 3, " +
                         side + ", " + side + "] input failed (OpenCV: "));
  EXPECT_NO_THROW(makeLearnedDetector({.model_path = crop, .crop_px = own}));
}

TEST_F(ModelFileErrors, CropNetworkIsTheWrongLayoutForYolo) {
  const std::string crop = defaultLearnedModelPath();
  EXPECT_THAT(errorOf([&] { makeYoloV5Detector({.model_path = crop}); }),
              StartsWith("yolov5 detector: model file '" + crop +
                         "' does not have the YOLOv5 layout: expected input [1, 3, 640, 640] "
                         "and output [1, boxes, 5 + classes]"));
  // Fed its own crop size, the crop network runs but gives [1, 3]: the output is wrong.
  const int side = learnedModelCropSide(crop);
  YoloV5DetectorParams p{.model_path = crop, .input_width = side, .input_height = side};
  const std::string s = std::to_string(side);
  EXPECT_EQ(errorOf([&] { makeYoloV5Detector(p); }),
            "yolov5 detector: model file '" + crop +
                "' does not have the YOLOv5 layout: expected input [1, 3, " + s + ", " + s +
                "] and output [1, boxes, 5 + classes] (cx, cy, w, h, objectness, class scores), "
                "found output [1, 3]");
}

TEST(LearnedDetector, InvalidParametersThrowWithTheValue) {
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.crop_px = 23}); }),
            "learned detector: crop_px must be 0 (from the model) or even and >= 4, got 23");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.background_window_px = 4}); }),
            "learned detector: background_window_px must be odd and >= 3, got 4");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.proposals = -1}); }),
            "learned detector: proposals must be >= 0 and max_candidates >= 1, got -1 and 8");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.min_peak = 0}); }),
            "spot proposals: min_peak must be >= 1 and suppress_radius_px >= 0");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.recentre_min_confidence = 1.5}); }),
            "learned detector: recentre_min_confidence must be in [0, 1] and "
            "recentre_min_offset_px >= 0, got 1.5 and 1");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.recentre_min_offset_px = -1.0}); }),
            "learned detector: recentre_min_confidence must be in [0, 1] and "
            "recentre_min_offset_px >= 0, got 0.1 and -1");
}

TEST(LearnedDetector, NamesAndInvalidImage) {
  EXPECT_EQ(makeSpotDetector("learned")->name(), "learned");
  EXPECT_EQ(makeSpotDetector("combined")->name(), "combined");
  EXPECT_EQ(makeSpotDetector("learned:" + defaultLearnedModelPath())->name(), "learned");
  auto d = makeLearnedDetector();
  drivers::ColorImage bad;
  bad.width = 4;
  bad.height = 4;
  bad.bgr.resize(5);
  std::vector<SpotCandidate> c{SpotCandidate{}};
  EXPECT_EQ(d->detect(bad, c), DetectStatus::kInvalidImage);
  EXPECT_TRUE(c.empty());
}

TEST(LearnedDetector, FlatImageGivesNoCandidate) {
  auto d = makeLearnedDetector();
  auto img = uniformImage(640, 480, 100, 100, 100);
  addNoise(img, 3, 7);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  EXPECT_TRUE(c.empty() || c[0].confidence < 0.55);
}

// The checked-in models on frames of the simulated camera (seed 97531, not a training seed):
// most frames are found to within 8 px (easy-set recall is about 0.93, perception/models/
// README.md), with at most one wrong report.
TEST(LearnedDetector, CheckedInModelFindsRenderedSpots) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(97531);
  std::vector<RenderedFrame> frames;
  for (int i = 0; i < 8; ++i) {
    const DatasetKind kind = i < 4 ? DatasetKind::kEasy : DatasetKind::kHard;
    frames.push_back(renderConditions(sampleConditions(kind, 0.2, rng), renderer, rng));
  }
  for (const std::string& name :
       {std::string("learned"), std::string("combined"), "combined:" + kCrop32}) {
    SCOPED_TRACE(name);
    auto d = makeSpotDetector(name);
    std::vector<SpotCandidate> c;
    int with_spot = 0, correct = 0, wrong = 0, easy_correct = 0;
    double error_sum = 0.0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const RenderedFrame& f = frames[i];
      ASSERT_EQ(d->detect(f.frame.color, c), DetectStatus::kOk);
      with_spot += f.spot.visible ? 1 : 0;
      if (c.empty() || c[0].confidence < 0.55) continue;
      const double e = std::hypot(c[0].pixel.x() - f.spot.x, c[0].pixel.y() - f.spot.y);
      if (f.spot.visible && e <= 8.0) {
        ++correct;
        easy_correct += i < 4 ? 1 : 0;
        error_sum += e;
      } else {
        ++wrong;
      }
    }
    ASSERT_GE(with_spot, 6);
    EXPECT_GE(easy_correct, 3);
    EXPECT_GE(correct, with_spot - 2);
    EXPECT_LE(wrong, 1);
    EXPECT_LT(error_sum / std::max(correct, 1), 1.5);
  }
}

// Our own forward pass of the crop networks (the default) and OpenCV DNN's give the same
// candidates on rendered hard frames, up to float rounding: the same count and order, positions
// within 1e-3 px, confidences within 1e-4, down to confidence 0.01 (weak crops too). A red dot
// drawn at each image corner puts crops over the border (edges replicated), where a crop is
// gathered pixel by pixel.
// The colour image of a hard frame of the simulated camera (20 % without a spot). With `inset`
// >= 0, red dots of radius 1.5 px are drawn `inset` px in from each image corner, so that
// crops reach past the border (edges replicated).
drivers::ColorImage hardImage(drivers::sim::CameraRenderer& renderer, std::mt19937_64& rng,
                              double inset) {
  using namespace laserbt::drivers::sim;
  RenderedFrame f = renderConditions(sampleConditions(DatasetKind::kHard, 0.2, rng), renderer, rng);
  drivers::ColorImage& image = f.frame.color;
  if (inset >= 0.0) {
    const double right = image.width - 1.0 - inset, bottom = image.height - 1.0 - inset;
    for (const auto& [x, y] : {std::pair{inset, inset}, std::pair{right, inset},
                               std::pair{inset, bottom}, std::pair{right, bottom}}) {
      drawRedDisc(image, x, y, 1.5);
    }
  }
  return image;
}

TEST(LearnedDetector, OwnForwardPassGivesOpenCvDnnsCandidates) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(24680);
  LearnedDetectorParams combined = combinedDetectorParams();
  LearnedDetectorParams alone;  // "learned", first network alone
  alone.verifier_path.clear();
  LearnedDetectorParams larger;  // the 32x32 network first, the 24x24 one as its verifier
  larger.model_path = kCrop32;
  larger.verifier_path = defaultLearnedModelPath();
  for (LearnedDetectorParams p : {combined, alone, larger}) {
    SCOPED_TRACE(p.model_path + (p.add_classical_candidates ? " combined" : " learned"));
    p.min_confidence = 0.01;
    auto own = makeLearnedDetector(p);
    p.own_forward = false;
    auto opencv = makeLearnedDetector(p);
    std::vector<SpotCandidate> a, b;
    int compared = 0;
    for (int i = 0; i < 14; ++i) {
      SCOPED_TRACE(i);
      const drivers::ColorImage image = hardImage(renderer, rng, i % 2 == 1 ? 1.0 : -1.0);
      ASSERT_EQ(own->detect(image, a), DetectStatus::kOk);
      ASSERT_EQ(opencv->detect(image, b), DetectStatus::kOk);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a[k].pixel.x(), b[k].pixel.x(), 1e-3);
        EXPECT_NEAR(a[k].pixel.y(), b[k].pixel.y(), 1e-3);
        EXPECT_NEAR(a[k].confidence, b[k].confidence, 1e-4);
        ++compared;
      }
    }
    EXPECT_GE(compared, 10);
  }
}

// "combined" adds the classical candidates to the crops of "learned" with the same number of
// proposals; it must not lose what those proposals find: every candidate of "learned" has a
// candidate of "combined" within the merge radius at least as confident (a proposal beside a
// classical candidate keeps its own crop, judged by the network alone).
TEST(LearnedDetector, CombinedKeepsEveryCandidateOfItsProposals) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(86420);
  const LearnedDetectorParams combined_params = combinedDetectorParams();
  LearnedDetectorParams learned_params;
  learned_params.proposals = combined_params.proposals;
  auto learned = makeLearnedDetector(learned_params);
  auto combined = makeLearnedDetector(combined_params);
  std::vector<SpotCandidate> from_learned, from_combined;
  int compared = 0;
  for (int i = 0; i < 24; ++i) {
    SCOPED_TRACE(i);
    const RenderedFrame f =
        renderConditions(sampleConditions(DatasetKind::kHard, 0.2, rng), renderer, rng);
    ASSERT_EQ(learned->detect(f.frame.color, from_learned), DetectStatus::kOk);
    ASSERT_EQ(combined->detect(f.frame.color, from_combined), DetectStatus::kOk);
    if (static_cast<int>(from_combined.size()) == combined_params.max_candidates) continue;
    for (const SpotCandidate& l : from_learned) {
      ++compared;
      const bool kept = std::any_of(from_combined.begin(), from_combined.end(), [&](const auto& c) {
        return (c.pixel - l.pixel).norm() <= combined_params.merge_radius_px &&
               c.confidence >= l.confidence - 1e-9;
      });
      EXPECT_TRUE(kept) << "learned candidate at (" << l.pixel.x() << ", " << l.pixel.y()
                        << ") confidence " << l.confidence << " is missing from combined";
    }
  }
  EXPECT_GE(compared, 12);
}

// The proposals=N option sets how many ranked proposals are cropped: the same candidates as
// the parameter, others than with 16, and with none (and no clipped cores) nothing to report.
TEST(LearnedDetector, TheProposalsOptionSetsHowManyAreCropped) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(97531);
  LearnedDetectorParams one;
  one.proposals = 1;
  auto by_params = makeLearnedDetector(one);
  auto by_name = makeSpotDetector("learned,proposals=1");
  auto none = makeSpotDetector("learned,proposals=0,cores=0");
  auto all = makeSpotDetector("learned");
  std::vector<SpotCandidate> a, b, c, d;
  int found = 0, differ = 0;
  for (int i = 0; i < 16; ++i) {
    SCOPED_TRACE(i);
    const RenderedFrame f =
        renderConditions(sampleConditions(DatasetKind::kHard, 0.2, rng), renderer, rng);
    ASSERT_EQ(by_params->detect(f.frame.color, a), DetectStatus::kOk);
    ASSERT_EQ(by_name->detect(f.frame.color, b), DetectStatus::kOk);
    ASSERT_EQ(none->detect(f.frame.color, c), DetectStatus::kOk);
    ASSERT_EQ(all->detect(f.frame.color, d), DetectStatus::kOk);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].pixel, b[k].pixel);
      EXPECT_EQ(a[k].confidence, b[k].confidence);
    }
    EXPECT_TRUE(c.empty());
    found += !d.empty();
    differ += a.size() != d.size() ||
              !std::equal(a.begin(), a.end(), d.begin(), [](const auto& x, const auto& y) {
                return x.pixel == y.pixel && x.confidence == y.confidence;
              });
  }
  // With its 16 proposals the detector reports something in half the frames (8 of 16 with
  // the shipped models), and with one proposal something else in some (2).
  EXPECT_GE(found, 6);
  EXPECT_GE(differ, 1);
}

// The image moved by (dx, dy) whole pixels, edges replicated.
drivers::ColorImage shifted(const drivers::ColorImage& in, int dx, int dy) {
  drivers::ColorImage out = in;
  for (int y = 0; y < in.height; ++y) {
    const int sy = std::clamp(y - dy, 0, in.height - 1);
    for (int x = 0; x < in.width; ++x) {
      const int sx = std::clamp(x - dx, 0, in.width - 1);
      for (int c = 0; c < 3; ++c) {
        out.bgr[3 * (static_cast<std::size_t>(y) * in.width + x) + c] =
            in.bgr[3 * (static_cast<std::size_t>(sy) * in.width + sx) + c];
      }
    }
  }
  return out;
}

// The second look at the refined pixel makes a spot's confidence depend less on where its
// proposal landed: the same frames moved by 0-1 px in x and y (the proposals sit on every other
// pixel, so they land differently on the spot) give confidences at the spot that vary less
// with it than without it, for more spots than they vary more. Spots are counted, not their
// spreads summed: with the networks of 25 Dec 2026 one of these 12 spots is lost in one of the
// four shifts (its centred second crop scores it near 0: the first network's weakness on a
// centred spot, perception/models/README.md, "Weighing the training crops"), a spread of 1 that
// would outweigh the other eleven.
TEST(LearnedDetector, SecondLookMakesTheConfidenceDependLessOnTheProposal) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(24680);
  LearnedDetectorParams twice = combinedDetectorParams();
  twice.verifier_path.clear();  // with a verifier the second look is not taken
  LearnedDetectorParams once = twice;
  once.recentre_min_confidence = 0.0;
  auto with = makeLearnedDetector(twice);
  auto without = makeLearnedDetector(once);
  // Confidence of the best candidate within 3 px of the spot, 0 when none.
  const auto at_spot = [](const std::vector<SpotCandidate>& c, double x, double y) {
    double best = 0.0;
    for (const SpotCandidate& k : c) {
      if (std::hypot(k.pixel.x() - x, k.pixel.y() - y) <= 3.0) best = std::max(best, k.confidence);
    }
    return best;
  };
  int steadier = 0, less_steady = 0;
  int spots = 0;
  std::vector<SpotCandidate> c;
  for (int i = 0; i < 40 && spots < 12; ++i) {
    const RenderedFrame f =
        renderConditions(sampleConditions(DatasetKind::kHard, 0.0, rng), renderer, rng);
    if (!f.spot.visible) continue;
    ++spots;
    double lo[2] = {1.0, 1.0}, hi[2] = {0.0, 0.0};
    for (const auto& [dx, dy] : {std::pair{0, 0}, {1, 0}, {0, 1}, {1, 1}}) {
      const drivers::ColorImage img = shifted(f.frame.color, dx, dy);
      int k = 0;
      for (SpotDetector* d : {with.get(), without.get()}) {
        ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
        const double conf = at_spot(c, f.spot.x + dx, f.spot.y + dy);
        lo[k] = std::min(lo[k], conf);
        hi[k] = std::max(hi[k], conf);
        ++k;
      }
    }
    const double with_spread = hi[0] - lo[0], without_spread = hi[1] - lo[1];
    steadier += with_spread < without_spread - 0.005 ? 1 : 0;
    less_steady += with_spread > without_spread + 0.005 ? 1 : 0;
  }
  ASSERT_EQ(spots, 12);
  EXPECT_GT(steadier, less_steady)
      << "spots whose confidence varies less / more over 4 shifts with the second look";
  EXPECT_GE(steadier, 3);
}

// The verifier re-judges the crops the first network did not rule out and nothing else: with
// every crop kept (no merging, no floor), the candidates with and without it lie at the same
// pixels, to the bit; below verify_min_confidence their confidence is the first network's, and
// above it the verifier moves it. At verifier_weight 0 nothing changes at all.
TEST(Verifier, ReJudgesOnlyWhatTheFirstNetworkDidNotRuleOut) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(13579);
  LearnedDetectorParams alone = combinedDetectorParams();
  alone.verifier_path.clear();
  alone.recentre_min_confidence = 0.0;  // with a verifier the second look is not taken
  alone.min_confidence = 0.0;
  alone.merge_radius_px = 0.0;
  alone.max_candidates = 64;
  LearnedDetectorParams verified = alone;
  verified.verifier_path = kCrop32;
  verified.look_radius_px = 0;  // the first network's first view stands (LookAround, below)
  LearnedDetectorParams weightless = verified;
  weightless.verifier_weight = 0.0;
  auto a = makeLearnedDetector(alone);
  auto v = makeLearnedDetector(verified);
  auto w = makeLearnedDetector(weightless);
  const auto by_pixel = [](std::vector<SpotCandidate> c) {
    std::sort(c.begin(), c.end(), [](const SpotCandidate& p, const SpotCandidate& q) {
      return std::pair(p.pixel.x(), p.pixel.y()) < std::pair(q.pixel.x(), q.pixel.y());
    });
    return c;
  };
  int kept = 0, moved = 0;
  std::vector<SpotCandidate> ca, cv, cw;
  for (int i = 0; i < 8; ++i) {
    SCOPED_TRACE(i);
    const RenderedFrame f =
        renderConditions(sampleConditions(DatasetKind::kHard, 0.2, rng), renderer, rng);
    ASSERT_EQ(a->detect(f.frame.color, ca), DetectStatus::kOk);
    ASSERT_EQ(v->detect(f.frame.color, cv), DetectStatus::kOk);
    ASSERT_EQ(w->detect(f.frame.color, cw), DetectStatus::kOk);
    ca = by_pixel(ca);
    cv = by_pixel(cv);
    cw = by_pixel(cw);
    ASSERT_EQ(ca.size(), cv.size());
    ASSERT_EQ(ca.size(), cw.size());
    for (std::size_t k = 0; k < ca.size(); ++k) {
      EXPECT_EQ(cv[k].pixel, ca[k].pixel);
      EXPECT_EQ(cw[k].pixel, ca[k].pixel);
      EXPECT_EQ(cw[k].confidence, ca[k].confidence);
      // A candidate's confidence is at least its network's (a classical candidate's geometric
      // mean with a classical confidence of at least 0.3 is below 0.1 only when the network's
      // is), so below the floor the verifier was not asked.
      if (ca[k].confidence < verified.verify_min_confidence) {
        EXPECT_EQ(cv[k].confidence, ca[k].confidence);
        ++kept;
      } else if (std::abs(cv[k].confidence - ca[k].confidence) > 1e-6) {
        ++moved;
      }
    }
  }
  EXPECT_GE(kept, 20);
  EXPECT_GE(moved, 4);
}

// A crop of side s centred at (cx, cy) as the detector takes it (LearnedDetectorParams::crop_px:
// x in [cx - s/2, cx + s/2 - 1], edges replicated), B, G, R bytes per pixel.
std::vector<std::uint8_t> cropAt(const drivers::ColorImage& image, int cx, int cy, int s) {
  std::vector<std::uint8_t> crop(static_cast<std::size_t>(s) * s * 3);
  for (int j = 0; j < s; ++j) {
    const int y = std::clamp(cy - s / 2 + j, 0, image.height - 1);
    for (int i = 0; i < s; ++i) {
      const int x = std::clamp(cx - s / 2 + i, 0, image.width - 1);
      for (int c = 0; c < 3; ++c) {
        crop[(static_cast<std::size_t>(j) * s + i) * 3 + c] =
            image.bgr[(static_cast<std::size_t>(y) * image.width + x) * 3 + c];
      }
    }
  }
  return crop;
}

// (logit, dx, dy) of a checked-in crop network on the crop at (cx, cy).
std::array<float, 3> runCrop(CropCnn& net, const drivers::ColorImage& image, int cx, int cy) {
  const std::vector<std::uint8_t> crop = cropAt(image, cx, cy, net.side());
  std::array<float, 3> out{};
  net.forward(crop.data(), 1, out.data());
  return out;
}

// The look-around, computed here from the two networks themselves: for each crop the first
// network did not rule out (its confidence, from the same detector without a verifier, at least
// verify_min_confidence), the candidate lies at the mean of (crop centre + the network's offset)
// over the crops at the refined pixel and its 4 neighbours. Its confidence is the sigmoid of
// the mean of the first network's logit (half its first view's, half the mean of the 5) and
// the verifier's at the refined pixel. Every other crop's candidate is the first network's
// first view. Dots drawn at the image corners check
// the edges: a refined pixel past the edge is moved onto it, and a neighbour past it is clamped
// to it, as the crops' pixels are.
TEST(LookAround, TheFirstNetworkIsAveragedOverTheRefinedPixelAndItsNeighbours) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(97531);
  LearnedDetectorParams alone;  // "learned": no classical confidence in the mix
  alone.verifier_path.clear();
  alone.recentre_min_confidence = 0.0;
  alone.min_confidence = 0.0;
  alone.merge_radius_px = 0.0;
  alone.max_candidates = 64;
  LearnedDetectorParams around = alone;
  around.verifier_path = kCrop32;
  around.look_radius_px = 1;
  ASSERT_EQ(around.look_weight, 0.5);
  auto first = makeLearnedDetector(alone);
  auto detector = makeLearnedDetector(around);
  std::optional<CropCnnLayers> first_layers = readCropCnnLayers(defaultLearnedModelPath(), 24);
  std::optional<CropCnnLayers> verifier_layers = readCropCnnLayers(kCrop32, 32);
  ASSERT_TRUE(first_layers && verifier_layers);
  CropCnn first_net(std::move(*first_layers)), verifier_net(std::move(*verifier_layers));
  const auto sigmoid = [](double l) { return 1.0 / (1.0 + std::exp(-l)); };
  int looked = 0, at_edge = 0, kept = 0, merged = 0;
  std::vector<SpotCandidate> c1, c2;
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(i);
    const drivers::ColorImage image = hardImage(renderer, rng, i % 2 == 1 ? 0.0 : -1.0);
    ASSERT_EQ(first->detect(image, c1), DetectStatus::kOk);
    ASSERT_EQ(detector->detect(image, c2), DetectStatus::kOk);
    // One candidate per crop, none dropped; two crops refined to the same pixel give the same
    // candidate, which merges.
    EXPECT_LE(c2.size(), c1.size());
    EXPECT_GE(c2.size() + 2, c1.size());
    for (const SpotCandidate& a : c1) {
      SpotCandidate expected = a;
      if (a.confidence >= around.verify_min_confidence) {
        // The refined pixel, in the image (an offset may point past its edge).
        const int rx = std::clamp(static_cast<int>(std::lround(a.pixel.x())), 0, image.width - 1);
        const int ry = std::clamp(static_cast<int>(std::lround(a.pixel.y())), 0, image.height - 1);
        double logit = 0.0;
        Eigen::Vector2d at(0.0, 0.0);
        for (const auto& [dx, dy] : {std::pair{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
          const int x = std::clamp(rx + dx, 0, image.width - 1);
          const int y = std::clamp(ry + dy, 0, image.height - 1);
          const std::array<float, 3> o = runCrop(first_net, image, x, y);
          logit += o[0] / 5.0;
          at += Eigen::Vector2d(x + o[1], y + o[2]) / 5.0;
        }
        const double verifier = runCrop(verifier_net, image, rx, ry)[0];
        // The first view's logit from the confidence of the detector without the verifier.
        const double first_view = std::log(a.confidence / (1.0 - a.confidence));
        const double look = around.look_weight;
        expected.pixel = at;
        expected.confidence =
            sigmoid(0.5 * ((1.0 - look) * first_view + look * logit) + 0.5 * verifier);
        ++looked;
        at_edge += std::min({rx, ry, image.width - 1 - rx, image.height - 1 - ry}) == 0 ? 1 : 0;
      } else {
        ++kept;
      }
      // Two crops refined to the same pixel get the same position, and the more confident of
      // the two stays.
      bool exact = false, found = false;
      for (const SpotCandidate& b : c2) {
        if ((b.pixel - expected.pixel).norm() >= 1e-3) continue;
        const bool same = std::abs(b.confidence - expected.confidence) < 1e-5;
        exact = exact || same;
        found = found || same || b.confidence > expected.confidence;
      }
      merged += found && !exact ? 1 : 0;
      EXPECT_TRUE(found) << "no candidate at (" << expected.pixel.x() << ", " << expected.pixel.y()
                         << ") with confidence " << expected.confidence;
    }
  }
  EXPECT_GE(looked, 8);
  EXPECT_LE(merged, 2);
  EXPECT_GE(at_edge, 1);
  EXPECT_GE(kept, 20);
}

TEST(LookAround, RadiusAndWeightAreChecked) {
  LearnedDetectorParams p = combinedDetectorParams();
  p.look_radius_px = 4;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: look_radius_px must be 0 to 3 and look_weight in [0, 1], got 4 "
            "and 0.5");
  p.look_radius_px = -1;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: look_radius_px must be 0 to 3 and look_weight in [0, 1], got -1 "
            "and 0.5");
  p.look_radius_px = 1;
  p.look_weight = 1.5;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: look_radius_px must be 0 to 3 and look_weight in [0, 1], got 1 "
            "and 1.5");
}

// Clipped cores (LearnedDetectorParams::clipped_cores): white paper in bright light, the
// camera's gain set as the hard sets' auto exposure sets it (white paper just below clipping),
// and a spot on the paper whose core clips in all three channels. Of 30 such scenes, the frames
// where no ranked proposal comes near the spot but a clipped core is there (17 of them) are
// judged: without the cores nothing is ever reported near the spot; with them the detector's
// best candidate is the spot in most of them (10 with the networks of 25 Dec 2026, 12 with
// those before), and some pass the pipeline's 0.55 gate (3; 2 before). Counts, not single
// frames, so that a model trained again does not fail the test by a few hundredths.
TEST(ClippedCores, ASpotThatClipsOnBrightPaperIsFound) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  auto with = makeSpotDetector("combined");
  auto without = makeSpotDetector("combined,cores=0");
  SpotProposer proposer(defaultProposalRankerModel(), {});
  int judged = 0, best_at_spot = 0, gated = 0;
  for (int seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    SceneConditions c;
    c.surface = Surface::kWhite;
    c.ambient = 0.6;
    c.key = 0.9;
    c.exposure = 1.0 / (0.85 * (c.ambient + c.key));
    c.placement = SpotPlacement::kTable;
    c.spot_power = 0.8;
    const RenderedFrame f = renderConditions(c, renderer, rng);
    if (!f.spot.visible) continue;
    const Eigen::Vector2d spot(f.spot.x, f.spot.y);
    const auto within = [&](const std::array<int, 2>& q, double r) {
      return std::hypot(q[0] - spot.x(), q[1] - spot.y()) <= r;
    };
    // Only the frames the cores are for: no ranked proposal near the spot, a core at it.
    std::vector<std::array<int, 2>> proposals, cores;
    proposer.propose(f.frame.color, 8, proposals);
    proposer.clippedCores({}, 4, cores);
    if (std::any_of(proposals.begin(), proposals.end(), [&](const auto& q) { return within(q, 6.0); }) ||
        std::none_of(cores.begin(), cores.end(), [&](const auto& q) { return within(q, 2.0); })) {
      continue;
    }
    ++judged;
    std::vector<SpotCandidate> a, b;
    ASSERT_EQ(with->detect(f.frame.color, a), DetectStatus::kOk);
    ASSERT_EQ(without->detect(f.frame.color, b), DetectStatus::kOk);
    for (const SpotCandidate& k : b) EXPECT_GT((k.pixel - spot).norm(), 3.0) << "without cores";
    if (!a.empty() && (a[0].pixel - spot).norm() <= 2.0) {
      ++best_at_spot;
      gated += a[0].confidence >= 0.55 ? 1 : 0;
    }
  }
  EXPECT_GE(judged, 12);
  EXPECT_GE(2 * best_at_spot, judged) << best_at_spot << " of " << judged;
  EXPECT_GE(gated, 2);
}

TEST(ClippedCores, CountNameAndParametersAreChecked) {
  EXPECT_EQ(LearnedDetectorParams{}.clipped_cores, 2);
  EXPECT_EQ(combinedDetectorParams().clipped_cores, 2);
  EXPECT_EQ(makeSpotDetector("combined,cores=2")->name(), "combined");
  EXPECT_EQ(makeSpotDetector("combined,cores=0")->name(), "combined,cores=0");
  EXPECT_EQ(makeSpotDetector(makeSpotDetector("learned,cores=4")->name())->name(),
            "learned,cores=4");
  LearnedDetectorParams p = combinedDetectorParams();
  p.clipped_cores = 5;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: clipped_cores must be 0 to 4, got 5");
  p.clipped_cores = 2;
  p.cores.max_area_px = 2;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: clipped cores: min_level and ring_level must be in 0..255, 1 <= "
            "min_area_px <= max_area_px, min_fill and min_ring_share in 0..1; got 253, 225, 3, "
            "2, 0.350000, 0.900000");
}

TEST(Verifier, NamesAndOptions) {
  EXPECT_EQ(makeSpotDetector("combined")->name(), "combined");
  EXPECT_EQ(makeSpotDetector("learned,verifier=" + kCrop32)->name(), "learned");
  EXPECT_EQ(makeSpotDetector("combined,verifier=none")->name(), "combined,verifier=none");
  EXPECT_EQ(makeSpotDetector("combined,verifier_weight=0.25")->name(),
            "combined,verifier_weight=0.25");
  const std::string other = "learned:" + kCrop32 + ",verifier=" + defaultLearnedModelPath();
  EXPECT_EQ(makeSpotDetector(other)->name(), other);
  EXPECT_EQ(makeSpotDetector("combined,verifier=none+motion")->name(),
            "combined,verifier=none+motion");
  // A name is what makes the same detector again.
  for (const std::string& name : {std::string("combined,verifier=none"), other}) {
    EXPECT_EQ(makeSpotDetector(makeSpotDetector(name)->name())->name(), name);
  }
  // The look-around is on by default (radius 1).
  EXPECT_EQ(makeSpotDetector("combined,look_radius=1")->name(), "combined");
  EXPECT_EQ(makeSpotDetector("combined,look_radius=0")->name(), "combined,look_radius=0");
  EXPECT_EQ(makeSpotDetector("combined,look_weight=1")->name(), "combined,look_weight=1");
  EXPECT_EQ(makeSpotDetector("combined,look_radius=2,look_weight=1")->name(),
            "combined,look_radius=2,look_weight=1");
  EXPECT_EQ(
      makeSpotDetector(makeSpotDetector("learned,look_radius=2,look_weight=0.25")->name())->name(),
      "learned,look_radius=2,look_weight=0.25");
  EXPECT_EQ(makeSpotDetector(makeSpotDetector("learned,look_radius=0")->name())->name(),
            "learned,look_radius=0");
  // The weight of no look-around, and the look-around without a verifier, change nothing.
  EXPECT_EQ(makeSpotDetector("combined,look_radius=0,look_weight=1")->name(),
            "combined,look_radius=0");
  EXPECT_EQ(makeSpotDetector("combined,verifier=none,look_radius=2")->name(),
            "combined,verifier=none");
  // How many ranked proposals are cropped: 8 in "combined" and 16 in "learned" by default.
  EXPECT_EQ(makeSpotDetector("combined,proposals=8")->name(), "combined");
  EXPECT_EQ(makeSpotDetector("learned,proposals=16")->name(), "learned");
  EXPECT_EQ(makeSpotDetector("combined,proposals=16")->name(), "combined,proposals=16");
  EXPECT_EQ(makeSpotDetector("learned,proposals=8")->name(), "learned,proposals=8");
  EXPECT_EQ(makeSpotDetector(makeSpotDetector("combined,proposals=0")->name())->name(),
            "combined,proposals=0");
  EXPECT_EQ(makeSpotDetector("combined,forward=opencv")->name(), "combined,forward=opencv");
  EXPECT_EQ(makeSpotDetector("learned,forward=own")->name(), "learned");
  EXPECT_EQ(makeSpotDetector("learned,verifier=none,forward=opencv+motion")->name(),
            "learned,verifier=none,forward=opencv+motion");
  EXPECT_EQ(makeSpotDetector(makeSpotDetector("combined,forward=opencv")->name())->name(),
            "combined,forward=opencv");
  const std::string options =
      "; options are verifier=PATH, verifier=none, verifier_weight=W (0 to 1), "
      "look_radius=R (0 to 3), look_weight=W (0 to 1), cores=N (0 to 4), proposals=N (0 to "
      "64) and forward=own|opencv";
  EXPECT_EQ(
      errorOf([] { makeSpotDetector("combined,forward=gpu"); }),
      "spot detector 'combined,forward=gpu': option 'forward=gpu' is not own or opencv" + options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,colour=red"); }),
            "spot detector 'combined,colour=red': option 'colour=red' is unknown" + options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,verifier"); }),
            "spot detector 'combined,verifier': option 'verifier' needs KEY=VALUE" + options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("learned,verifier_weight=1.5+motion"); }),
            "spot detector 'learned,verifier_weight=1.5+motion': option 'verifier_weight=1.5' "
            "is not 0 to 1" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,verifier_weight=0.5x"); }),
            "spot detector 'combined,verifier_weight=0.5x': option 'verifier_weight=0.5x' is "
            "not 0 to 1" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,look_radius=1.5"); }),
            "spot detector 'combined,look_radius=1.5': option 'look_radius=1.5' is not a whole "
            "number from 0 to 3" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,look_radius=4"); }),
            "spot detector 'combined,look_radius=4': option 'look_radius=4' is not a whole "
            "number from 0 to 3" +
                options);
  EXPECT_EQ(
      errorOf([] { makeSpotDetector("combined,look_weight=-1"); }),
      "spot detector 'combined,look_weight=-1': option 'look_weight=-1' is not 0 to 1" + options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,cores=5"); }),
            "spot detector 'combined,cores=5': option 'cores=5' is not a whole number from 0 "
            "to 4" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("learned,proposals=65"); }),
            "spot detector 'learned,proposals=65': option 'proposals=65' is not a whole number "
            "from 0 to 64" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,proposals=-1"); }),
            "spot detector 'combined,proposals=-1': option 'proposals=-1' is not a whole number "
            "from 0 to 64" +
                options);
  EXPECT_EQ(errorOf([] { makeSpotDetector("combined,verifier=/no/such.onnx"); }),
            "learned detector, verifier: model file '/no/such.onnx' does not exist");
  EXPECT_THAT(errorOf([] { makeSpotDetector("classical,verifier=none"); }),
              StartsWith("unknown spot detector 'classical,verifier=none'"));
}

TEST_F(ModelFileErrors, VerifierFileAndParametersAreChecked) {
  const std::string missing = (dir_ / "nope.onnx").string();
  LearnedDetectorParams p = combinedDetectorParams();
  p.verifier_path = missing;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector, verifier: model file '" + missing + "' does not exist");
  p.verifier_path = kTinyYolo;
  EXPECT_THAT(errorOf([&] { makeLearnedDetector(p); }),
              StartsWith("learned detector, verifier: model file '" + kTinyYolo +
                         "' does not have the crop-network layout"));
  p.verifier_path = kCrop32;
  p.verify_min_confidence = 1.5;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: verify_min_confidence and verifier_weight must be in [0, 1], got "
            "1.5 and 0.5");
  p.verify_min_confidence = 0.1;
  p.verifier_weight = -0.5;
  EXPECT_EQ(errorOf([&] { makeLearnedDetector(p); }),
            "learned detector: verify_min_confidence and verifier_weight must be in [0, 1], got "
            "0.1 and -0.5");
}

// "+motion": the names, and what does not take it.
TEST(MotionDetector, NamesAndWhatCannotTakeIt) {
  EXPECT_EQ(makeSpotDetector("combined+motion")->name(), "combined+motion");
  EXPECT_EQ(makeSpotDetector("learned+motion")->name(), "learned+motion");
  EXPECT_EQ(makeSpotDetector("combined:" + kCrop32 + "+motion")->name(),
            "combined:" + kCrop32 + "+motion");
  EXPECT_EQ(errorOf([] { makeSpotDetector("classical+motion"); }),
            "spot detector 'classical+motion': only learned and combined detectors take "
            "'+motion'");
  EXPECT_EQ(errorOf([] { makeLearnedDetector({.motion_proposals = -1}); }),
            "learned detector: motion_proposals and motion_lift_snr must be >= 0 and "
            "motion_lift_floor in [0, 1], got -1, 0 and 0.03");
}

// Images that are not a stream (every one a new scene, as in the hard sets) give exactly what
// the detector without the cue gives: the cue restarts on each.
TEST(MotionDetector, UnrelatedImagesAreJudgedAsWithoutTheCue) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(24680);
  auto plain = makeSpotDetector("combined");
  auto with_motion = makeSpotDetector("combined+motion");
  std::vector<SpotCandidate> a, b;
  int candidates = 0;
  for (int i = 0; i < 8; ++i) {
    SCOPED_TRACE(i);
    const RenderedFrame f =
        renderConditions(sampleConditions(DatasetKind::kHard, 0.2, rng), renderer, rng);
    ASSERT_EQ(plain->detect(f.frame.color, a), DetectStatus::kOk);
    ASSERT_EQ(with_motion->detect(f.frame.color, b), DetectStatus::kOk);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].pixel, b[k].pixel);
      EXPECT_EQ(a[k].confidence, b[k].confidence);
    }
    candidates += static_cast<int>(a.size());
  }
  EXPECT_GT(candidates, 0);
}

// A small red dot on a dark table looks like an LED in one image (the network alone takes it
// in 14 of these 30 frames). In a stream, one that appears and moves with a tremor is lifted to
// a spot in every frame; the same dot there from the first frame on (an
// LED) is not, and after reset() the detector judges as without the cue again.
TEST(MotionDetector, ADotThatAppearsIsLiftedOneThatWasThereIsNot) {
  auto plain = makeSpotDetector("combined");
  auto with_motion = makeSpotDetector("combined+motion");
  const auto dotAt = [](double x, double y, std::uint32_t seed) {
    drivers::ColorImage img = uniformImage(640, 480, 38, 36, 40);
    addGaussian(img, x, y, 0.9, 40, 30, 200);
    addNoise(img, 2, seed);
    return img;
  };
  const auto best = [](const std::vector<SpotCandidate>& c, double x, double y) {
    double conf = 0.0;
    for (const SpotCandidate& k : c) {
      if (std::hypot(k.pixel.x() - x, k.pixel.y() - y) <= 3.0) conf = std::max(conf, k.confidence);
    }
    return conf;
  };
  std::vector<SpotCandidate> a, b;
  for (std::uint32_t i = 0; i < 5; ++i) {
    const drivers::ColorImage empty = dotAt(-50.0, -50.0, i);
    plain->detect(empty, a);
    with_motion->detect(empty, b);
  }
  int taken = 0, lifted = 0;
  for (std::uint32_t i = 5; i < 35; ++i) {
    const double x = 300.4 + std::sin(0.7 * i), y = 200.2 + std::cos(1.1 * i);
    const drivers::ColorImage img = dotAt(x, y, i);
    ASSERT_EQ(plain->detect(img, a), DetectStatus::kOk);
    ASSERT_EQ(with_motion->detect(img, b), DetectStatus::kOk);
    taken += best(a, x, y) >= 0.55 ? 1 : 0;
    lifted += best(b, x, y) >= 0.55 ? 1 : 0;
  }
  EXPECT_LE(taken, 20) << "the network alone takes the dot";
  EXPECT_EQ(lifted, 30);

  with_motion->reset();
  for (std::uint32_t i = 0; i < 60; ++i) {
    const drivers::ColorImage img = dotAt(420.0, 300.0, 100 + i);
    ASSERT_EQ(plain->detect(img, a), DetectStatus::kOk);
    ASSERT_EQ(with_motion->detect(img, b), DetectStatus::kOk);
    EXPECT_EQ(best(b, 420.0, 300.0), best(a, 420.0, 300.0)) << "frame " << i;
  }
}

// The laser off, and things moving through the view at 0.3 m/s: a grey arm link, a glossy red
// box, a red ball, a glossy white can. Their edges give the cue pointer-like peaks (red light
// arriving), but the network rules a spot out there, so nothing is lifted to a spot.
TEST(MotionDetector, ThingsMovingThroughTheViewAreNoSpot) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(5);
  auto plain = makeSpotDetector("combined");
  auto with_motion = makeSpotDetector("combined+motion");
  MotionCue cue({.max_peaks = 4});
  std::vector<MotionPeak> peaks;
  std::vector<SpotCandidate> a, b;
  int pointer_like_peaks = 0, plain_false = 0, motion_false = 0;
  for (int k = 0; k < 45; ++k) {
    Scene scene = makeReferenceScene();
    const double s = 0.01 * k;  // 1 cm per frame
    Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
    link.translation() = Eigen::Vector3d(0.2 + s, -0.2 + 0.5 * s, 0.15);
    link.linear() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    scene.add(Primitive::capsule(link, 0.04, 0.3, Material::plain({0.25, 0.25, 0.28})));
    Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
    box.translation() = Eigen::Vector3d(0.6 - 0.5 * s, 0.1 + 0.3 * s, 0.025);
    scene.add(Primitive::box(box, {0.05, 0.05, 0.05}, Material::glossy({0.8, 0.1, 0.1})));
    scene.add(Primitive::sphere(Eigen::Vector3d(0.3 + 0.4 * s, 0.2, 0.03), 0.03,
                                Material::plain({0.9, 0.15, 0.1})));
    Eigen::Isometry3d can = Eigen::Isometry3d::Identity();
    can.translation() = Eigen::Vector3d(0.45, -0.25 + 0.6 * s, 0.06);
    scene.add(Primitive::cylinder(can, 0.03, 0.12, Material::glossy({0.9, 0.9, 0.9})));
    const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
    cue.observe(f.frame.color, peaks);
    pointer_like_peaks += static_cast<int>(peaks.size());
    ASSERT_EQ(plain->detect(f.frame.color, a), DetectStatus::kOk);
    ASSERT_EQ(with_motion->detect(f.frame.color, b), DetectStatus::kOk);
    plain_false += !a.empty() && a[0].confidence >= 0.55 ? 1 : 0;
    if (!b.empty() && b[0].confidence >= 0.55) {
      ++motion_false;
      ADD_FAILURE() << "frame " << k << ": a spot at (" << b[0].pixel.x() << ", " << b[0].pixel.y()
                    << "), confidence " << b[0].confidence;
    }
  }
  EXPECT_GE(pointer_like_peaks, 100);  // the cue does see red light arriving
  EXPECT_EQ(plain_false, 0);
  EXPECT_EQ(motion_false, 0);
}

}  // namespace
}  // namespace laserbt::perception
