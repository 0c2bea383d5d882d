#pragma once
// Record and replay of camera frames and robot state (format in drivers/README.md):
//
//   DIR/recording.json          {"format": "laserbt-recording", "version": 1}
//   DIR/frames/NNNNNN.json      metadata of frame NNNNNN (stamp, sequence, intrinsics, files)
//   DIR/frames/NNNNNN.color.png 8-bit BGR colour
//   DIR/frames/NNNNNN.depth.png 16-bit depth [mm], 0 = no depth
//   DIR/joint_states.jsonl      one JointState per line
//   DIR/gripper_states.jsonl    one GripperState per line
//
// Opening a recording is a setup step: a missing or corrupt file throws std::runtime_error
// naming the file. Writing, and decoding images during replay, are normal operation: they
// return a status with a message naming the file.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/camera.h"
#include "drivers/types.h"

namespace laserbt::drivers {

/// Version of the on-disk format written by Recorder and read by Recording.
inline constexpr int kRecordingFormatVersion = 1;

struct RecorderParams {
  int png_compression = 1;  ///< zlib level 0..9; 1 is fast with larger files
};

enum class RecordStatus {
  kOk,
  kInvalidData,  ///< buffer size does not match width/height, or the frame has no image at all
  kIoError,      ///< the file could not be written or read
  kCorrupt,      ///< a file exists but does not decode to what the metadata says
};

struct RecordResult {
  RecordStatus status = RecordStatus::kOk;
  std::string message;  ///< empty when kOk; names the file otherwise
  bool ok() const { return status == RecordStatus::kOk; }
};

/// Writes a recording. Thread-safe: frames and states may come from different threads. Each
/// frame's metadata is written after its images, so a crash never leaves a frame that opens
/// but lacks images. writeFrame() encodes PNG synchronously, tens of milliseconds per 640x480
/// frame (drivers/README.md): call it from a recording thread, not from the camera thread.
class Recorder {
 public:
  /// Creates `dir` (and its parents). Throws std::runtime_error naming the directory when it
  /// cannot be created or already holds a recording (recording.json).
  explicit Recorder(const std::filesystem::path& dir, const RecorderParams& params = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Writes colour (if any) and depth (if any) of `frame` plus its metadata.
  RecordResult writeFrame(const RgbdFrame& frame);
  RecordResult writeJointState(const JointState& state);
  RecordResult writeGripperState(const GripperState& state);
  std::size_t frameCount() const;  ///< frames written successfully so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What the metadata file of one frame says.
struct FrameMetadata {
  std::size_t index = 0;        ///< position in the recording, 0-based
  Timestamp stamp{0};           ///< acquisition stamp as recorded
  std::uint64_t sequence = 0;   ///< camera sequence number as recorded
  CameraIntrinsics intrinsics;  ///< as recorded [px]
  std::filesystem::path metadata_file;
  std::filesystem::path color_file;       ///< empty when the frame had no colour image
  std::filesystem::path depth_file;       ///< empty when the frame had no depth image
  int color_width = 0, color_height = 0;  ///< [px]
  int depth_width = 0, depth_height = 0;  ///< [px]
};

/// A recording opened for reading.
class Recording {
 public:
  /// Reads recording.json and every frame's metadata. Throws std::runtime_error naming the
  /// file when one is missing or corrupt, when an image file a metadata file names is
  /// missing, or when frame numbers have a gap.
  static Recording open(const std::filesystem::path& dir);

  const std::filesystem::path& directory() const { return dir_; }
  std::size_t frameCount() const { return frames_.size(); }
  /// Metadata of frame `i` < frameCount() (throws std::out_of_range otherwise).
  const FrameMetadata& frame(std::size_t i) const { return frames_.at(i); }

  /// Decodes frame `i` into `out` (reusing its buffers). kCorrupt / kIoError name the file.
  RecordResult loadFrame(std::size_t i, RgbdFrame& out) const;
  /// Decodes every frame; throws std::runtime_error with the first failure's message.
  void verify() const;

  /// The recorded robot state, in file order. Throw std::runtime_error "FILE:LINE: ..." for a
  /// malformed line, or naming the file when it is missing.
  std::vector<JointState> readJointStates() const;
  std::vector<GripperState> readGripperStates() const;

 private:
  std::filesystem::path dir_;
  std::vector<FrameMetadata> frames_;
};

enum class ReplayPace {
  /// Frame i is due (stamp_i - stamp_0) after the camera was created, on its Clock; grab()
  /// returns the newest due frame, skipping older ones as a live camera would. Stamps are
  /// shifted onto the Clock: stamp = creation time + (stamp_i - stamp_0).
  kRecorded,
  /// Every grab() returns the next frame at once, whatever the Clock says; stamps as recorded.
  kAsFastAsPossible,
};

struct ReplayParams {
  ReplayPace pace = ReplayPace::kRecorded;
  /// kRecorded only: when true, grab() sleeps the calling thread in steps of poll_period until
  /// a frame is due or `timeout` has passed on the Clock. Use only with a clock that moves on
  /// its own (SteadyClock, or a simulator advancing it from another thread); with false,
  /// grab() returns at once.
  bool wait = false;
  Duration poll_period = std::chrono::milliseconds(1);  ///< real time between polls, > 0
};

/// A Camera playing a recording back. Sequence numbers are those recorded. After the last
/// frame grab() returns std::nullopt forever (the camera is "frozen").
class ReplayCamera final : public Camera {
 public:
  /// Opens the recording as Recording::open() (same exceptions); also throws
  /// std::runtime_error when it holds no frames and std::invalid_argument for a bad
  /// poll_period.
  ReplayCamera(const std::filesystem::path& dir, const Clock& clock,
               const ReplayParams& params = {});
  ReplayCamera(Recording recording, const Clock& clock, const ReplayParams& params = {});

  std::optional<RgbdFrame> grab(Duration timeout) override;
  CameraInfo info() const override { return info_; }

  /// True once every frame has been handed out or skipped.
  bool finished() const { return next_ >= recording_.frameCount(); }
  /// Why the last grab() returned std::nullopt although a frame was due (a corrupt image,
  /// named in the message); empty otherwise.
  const std::string& lastError() const { return last_error_; }

 private:
  std::optional<std::size_t> dueFrame(Timestamp now) const;

  Recording recording_;
  const Clock& clock_;
  ReplayParams params_;
  CameraInfo info_;
  Timestamp start_{0};
  std::size_t next_ = 0;
  std::string last_error_;
};

}  // namespace laserbt::drivers
