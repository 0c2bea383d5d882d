#include "apps/daemon/frame_recorder.h"

#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

namespace laserbt::daemon {

struct FrameRecorder::Impl {
  Impl(const std::filesystem::path& d, const drivers::RecorderParams& params, std::size_t most)
      : dir(d), recorder(d, params), max_frames(most) {}

  void run() {
    std::unique_lock lock(mutex);
    while (true) {
      wake.wait(lock, [&] { return stopping || full; });
      if (!full) return;  // stopping with nothing left to write
      std::swap(writing, slot);  // the slot is free for the next frame at once
      full = false;
      writing_now = true;
      lock.unlock();
      const drivers::RecordResult r = recorder.writeFrame(writing);
      lock.lock();
      writing_now = false;
      if (r.ok()) {
        ++stats.written;
      } else {
        stats.failed = true;
        stats.error = r.message;
      }
      done.notify_all();
      if (stats.failed) return;
    }
  }

  std::filesystem::path dir;
  drivers::Recorder recorder;
  mutable std::mutex mutex;
  std::condition_variable wake, done;
  drivers::RgbdFrame slot, writing;  // buffers reused from frame to frame
  bool full = false;         // the slot holds a frame the writer has not taken yet
  bool writing_now = false;  // the writer is writing `writing`
  bool stopping = false;
  std::size_t max_frames = 0;  // 0: no limit
  std::size_t taken = 0;       // frames put into the slot
  FrameRecorderStats stats;
  std::thread writer;
};

FrameRecorder::FrameRecorder(const std::filesystem::path& dir,
                             const drivers::RecorderParams& params, std::size_t max_frames)
    : impl_(std::make_unique<Impl>(dir, params, max_frames)) {
  impl_->writer = std::thread([this] { impl_->run(); });
}

FrameRecorder::~FrameRecorder() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  impl_->writer.join();
}

void FrameRecorder::offer(const drivers::RgbdFrame& frame) {
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    if (m.stats.failed || m.stats.limit_reached) return;
    if (m.full) {  // the writer has not taken the frame before yet
      ++m.stats.dropped;
      return;
    }
    if (m.max_frames > 0 && ++m.taken >= m.max_frames) m.stats.limit_reached = true;
  }
  // The writer touches the slot only while `full` is set (to swap it): copy outside the lock
  // (into the slot's own buffers, which copy assignment reuses).
  m.slot = frame;
  {
    std::lock_guard lock(m.mutex);
    m.full = true;
  }
  m.wake.notify_all();
}

void FrameRecorder::flush() {
  Impl& m = *impl_;
  std::unique_lock lock(m.mutex);
  m.done.wait(lock, [&] { return (!m.full && !m.writing_now) || m.stats.failed; });
}

FrameRecorderStats FrameRecorder::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

const std::filesystem::path& FrameRecorder::directory() const { return impl_->dir; }

}  // namespace laserbt::daemon
