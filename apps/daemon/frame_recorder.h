#pragma once
// The daemon's recording of its camera frames (`<record dir="..."/>`, apps/daemon/README.md):
// the frames the daemon used, in the recording format of drivers/recording.h, so that a site
// can replay them or measure a detector on its own room (`laserbt eval-detector --laser-off`).
//
// The camera thread must never wait for a disk: offer() copies the frame into the one slot of
// a writer thread and returns; a frame offered while the slot still holds the frame before
// (the writer busy with an earlier one) is dropped and counted. PNG encoding takes tens of
// milliseconds per 640x480 frame (drivers/README.md), so a recording holds every frame only
// where one core can keep up.
// A failed write (a full disk) ends the recording, never the daemon: the error is kept for the
// log and the status.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "drivers/recording.h"
#include "drivers/types.h"

namespace laserbt::daemon {

struct FrameRecorderStats {
  std::size_t written = 0;  ///< frames in the recording
  std::size_t dropped = 0;  ///< frames offered while the slot was full
  bool limit_reached = false;  ///< max_frames were taken; later frames are not recorded
  bool failed = false;      ///< a write failed; the recording ended there
  std::string error;        ///< the failed write's message (names the file)
};

class FrameRecorder {
 public:
  /// Creates the recording in `dir` (drivers::Recorder: throws std::runtime_error naming the
  /// folder when it cannot be created or already holds a recording) and starts the writer.
  /// At most `max_frames` frames are recorded (0: no limit), so that a recording left on does
  /// not fill the disk.
  FrameRecorder(const std::filesystem::path& dir, const drivers::RecorderParams& params,
                std::size_t max_frames = 0);
  /// Writes the frame under way, then stops the writer.
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  /// Hands a frame to the writer, or drops it when the slot is full, or ignores it when the
  /// recording failed or reached its limit. Never waits for the writer's work. Call it from
  /// one thread.
  void offer(const drivers::RgbdFrame& frame);
  /// Waits until the writer has written (or failed on) every frame it took (tests).
  void flush();
  FrameRecorderStats stats() const;
  const std::filesystem::path& directory() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::daemon
