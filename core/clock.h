#pragma once
// Time for every laserbt module. Logic code never reads the system clock directly: it is
// handed a Clock, so the simulator and the tests run on simulated time, deterministically.

#include <atomic>
#include <chrono>

namespace laserbt {

/// A point in time, as nanoseconds since the epoch of the clock that produced it.
using Timestamp = std::chrono::nanoseconds;
/// A span of time in nanoseconds.
using Duration = std::chrono::nanoseconds;

/// Seconds as a double, for formulas written in SI units.
inline double toSeconds(Duration d) { return std::chrono::duration<double>(d).count(); }
inline Duration fromSeconds(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

/// Source of the current time. Implementations must be safe to call from any thread.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Timestamp now() const = 0;
};

/// Monotonic wall time (std::chrono::steady_clock). The only place laserbt reads it.
class SteadyClock final : public Clock {
 public:
  Timestamp now() const override {
    return std::chrono::duration_cast<Timestamp>(
        std::chrono::steady_clock::now().time_since_epoch());
  }
};

/// Simulated time that moves only when told to. Starts at zero.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Timestamp start = Timestamp{0}) : now_(start.count()) {}
  Timestamp now() const override { return Timestamp{now_.load(std::memory_order_acquire)}; }
  void advance(Duration d) { now_.fetch_add(d.count(), std::memory_order_acq_rel); }
  void set(Timestamp t) { now_.store(t.count(), std::memory_order_release); }

 private:
  std::atomic<Timestamp::rep> now_;
};

}  // namespace laserbt
