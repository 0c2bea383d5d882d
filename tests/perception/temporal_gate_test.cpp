#include "perception/temporal_gate.h"

#include <gtest/gtest.h>

namespace laserbt::perception {
namespace {

SpotCandidate at(double x, double y, double confidence = 0.9) {
  return SpotCandidate{{x, y}, confidence, 3.0};
}

TEST(TemporalGate, SingleFrameFlickerIsNeverReported) {
  TemporalGate gate;
  EXPECT_FALSE(gate.update({at(100, 100)}));
  EXPECT_FALSE(gate.update({}));
  EXPECT_FALSE(gate.update({at(400, 300)}));  // another flicker elsewhere
  EXPECT_FALSE(gate.update({}));
  EXPECT_FALSE(gate.tracking());
}

TEST(TemporalGate, ConfirmsAfterConsecutiveConsistentFrames) {
  TemporalGate gate;
  EXPECT_FALSE(gate.update({at(100, 100)}));
  const auto s = gate.update({at(104, 98)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 104);
  EXPECT_TRUE(gate.tracking());
}

TEST(TemporalGate, InconsistentSecondFrameDoesNotConfirm) {
  TemporalGate gate;
  EXPECT_FALSE(gate.update({at(100, 100)}));
  EXPECT_FALSE(gate.update({at(300, 100)}));  // 200 px away: a new tentative track
  EXPECT_TRUE(gate.update({at(302, 101)}));
}

TEST(TemporalGate, PrefersTheTrackOverAStrongerDistractor) {
  TemporalGate gate;
  gate.update({at(100, 100, 0.7)});
  gate.update({at(101, 100, 0.7)});
  // A brighter candidate appears far away and stays: the track is followed.
  for (int i = 0; i < 5; ++i) {
    const auto s = gate.update({at(500, 400, 0.99), at(102 + i, 100, 0.7)});
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->pixel.y(), 100.0, 1e-12) << "frame " << i;
  }
}

TEST(TemporalGate, SwitchesToANewSpotWhenTheTrackIsLost) {
  TemporalGate gate;
  gate.update({at(100, 100)});
  gate.update({at(100, 100)});
  EXPECT_FALSE(gate.update({at(500, 400)}));  // the spot jumped: needs confirmation
  const auto s = gate.update({at(505, 402)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 505);
}

// A steady LED beside the spot is a confirmed newcomer in every frame. One frame in which the
// detector misses the spot must not hand it the track (that restarted the user's dwell); two
// in a row do, as a spot that jumped elsewhere would need anyway.
TEST(TemporalGate, ASteadyDistractorTakesOverOnlyAfterTwoMissedFrames) {
  TemporalGate gate;
  for (int i = 0; i < 4; ++i) {
    const auto s = gate.update({at(100, 100), at(500, 400, 0.8)});
    if (i > 0) {
      ASSERT_TRUE(s);
      EXPECT_DOUBLE_EQ(s->pixel.x(), 100);
    }
  }
  EXPECT_FALSE(gate.update({at(500, 400, 0.8)}));  // the spot missed once: nothing reported
  auto s = gate.update({at(101, 100), at(500, 400, 0.8)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 101);
  EXPECT_FALSE(gate.update({at(500, 400, 0.8)}));
  s = gate.update({at(500, 400, 0.8)});  // missed twice in a row: the other track takes over
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 500);
  // With takeover_missed_frames = 1 the first missed frame hands it over.
  TemporalGate eager(TemporalGateParams{.takeover_missed_frames = 1});
  for (int i = 0; i < 4; ++i) eager.update({at(100, 100), at(500, 400, 0.8)});
  s = eager.update({at(500, 400, 0.8)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 500);
}

TEST(TemporalGate, EveryConfirmedTrackHasItsOwnNumber) {
  TemporalGate gate(TemporalGateParams{.max_missed_frames = 2});
  EXPECT_EQ(gate.trackId(), 0u);
  gate.update({at(100, 100)});
  EXPECT_EQ(gate.trackId(), 0u);  // tentative only
  gate.update({at(101, 100)});
  EXPECT_EQ(gate.trackId(), 1u);
  gate.update({});
  EXPECT_EQ(gate.trackId(), 1u);  // kept through a tolerated dropout
  gate.update({at(102, 100)});
  EXPECT_EQ(gate.trackId(), 1u);
  // Another spot takes over after two missed frames: a new track.
  gate.update({at(400, 300)});
  gate.update({at(401, 300)});
  EXPECT_EQ(gate.trackId(), 2u);
  for (int i = 0; i < 3; ++i) gate.update({});
  EXPECT_EQ(gate.trackId(), 0u);  // lost
  gate.update({at(402, 300)});
  gate.update({at(402, 301)});
  EXPECT_EQ(gate.trackId(), 3u);  // the same place again is a new track
  gate.reset();
  EXPECT_EQ(gate.trackId(), 0u);
}

// Rule 5: a beam split by an object's outline shows two spots in every frame, one on the object
// and one on the surface behind it. The gate keeps its track and says that a second confirmed
// spot is in view.
TEST(TemporalGate, ASecondConfirmedSpotBesideTheTrackIsARival) {
  TemporalGate gate;
  gate.update({at(100, 100)});
  ASSERT_TRUE(gate.update({at(101, 100)}));
  EXPECT_FALSE(gate.rivalled());
  // The other part appears 60 px away: in its first frame it may be a flicker.
  auto s = gate.update({at(102, 100), at(160, 100, 0.95)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 102);
  EXPECT_FALSE(gate.rivalled());
  // In its second it is a second spot, even when it is the stronger one: the track is kept.
  s = gate.update({at(161, 100, 0.95), at(101, 100)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 101);
  EXPECT_TRUE(gate.rivalled());
  EXPECT_TRUE(gate.update({at(100, 100), at(160, 101)}));
  EXPECT_TRUE(gate.rivalled());
  // A frame without it ends the rivalry, and it must be confirmed again.
  gate.update({at(100, 100)});
  EXPECT_FALSE(gate.rivalled());
  gate.update({at(100, 100), at(160, 100)});
  EXPECT_FALSE(gate.rivalled());
  gate.update({at(100, 100), at(160, 100)});
  EXPECT_TRUE(gate.rivalled());
  ASSERT_TRUE(gate.rival());
  EXPECT_DOUBLE_EQ(gate.rival()->pixel.x(), 160);
  // A frame in which the track is not continued is no rivalry: the newcomer may take over.
  EXPECT_FALSE(gate.update({at(160, 100)}));
  EXPECT_FALSE(gate.rivalled());
  EXPECT_FALSE(gate.rival());
  gate.update({at(100, 100), at(160, 100)});
  gate.update({at(100, 100), at(160, 100)});
  ASSERT_TRUE(gate.rivalled());
  gate.reset();
  EXPECT_FALSE(gate.rivalled());
}

// The spot pipeline hands the track to the other part of a split beam.
TEST(TemporalGate, TakeRivalSwapsTheTrackAndTheNewcomer) {
  TemporalGate gate;
  EXPECT_FALSE(gate.takeRival());  // nothing to take
  gate.update({at(100, 100)});
  gate.update({at(100, 100)});
  gate.update({at(100, 100), at(160, 100)});
  EXPECT_FALSE(gate.takeRival());  // a newcomer seen once is no rival yet
  EXPECT_EQ(gate.trackId(), 1u);
  gate.update({at(100, 100), at(160, 100)});
  const auto taken = gate.takeRival();
  ASSERT_TRUE(taken);
  EXPECT_DOUBLE_EQ(taken->pixel.x(), 160);
  EXPECT_EQ(gate.trackId(), 2u);
  // From now on the track is the other part, and the first one its rival.
  const auto s = gate.update({at(101, 100, 0.99), at(161, 100)});
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->pixel.x(), 161);
  ASSERT_TRUE(gate.rivalled());
  EXPECT_DOUBLE_EQ(gate.rival()->pixel.x(), 101);
  EXPECT_EQ(gate.trackId(), 2u);
  // The part taken is a track like any other: it survives a missed frame, and the first
  // part cannot take it back by the missed frame alone.
  EXPECT_FALSE(gate.update({at(101, 100)}));
  EXPECT_TRUE(gate.update({at(101, 100), at(161, 100)}));
  EXPECT_EQ(gate.trackId(), 2u);
}

TEST(TemporalGate, NoRivalInsideTheTracksGateOrBelowTheGatesConfidence) {
  TemporalGate gate;
  gate.update({at(100, 100)});
  gate.update({at(100, 100)});
  for (int i = 0; i < 5; ++i) {
    // 30 px away is inside the 40 px gate (a halo or a streak of the same spot); 0.5 is below
    // the 0.55 gate.
    ASSERT_TRUE(gate.update({at(100, 100), at(130, 100), at(300, 100, 0.5)}));
    EXPECT_FALSE(gate.rivalled()) << "frame " << i;
  }
}

TEST(TemporalGate, TrackSurvivesShortDropoutsOnly) {
  TemporalGate gate(TemporalGateParams{.max_missed_frames = 2});
  gate.update({at(100, 100)});
  EXPECT_FALSE(gate.trackPixel());  // tentative only
  gate.update({at(100, 100)});
  EXPECT_FALSE(gate.update({}));
  EXPECT_FALSE(gate.update({}));
  ASSERT_TRUE(gate.trackPixel());  // kept through the dropout, where it was last seen
  EXPECT_EQ(*gate.trackPixel(), Eigen::Vector2d(100, 100));
  EXPECT_TRUE(gate.update({at(103, 100)}));  // back within the tolerance: reported at once
  EXPECT_EQ(*gate.trackPixel(), Eigen::Vector2d(103, 100));
  EXPECT_FALSE(gate.update({}));
  EXPECT_FALSE(gate.update({}));
  EXPECT_FALSE(gate.update({}));  // third miss: track dropped
  EXPECT_FALSE(gate.tracking());
  EXPECT_FALSE(gate.trackPixel());
  EXPECT_FALSE(gate.update({at(103, 100)}));  // must be confirmed again
}

TEST(TemporalGate, MoveTrackPutsTheSameTrackOnAnotherCandidate) {
  TemporalGate gate;
  gate.moveTrack(at(5, 5));  // no track: nothing
  EXPECT_FALSE(gate.tracking());
  gate.update({at(100, 100)});
  ASSERT_TRUE(gate.update({at(100, 100)}));
  const std::uint64_t id = gate.trackId();
  gate.moveTrack(at(130, 100));
  EXPECT_EQ(gate.trackId(), id);
  EXPECT_EQ(*gate.trackPixel(), Eigen::Vector2d(130, 100));
  // The gate is centred there now: 165 is inside it, and the old place's 70 is not.
  const auto next = gate.update({at(70, 100, 0.99), at(165, 100, 0.8)});
  ASSERT_TRUE(next);
  EXPECT_EQ(next->pixel, Eigen::Vector2d(165, 100));
  EXPECT_EQ(gate.trackId(), id);
}

TEST(TemporalGate, IgnoresLowConfidence) {
  TemporalGate gate;
  EXPECT_FALSE(gate.update({at(100, 100, 0.5)}));
  EXPECT_FALSE(gate.update({at(100, 100, 0.5)}));
  EXPECT_FALSE(gate.update({at(100, 100, 0.5)}));
}

TEST(TemporalGate, ConfirmFramesOneReportsImmediately) {
  TemporalGate gate(TemporalGateParams{.confirm_frames = 1});
  EXPECT_TRUE(gate.update({at(100, 100)}));
}

TEST(TemporalGate, RejectsBadParameters) {
  try {
    TemporalGate gate(TemporalGateParams{.confirm_frames = 0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "TemporalGate: confirm_frames must be >= 1, got 0");
  }
  EXPECT_THROW(TemporalGate(TemporalGateParams{.gate_radius_px = 0.0}), std::invalid_argument);
  EXPECT_THROW(TemporalGate(TemporalGateParams{.max_missed_frames = -1}), std::invalid_argument);
  EXPECT_THROW(TemporalGate(TemporalGateParams{.takeover_missed_frames = 0}),
               std::invalid_argument);
  EXPECT_THROW(
      TemporalGate(TemporalGateParams{.max_missed_frames = 2, .takeover_missed_frames = 4}),
      std::invalid_argument);
  EXPECT_NO_THROW(
      TemporalGate(TemporalGateParams{.max_missed_frames = 2, .takeover_missed_frames = 3}));
}

}  // namespace
}  // namespace laserbt::perception
