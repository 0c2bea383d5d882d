#include "apps/eval_clips.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "tests/scratch_dir.h"

namespace laserbt::apps {
namespace {

using test_support::ScratchDir;

constexpr int kWidth = 64;
constexpr int kHeight = 48;

// A camera at the base origin looking along +z at a flat surface 1 m away: pixel (32, 24) is
// the point (0, 0, 1) in base_link.
ClipRow clipRow(bool spot, const Eigen::Vector3d& target) {
  ClipRow c;
  c.clip = 1;
  c.first_image = "000001.png";
  c.frames = 120;
  c.fps = 30.0;
  c.spot = spot;
  c.arrive_s = 0.5;
  c.target = target;
  c.intrinsics.width = kWidth;
  c.intrinsics.height = kHeight;
  c.intrinsics.fx = c.intrinsics.fy = 50.0;
  c.intrinsics.cx = 32.0;
  c.intrinsics.cy = 24.0;
  return c;
}

// Grey colour and a flat depth of 1 m, as the caller decodes them. Frame j also shows a spot
// at the candidates' pixel (32, 24) that trembles by a pixel from frame to frame, as a pointer
// worn on the head does: the spot path drops whatever stays still (a steady light, a frozen
// picture), so a judge fed one unchanging picture would see no spot at all.
drivers::RgbdFrame images(int j) {
  drivers::RgbdFrame f;
  f.color.width = f.depth.width = kWidth;
  f.color.height = f.depth.height = kHeight;
  f.color.bgr.assign(static_cast<std::size_t>(kWidth * kHeight * 3), 90);
  f.depth.mm.assign(static_cast<std::size_t>(kWidth * kHeight), 1000);
  const int cx = 32 + j % 2;
  for (int y = 23; y <= 25; ++y) {
    for (int x = cx - 1; x <= cx + 1; ++x) {
      std::fill_n(f.color.bgr.begin() + 3 * (y * kWidth + x), 3, std::uint8_t{255});
    }
  }
  return f;
}

perception::SpotCandidate candidateAt(double x, double y, double confidence = 0.9) {
  perception::SpotCandidate c;
  c.pixel = Eigen::Vector2d(x, y);
  c.confidence = confidence;
  c.radius_px = 2.0;
  return c;
}

/// Feeds `frames` frames; `at(j)` gives frame j's candidates.
template <class F>
void feed(ClipJudge& judge, int frames, F at) {
  for (int j = 0; j < frames; ++j) {
    drivers::RgbdFrame frame = images(j);
    const std::vector<perception::SpotCandidate> candidates = at(j);
    judge.frame(j, candidates, frame);
  }
}

const auto steady = [](int) { return std::vector<perception::SpotCandidate>{candidateAt(32, 24)}; };

TEST(ClipJudge, ASteadySpotSelectsTheTargetOnceEachDwellTimeHasPassed) {
  ClipJudge judge(clipRow(true, {0.0, 0.0, 1.0}));
  feed(judge, 40, steady);
  // The gate confirms the spot in the second frame (t = 1/30 s): the 1 s dwell is stable at
  // t = 31/30 s, 0.533 s after the user arrived (0.5 s).
  EXPECT_EQ(judge.button().kind, DwellOutcome::Kind::kSelected);
  EXPECT_NEAR(judge.button().after_arrival_s, 31.0 / 30.0 - 0.5, 1e-6);
  EXPECT_LT(judge.button().error_m, 0.005);
  EXPECT_EQ(judge.environment().kind, DwellOutcome::Kind::kNone);
  EXPECT_EQ(judge.reportedFrames(), 39);
}

TEST(ClipJudge, TheThreeSecondDwellNeedsThreeSeconds) {
  ClipJudge judge(clipRow(true, {0.0, 0.0, 1.0}));
  feed(judge, 120, steady);
  EXPECT_EQ(judge.environment().kind, DwellOutcome::Kind::kSelected);
  EXPECT_NEAR(judge.environment().after_arrival_s, 91.0 / 30.0 - 0.5, 1e-6);
}

TEST(ClipJudge, ADwellAwayFromTheTargetIsAWrongPlace) {
  ClipJudge judge(clipRow(true, {0.2, 0.0, 1.0}));
  feed(judge, 40, steady);
  EXPECT_EQ(judge.button().kind, DwellOutcome::Kind::kWrongPlace);
  EXPECT_NEAR(judge.button().error_m, 0.2, 0.005);
}

// A beam split by an outline, as in the dwell clips: the camera 1 m above the table looking
// down, the target on a box 0.3 m tall. The user's spot sweeps in over the table, so the track
// arrives on the part B past the box's edge; then the part A on the box, where the target is,
// shows as well. Followed as it came, B dwells into a wrong place 0.9 m away; the part that
// stands higher takes the track and the target is selected.
TEST(ClipJudge, ABeamSplitInTwoSelectsThePartOnTheObject) {
  ClipRow row = clipRow(true, {0.0, 0.0, 0.0});
  row.X_BaseCamera.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  row.X_BaseCamera.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  // A at (10, 24) on the box (depth 0.7 m) is the target; B at (60, 24) on the table, 50 px off.
  row.target = Eigen::Vector3d((10.0 - 32.0) / 50.0 * 0.7, 0.0, 0.3);
  const auto judged = [&](double split_rise_m) {
    perception::SpotPipelineParams path;
    path.steady.steady_for_s = 0.0;  // the candidates stand on a blank part of the image
    path.split_rise_m = split_rise_m;
    ClipJudge judge(row, path);
    for (int j = 0; j < 120; ++j) {
      drivers::RgbdFrame frame = images(j);
      for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < 20; ++x) frame.depth.mm[static_cast<std::size_t>(y * kWidth + x)] = 700;
      }
      std::vector<perception::SpotCandidate> c{candidateAt(60, 24)};
      if (j >= 10) c.push_back(candidateAt(10, 24, 0.95));
      judge.frame(j, c, frame);
    }
    return judge;
  };
  const ClipJudge followed = judged(0.0);
  EXPECT_EQ(followed.button().kind, DwellOutcome::Kind::kWrongPlace);
  EXPECT_EQ(followed.environment().kind, DwellOutcome::Kind::kWrongPlace);
  const ClipJudge higher = judged(0.02);
  EXPECT_EQ(higher.button().kind, DwellOutcome::Kind::kSelected);
  EXPECT_EQ(higher.environment().kind, DwellOutcome::Kind::kSelected);
  EXPECT_LT(higher.button().error_m, 0.005);
  EXPECT_EQ(higher.reportedFrames(), 119);  // no frame lost to the handover
}

TEST(ClipJudge, AnyDwellWithTheLaserOffIsAFalseSelection) {
  ClipJudge judge(clipRow(false, {0.0, 0.0, 0.0}));
  feed(judge, 40, steady);
  EXPECT_EQ(judge.button().kind, DwellOutcome::Kind::kFalseSelection);
}

TEST(ClipJudge, ACandidateOnAPictureThatDoesNotChangeSelectsNothing) {
  // The same picture in every frame (a frozen camera, or a fixed light): the spot path drops
  // the candidate once it has been still for 0.5 s, before either dwell completes. With
  // nothing at the pixel (too faint for a centroid), the same holds.
  for (const bool blank : {false, true}) {
    ClipJudge judge(clipRow(false, {0.0, 0.0, 0.0}));
    drivers::RgbdFrame frozen = images(0);
    if (blank) std::fill(frozen.color.bgr.begin(), frozen.color.bgr.end(), std::uint8_t{90});
    const std::vector<perception::SpotCandidate> c{candidateAt(32, 24)};
    for (int j = 0; j < 120; ++j) {
      drivers::RgbdFrame frame = frozen;
      judge.frame(j, c, frame);
    }
    EXPECT_EQ(judge.button().kind, DwellOutcome::Kind::kNone) << "blank " << blank;
    EXPECT_EQ(judge.environment().kind, DwellOutcome::Kind::kNone) << "blank " << blank;
    EXPECT_LT(judge.reportedFrames(), 16) << "blank " << blank;
  }
}

// A fixed light that a noise excursion makes live again after its drop (here: its picture
// moves by a pixel at frame 22) is reported twice for about half a second, 0.3 s apart.
// Joined by the dwell's dropout tolerance that would be a 1 s dwell with the laser off; the
// spot path retracts each stint, and the dwells start again on it.
TEST(ClipJudge, ALightReportedAgainAfterItsDropIsNoSelection) {
  const auto run = [](const ClipDwellParams& dwell) {
    ClipJudge judge(clipRow(false, {0.0, 0.0, 0.0}), {}, dwell);
    for (int j = 0; j < 90; ++j) {
      drivers::RgbdFrame frame = images(j < 22 ? 0 : 1);
      const std::vector<perception::SpotCandidate> c{candidateAt(j < 22 ? 32 : 33, 24)};
      judge.frame(j, c, frame);
    }
    return judge;
  };
  const ClipJudge retracted = run({});
  EXPECT_EQ(retracted.button().kind, DwellOutcome::Kind::kNone);
  // Frames 1-14 (confirmed in the second, dropped at 0.5 s) and 23-36.
  EXPECT_EQ(retracted.reportedFrames(), 28);
  EXPECT_EQ(retracted.retractions(), 2);
  const std::string row = perClipRow("d", clipRow(false, {0.0, 0.0, 0.0}), "x", retracted);
  EXPECT_EQ(row.substr(row.rfind(',')), ",2") << row;  // the last column
  EXPECT_EQ(run({.max_dropout_s = 0.4, .retractions = false}).button().kind,
            DwellOutcome::Kind::kFalseSelection);
  EXPECT_EQ(run({.max_dropout_s = 0.4}).button().kind, DwellOutcome::Kind::kNone);
  // With a tolerance shorter than the gap, nothing joins them either.
  EXPECT_EQ(run({.max_dropout_s = 0.2, .retractions = false}).button().kind,
            DwellOutcome::Kind::kNone);
}

TEST(ClipJudge, CandidatesBelowTheGateAndOneFrameFlickersSelectNothing) {
  ClipJudge weak(clipRow(false, {0.0, 0.0, 0.0}));
  feed(weak, 60,
       [](int) { return std::vector<perception::SpotCandidate>{candidateAt(32, 24, 0.5)}; });
  EXPECT_EQ(weak.reportedFrames(), 0);
  EXPECT_EQ(weak.button().kind, DwellOutcome::Kind::kNone);
  // A glint every fifth frame is never confirmed by the gate.
  ClipJudge flicker(clipRow(false, {0.0, 0.0, 0.0}));
  feed(flicker, 60, [](int j) {
    return j % 5 == 0 ? std::vector<perception::SpotCandidate>{candidateAt(32, 24)}
                      : std::vector<perception::SpotCandidate>{};
  });
  EXPECT_EQ(flicker.reportedFrames(), 0);
  EXPECT_EQ(flicker.button().kind, DwellOutcome::Kind::kNone);
  // The gate of the judge is the one given: at 0.45 the weak candidate is a spot.
  perception::SpotPipelineParams loose_path;
  loose_path.gate.min_confidence = 0.45;
  ClipJudge loose(clipRow(false, {0.0, 0.0, 0.0}), loose_path);
  feed(loose, 40,
       [](int) { return std::vector<perception::SpotCandidate>{candidateAt(32, 24, 0.5)}; });
  EXPECT_EQ(loose.button().kind, DwellOutcome::Kind::kFalseSelection);
}

TEST(ClipJudge, ASpotWithoutDepthSelectsNothing) {
  ClipJudge judge(clipRow(true, {0.0, 0.0, 1.0}));
  const std::vector<perception::SpotCandidate> c{candidateAt(32, 24)};
  for (int j = 0; j < 40; ++j) {
    drivers::RgbdFrame frame = images(j);
    std::fill(frame.depth.mm.begin(), frame.depth.mm.end(), 0);
    judge.frame(j, c, frame);
  }
  EXPECT_EQ(judge.reportedFrames(), 0);
  EXPECT_EQ(judge.button().kind, DwellOutcome::Kind::kNone);
}

TEST(ClipJudge, CountsTheFramesReportedRightAndWrongAgainstTheLabels) {
  ClipJudge judge(clipRow(true, {0.0, 0.0, 1.0}));
  const std::vector<perception::SpotCandidate> c{candidateAt(32, 24)};
  const std::optional<Eigen::Vector2d> here(Eigen::Vector2d(30, 24));   // 2 px off: right
  const std::optional<Eigen::Vector2d> there(Eigen::Vector2d(41, 24));  // 9 px off: wrong
  const std::optional<Eigen::Vector2d> none;
  int j = 0;
  auto give = [&](const std::vector<perception::SpotCandidate>& candidates,
                  const std::optional<Eigen::Vector2d>* label) {
    drivers::RgbdFrame frame = images(j);
    judge.frame(j++, candidates, frame, label);
  };
  while (j < 10) give(c, &here);  // frame 0 waits for confirmation
  while (j < 15) give(c, &there);
  while (j < 18) give(c, &none);
  give({}, &here);   // missed: neither right nor wrong
  give(c, nullptr);  // no label given: not counted
  EXPECT_EQ(judge.labelledFrames(), 19);
  EXPECT_EQ(judge.spotFrames(), 16);
  EXPECT_EQ(judge.rightFrames(), 9);
  EXPECT_EQ(judge.wrongFrames(), 8);
  EXPECT_EQ(judge.falseFrames(), 3);
  EXPECT_EQ(judge.reportedFrames(), 18);
}

TEST(ClipTally, CountsTheTargetsTheCameraNeverRecords) {
  ClipTally tally;
  const ClipRow on = clipRow(true, {0.0, 0.0, 1.0});
  const ClipRow off = clipRow(false, {0.0, 0.0, 0.0});
  drivers::RgbdFrame frame = images(0);
  const std::optional<Eigen::Vector2d> none;
  const std::optional<Eigen::Vector2d> here(Eigen::Vector2d(32, 24));
  const auto judged = [&](const ClipRow& row, const std::optional<Eigen::Vector2d>& label) {
    ClipJudge judge(row);
    for (int j = 0; j < 10; ++j) judge.frame(j, {}, frame, &label);
    return judge;
  };
  tally.add(on, judged(on, none));    // a target, never recorded
  tally.add(on, judged(on, here));    // a target, recorded (and missed)
  tally.add(off, judged(off, none));  // the laser off: not a target
  const nlohmann::json j = tally.json();
  EXPECT_EQ(j["unrecorded_spot_clips"], 1);
  EXPECT_EQ(j["spot_frames"], 10);
  EXPECT_EQ(j["false_frames"], 0);
  EXPECT_EQ(j["tracked_false_positive_rate"], 0.0);
}

TEST(ClipTally, CountsEachOutcomeOnce) {
  ClipTally tally;
  const ClipRow on = clipRow(true, {0.0, 0.0, 1.0});
  const ClipRow elsewhere = clipRow(true, {0.3, 0.0, 1.0});
  const ClipRow off = clipRow(false, {0.0, 0.0, 0.0});
  const auto judged = [](const ClipRow& row, int frames, bool with_spot) {
    ClipJudge judge(row);
    feed(judge, frames, [&](int) {
      return with_spot ? std::vector<perception::SpotCandidate>{candidateAt(32, 24)}
                       : std::vector<perception::SpotCandidate>{};
    });
    return judge;
  };
  tally.add(on, judged(on, 40, true));
  tally.add(elsewhere, judged(elsewhere, 40, true));
  tally.add(on, judged(on, 40, false));
  tally.add(off, judged(off, 40, true));
  tally.add(off, judged(off, 40, false));
  const nlohmann::json j = tally.json();
  EXPECT_EQ(j["clips"], 5);
  EXPECT_EQ(j["spot_clips"], 3);
  EXPECT_EQ(j["laser_off_clips"], 2);
  EXPECT_EQ(j["frames"], 5 * 120);
  EXPECT_EQ(j["frames_reported"], 3 * 39);
  EXPECT_EQ(j["spot_frames"], 0);            // fed without labels
  EXPECT_EQ(j["unrecorded_spot_clips"], 0);  // not known without labels
  EXPECT_EQ(j["wrong_frames"], 0);
  EXPECT_EQ(j["false_frames"], 0);
  const nlohmann::json& b = j["dwell_1s"];
  EXPECT_EQ(b["selected"], 1);
  EXPECT_EQ(b["wrong_place"], 1);
  EXPECT_EQ(b["missed"], 1);
  EXPECT_EQ(b["false_selections"], 1);
  EXPECT_NEAR(b["selection_rate"].get<double>(), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(b["median_s_after_arrival"].get<double>(), 31.0 / 30.0 - 0.5, 1e-6);
  const nlohmann::json& e = j["dwell_3s"];
  EXPECT_EQ(e["selected"], 0);
  EXPECT_EQ(e["missed"], 3);
  EXPECT_EQ(e["false_selections"], 0);
}

const char* kHeader =
    "clip,first_image,frames,fps,spot,arrive_s,target_x,target_y,target_z,camera_x,camera_y,"
    "camera_z,camera_qw,camera_qx,camera_qy,camera_qz,fx,fy,cx,cy\n";

std::string readError(const ScratchDir& dir, const std::string& text) {
  const auto path = dir.path() / "clips.csv";
  std::ofstream(path) << text;
  std::vector<ClipRow> clips;
  std::string error;
  EXPECT_FALSE(readClips(path, clips, error));
  return error;
}

TEST(ReadClips, ReadsEveryField) {
  const ScratchDir dir;
  std::ofstream(dir.path() / "clips.csv")
      << kHeader
      << "1,000001.png,135,30,1,0.84,0.4,0.05,0.1,0.43,-0.85,0.84,0,1,0,0,615,610,320,240\n"
      << "2,000136.png,135,30,0,0,0,0,0,0.43,-0.85,0.84,1,0,0,0,615,615,320,240\r\n";
  std::vector<ClipRow> clips;
  std::string error;
  ASSERT_TRUE(readClips(dir.path() / "clips.csv", clips, error)) << error;
  ASSERT_EQ(clips.size(), 2u);
  EXPECT_EQ(clips[0].first_image, "000001.png");
  EXPECT_EQ(clips[0].frames, 135);
  EXPECT_TRUE(clips[0].spot);
  EXPECT_DOUBLE_EQ(clips[0].arrive_s, 0.84);
  EXPECT_TRUE(clips[0].target.isApprox(Eigen::Vector3d(0.4, 0.05, 0.1)));
  EXPECT_TRUE(clips[0].X_BaseCamera.translation().isApprox(Eigen::Vector3d(0.43, -0.85, 0.84)));
  // w = 0, x = 1: half a turn about x.
  EXPECT_TRUE((clips[0].X_BaseCamera.linear() * Eigen::Vector3d::UnitY())
                  .isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(clips[0].intrinsics.fy, 610.0);
  EXPECT_FALSE(clips[1].spot);
  EXPECT_EQ(clips[1].first_image, "000136.png");
}

TEST(ReadClips, ErrorsNameTheFileAndLine) {
  const ScratchDir dir;
  const std::string file = (dir.path() / "clips.csv").string();
  EXPECT_EQ(readError(dir, "clip,first\n").rfind(file + ":1: error: header", 0), 0u);
  const std::string good =
      "1,000001.png,135,30,1,0.84,0.4,0.05,0.1,0.43,-0.85,0.84,1,0,0,0,615,615,320,240\n";
  std::string e =
      readError(dir, std::string(kHeader) + good +
                         "2,000136.png,135,30,1,x,0,0,0,0,0,0,1,0,0,0,615,615,320,240\n");
  EXPECT_EQ(e.rfind(file + ":3: error: field 6 is not a number: 'x'", 0), 0u) << e;
  e = readError(dir, std::string(kHeader) + "1,000001.png,135,30\n");
  EXPECT_EQ(e.rfind(file + ":2: error: expected 20 fields, got 4", 0), 0u) << e;
  e = readError(
      dir, std::string(kHeader) + "1,000001.png,135,30,1,0,0,0,0,0,0,0,2,0,0,0,615,615,320,240\n");
  EXPECT_NE(e.find(":2: error: camera quaternion"), std::string::npos) << e;
  e = readError(
      dir, std::string(kHeader) + "1,000001.png,0,30,1,0,0,0,0,0,0,0,1,0,0,0,615,615,320,240\n");
  EXPECT_NE(e.find(":2: error: frames"), std::string::npos) << e;
  e = readError(
      dir, std::string(kHeader) + "1,000001.png,10,30,2,0,0,0,0,0,0,0,1,0,0,0,615,615,320,240\n");
  EXPECT_NE(e.find(":2: error: spot must be 0 or 1"), std::string::npos) << e;
  e = readError(dir, "");
  EXPECT_NE(e.find("empty file"), std::string::npos) << e;
}

}  // namespace
}  // namespace laserbt::apps
