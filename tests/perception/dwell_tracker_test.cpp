#include "perception/dwell_tracker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "core/clock.h"

namespace laserbt::perception {
namespace {

using std::chrono::milliseconds;

SpotObservation seen(const Eigen::Vector3d& p) {
  SpotObservation o;
  o.present = true;
  o.status = SpotStatus::kPresent;
  o.point = p;
  return o;
}
SpotObservation lost() { return SpotObservation{}; }

TEST(DwellTracker, StableAfterDwellTimeWithJitterInsideTheRadius) {
  ManualClock clock;
  DwellTracker dwell;  // paper defaults: 0.04 m, 3 s
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.012, 0.012);
  const Eigen::Vector3d target(0.45, 0.1, 0.0);
  for (int k = 0; k < 90; ++k) {  // 30 Hz for 2.97 s
    const auto& s =
        dwell.update(seen(target + Eigen::Vector3d(jitter(rng), jitter(rng), 0)), clock.now());
    EXPECT_FALSE(s.stable) << "frame " << k;
    clock.advance(milliseconds(33));
  }
  clock.set(milliseconds(3000));
  const auto& s = dwell.update(seen(target), clock.now());
  EXPECT_TRUE(s.stable);
  EXPECT_DOUBLE_EQ(s.progress, 1.0);
  EXPECT_LT((s.point - target).norm(), 0.005);
}

TEST(DwellTracker, LeavingTheRadiusRestartsTheDwell) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.radius_m = 0.04, .dwell_time_s = 1.0});
  dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  clock.advance(milliseconds(900));
  dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  clock.advance(milliseconds(50));
  const auto& moved = dwell.update(seen({0.36, 0.0, 0.0}), clock.now());  // 6 cm away
  EXPECT_FALSE(moved.stable);
  // Away for longer than a tolerated dropout: the dwell restarts where the spot went, from
  // when it went there.
  clock.advance(milliseconds(999));
  EXPECT_FALSE(dwell.update(seen({0.36, 0.0, 0.0}), clock.now()).stable);
  clock.advance(milliseconds(1));
  const auto& s = dwell.update(seen({0.36, 0.0, 0.0}), clock.now());
  EXPECT_TRUE(s.stable);
  EXPECT_TRUE(s.point.isApprox(Eigen::Vector3d(0.36, 0.0, 0.0)));
}

// A distractor reported for a few frames (the gate handing the track to an LED while the
// detector misses the spot) neither restarts the dwell nor joins its point, and the dwell
// cannot complete while the spot is elsewhere.
TEST(DwellTracker, BriefExcursionNeitherRestartsNorCompletesTheDwell) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.radius_m = 0.04, .dwell_time_s = 1.0, .max_dropout_s = 0.3});
  const Eigen::Vector3d a(0.3, 0.0, 0.0), b(0.3, 0.2, 0.0);
  for (int ms = 0; ms < 500; ms += 33) {
    clock.set(milliseconds(ms));
    dwell.update(seen(a), clock.now());
  }
  for (int ms = 500; ms <= 700; ms += 33) {  // 0.2 s at b
    clock.set(milliseconds(ms));
    const auto& s = dwell.update(seen(b), clock.now());
    EXPECT_TRUE(s.dwelling);
    EXPECT_FALSE(s.stable);
    EXPECT_TRUE(s.point.isApprox(a));
  }
  clock.set(milliseconds(800));
  EXPECT_FALSE(dwell.update(seen(a), clock.now()).stable);
  clock.set(milliseconds(1000));
  const auto& done = dwell.update(seen(a), clock.now());
  EXPECT_TRUE(done.stable);  // timed from 0 s: the excursion cost nothing
  EXPECT_TRUE(done.point.isApprox(a));

  DwellTracker late(DwellParams{.radius_m = 0.04, .dwell_time_s = 1.0, .max_dropout_s = 0.3});
  clock.set(milliseconds(0));
  late.update(seen(a), clock.now());
  clock.set(milliseconds(950));
  late.update(seen(a), clock.now());
  clock.set(milliseconds(1000));
  EXPECT_FALSE(late.update(seen(b), clock.now()).stable);  // 1 s passed, but the spot is at b
  clock.set(milliseconds(1100));
  EXPECT_FALSE(late.update(seen(b), clock.now()).stable);
  clock.set(milliseconds(1150));
  EXPECT_TRUE(late.update(seen(a), clock.now()).stable);  // back within 0.3 s
}

// A spot that wanders (each point farther than the radius from the last) never forms an
// excursion long enough to take over from points that do not exist, and never completes.
TEST(DwellTracker, AMovingSpotNeverCompletes) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.radius_m = 0.04, .dwell_time_s = 1.0, .max_dropout_s = 0.3});
  for (int k = 0; k < 90; ++k) {
    clock.set(milliseconds(33 * k));
    const auto& s = dwell.update(seen({0.1 + 0.05 * k, 0.0, 0.0}), clock.now());
    EXPECT_FALSE(s.stable) << "frame " << k;
    EXPECT_LT(s.held_s, 0.3 + 0.034) << "frame " << k;
  }
}

TEST(DwellTracker, ToleratesShortDropouts) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  clock.advance(milliseconds(400));
  dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  for (int k = 0; k < 9; ++k) {  // 0.27 s without the spot
    clock.advance(milliseconds(30));
    EXPECT_TRUE(dwell.update(lost(), clock.now()).dwelling);
  }
  clock.set(milliseconds(1000));
  EXPECT_TRUE(dwell.update(seen({0.3, 0.0, 0.0}), clock.now()).stable);
}

TEST(DwellTracker, ADwellNeverCompletesInADropout) {
  // Seen for half a second, then gone: the tolerance keeps the dwell, but a dwell the spot was
  // seen over for half its time is not stable, however long the clock runs within it.
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.5});
  for (int t = 0; t <= 500; t += 50) {
    clock.set(milliseconds(t));
    dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  }
  for (int t = 550; t <= 1000; t += 50) {
    clock.set(milliseconds(t));
    const DwellState& s = dwell.update(lost(), clock.now());
    EXPECT_TRUE(s.dwelling) << t;
    EXPECT_FALSE(s.stable) << t;
    EXPECT_DOUBLE_EQ(s.progress, 0.5) << t;  // stands still while the spot is gone
  }
  // Seen again within the tolerance, at or after the dwell time: stable then.
  clock.set(milliseconds(1000));
  EXPECT_TRUE(dwell.update(seen({0.3, 0.0, 0.0}), clock.now()).stable);
  // Once stable, a tolerated dropout keeps it so.
  clock.set(milliseconds(1300));
  EXPECT_TRUE(dwell.update(lost(), clock.now()).stable);
}

TEST(DwellTracker, LongDropoutEndsTheDwell) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  dwell.update(seen({0.3, 0.0, 0.0}), clock.now());
  clock.advance(milliseconds(301));
  const auto& s = dwell.update(lost(), clock.now());
  EXPECT_FALSE(s.dwelling);
  EXPECT_FALSE(s.stable);
  clock.set(milliseconds(1000));
  EXPECT_FALSE(dwell.update(seen({0.3, 0.0, 0.0}), clock.now()).stable);  // started again
}

TEST(DwellTracker, StaleObservationsDoNotKeepADwellAlive) {
  // A frozen camera delivers the same old observation: through freshObservation it is "no
  // spot", so the dwell ends after the dropout tolerance instead of completing.
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  SpotObservation frozen = seen({0.3, 0.0, 0.0});
  frozen.stamp = clock.now();
  dwell.update(frozen, clock.now());
  clock.advance(milliseconds(1500));
  frozen.present = false;  // what freshObservation(frozen, now, 0.2 s) returns now
  frozen.status = SpotStatus::kStale;
  EXPECT_FALSE(dwell.update(frozen, clock.now()).stable);
}

// The spot pipeline counts a retraction when the track it reported turns out to be a steady
// light (spot_pipeline.h): the dwell held so far was the light's, and starts again.
TEST(DwellTracker, ARetractionEndsTheDwellWhateverTheObservationsStatus) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  const Eigen::Vector3d light(0.4, 0.2, 0.0);
  for (int k = 0; k < 15; ++k) {  // 0.5 s on the light, count 0
    EXPECT_TRUE(dwell.update(seen(light), clock.now()).dwelling);
    clock.advance(milliseconds(33));
  }
  SpotObservation dropped = lost();  // the frame in which the filter drops the light
  dropped.retractions = 1;
  const DwellState& after = dwell.update(dropped, clock.now());
  EXPECT_FALSE(after.dwelling);
  EXPECT_DOUBLE_EQ(after.held_s, 0.0);
  // Back within the tolerated dropout: a new dwell, counted from here, not from the light.
  clock.advance(milliseconds(100));
  SpotObservation again = seen(light);
  again.retractions = 1;
  const Timestamp restart = clock.now();
  EXPECT_TRUE(dwell.update(again, clock.now()).dwelling);
  for (int k = 0; k < 29; ++k) {
    clock.advance(milliseconds(33));
    EXPECT_FALSE(dwell.update(again, clock.now()).stable) << "frame " << k;
  }
  clock.set(restart + milliseconds(1000));
  EXPECT_TRUE(dwell.update(again, clock.now()).stable);
  // Without the retraction the same observations complete the dwell on the light at 1 s.
  DwellTracker blind(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  ManualClock c2;
  for (int k = 0; k < 15; ++k) {
    blind.update(seen(light), c2.now());
    c2.advance(milliseconds(33));
  }
  blind.update(lost(), c2.now());
  c2.advance(milliseconds(100));
  bool stable = false;
  for (int k = 0; k < 16 && !stable; ++k) {
    stable = blind.update(seen(light), c2.now()).stable;
    c2.advance(milliseconds(33));
  }
  EXPECT_TRUE(stable);
}

// A beam at an object's edge slips whole to the table behind and back: the true spot
// alternates between two places. The dwell that replaced the first place does not complete
// until a dwell time has passed since the spot was last back there.
TEST(DwellTracker, ASpotGoingBackAndForthBetweenTwoPlacesCompletesNeither) {
  const Eigen::Vector3d a(0.30, 0.00, 0.05), b(0.30, 0.20, 0.0);
  const auto first_stable = [&](bool goes_back) {
    ManualClock clock;
    DwellTracker dwell(DwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.5});
    for (int k = 0; k < 120; ++k) {  // 30 Hz for 4 s
      const double t = k / 30.0;
      const bool at_a = t < 0.6 || (goes_back && t >= 1.2 && t < 1.3);
      if (dwell.update(seen(at_a ? a : b), clock.now()).stable) {
        return std::make_pair(t, dwell.state().point);
      }
      clock.advance(std::chrono::nanoseconds(33'333'333));
    }
    return std::make_pair(-1.0, Eigen::Vector3d(0, 0, 0));
  };
  // Moved from A to B for good: the dwell on B counts from when the spot got there.
  const auto [moved_at, moved_point] = first_stable(false);
  EXPECT_NEAR(moved_at, 1.6, 0.04);
  EXPECT_TRUE(moved_point.isApprox(b));
  // Back at A for 0.1 s at 1.2 s: B is not stable until a second after that.
  const auto [back_at, back_point] = first_stable(true);
  EXPECT_NEAR(back_at, 2.3, 0.04);
  EXPECT_TRUE(back_point.isApprox(b));
}

TEST(DwellTracker, RejectsBadParameters) {
  try {
    DwellTracker d(DwellParams{.radius_m = 0.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "DwellTracker: radius_m must be > 0, got 0.000000");
  }
  EXPECT_THROW(DwellTracker(DwellParams{.dwell_time_s = -1}), std::invalid_argument);
  EXPECT_THROW(DwellTracker(DwellParams{.max_dropout_s = -0.1}), std::invalid_argument);
}

TEST(KeyDwellTracker, ButtonPressedAfterOneSecond) {
  ManualClock clock;
  KeyDwellTracker dwell;  // 1 s
  for (int k = 0; k < 30; ++k) {
    EXPECT_FALSE(dwell.update(std::string("x_plus"), clock.now())) << k;
    clock.advance(milliseconds(33));
  }
  clock.set(milliseconds(1000));
  EXPECT_EQ(dwell.update(std::string("x_plus"), clock.now()), "x_plus");
}

TEST(KeyDwellTracker, BriefExcursionKeepsTheKeyLongOneRestarts) {
  ManualClock clock;
  KeyDwellTracker dwell(KeyDwellParams{.dwell_time_s = 1.0, .max_dropout_s = 0.3});
  for (int t = 0; t <= 400; t += 100) {
    clock.set(milliseconds(t));
    dwell.update(std::string("open_gripper"), clock.now());
  }
  clock.set(milliseconds(500));
  dwell.update(std::string("close_gripper"), clock.now());  // brief excursion
  clock.set(milliseconds(600));
  dwell.update(std::nullopt, clock.now());
  clock.set(milliseconds(700));
  dwell.update(std::string("open_gripper"), clock.now());
  EXPECT_EQ(dwell.currentKey(), "open_gripper");
  clock.set(milliseconds(1000));
  EXPECT_EQ(dwell.update(std::string("open_gripper"), clock.now()), "open_gripper");
  // Now on another key for longer than the tolerance: a new dwell on that key.
  clock.set(milliseconds(1400));
  dwell.update(std::string("z_plus"), clock.now());
  EXPECT_EQ(dwell.currentKey(), "z_plus");
  EXPECT_DOUBLE_EQ(dwell.progress(), 0.0);
}

TEST(KeyDwellTracker, AKeyNeverCompletesWhileItIsNotSeen) {
  ManualClock clock;
  KeyDwellTracker dwell;  // 1 s, tolerates 0.5 s
  for (int t = 0; t <= 600; t += 100) {
    clock.set(milliseconds(t));
    EXPECT_EQ(dwell.update(std::string("open_gripper"), clock.now()), std::nullopt);
  }
  // On a neighbour, then on nothing, past the dwell time but within the tolerance: no press.
  clock.set(milliseconds(800));
  EXPECT_EQ(dwell.update(std::string("close_gripper"), clock.now()), std::nullopt);
  clock.set(milliseconds(1050));
  EXPECT_EQ(dwell.update(std::nullopt, clock.now()), std::nullopt);
  EXPECT_DOUBLE_EQ(dwell.progress(), 0.6);
  // Back on it within the tolerance: pressed now.
  clock.set(milliseconds(1100));
  EXPECT_EQ(dwell.update(std::string("open_gripper"), clock.now()), "open_gripper");
}

TEST(KeyDwellTracker, NoKeyForLongEndsTheDwell) {
  ManualClock clock;
  KeyDwellTracker dwell;  // tolerates 0.5 s
  dwell.update(std::string("x_plus"), clock.now());
  clock.set(milliseconds(450));
  EXPECT_FALSE(dwell.update(std::nullopt, clock.now()));
  EXPECT_EQ(dwell.currentKey(), "x_plus");
  clock.set(milliseconds(600));
  EXPECT_FALSE(dwell.update(std::nullopt, clock.now()));
  EXPECT_EQ(dwell.currentKey(), "");
}

TEST(DwellTracker, TheDefaultToleranceIsHalfASecond) {
  ManualClock clock;
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0});
  const Eigen::Vector3d p(0.3, 0.0, 0.0);
  dwell.update(seen(p), clock.now());
  clock.set(milliseconds(480));
  EXPECT_TRUE(dwell.update(lost(), clock.now()).dwelling);
  clock.set(milliseconds(520));
  EXPECT_FALSE(dwell.update(lost(), clock.now()).dwelling);
}

}  // namespace
}  // namespace laserbt::perception
