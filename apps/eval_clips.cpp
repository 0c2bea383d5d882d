#include "apps/eval_clips.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "apps/bench_stats.h"
#include "apps/csv_file.h"
#include "apps/given_candidates.h"
#include "core/clock.h"
#include "perception/dwell_tracker.h"
#include "perception/spot_pipeline.h"

namespace laserbt::apps {

namespace {

constexpr const char* kClipsHeader =
    "clip,first_image,frames,fps,spot,arrive_s,target_x,target_y,target_z,camera_x,camera_y,"
    "camera_z,camera_qw,camera_qx,camera_qy,camera_qz,fx,fy,cx,cy";
constexpr int kClipsColumns = 20;
/// A stable dwell this close to the target selects it: the dwell radius of the paper.
constexpr double kOnTargetM = 0.04;

bool parseNumber(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

}  // namespace

bool readClips(const std::filesystem::path& path, std::vector<ClipRow>& clips, std::string& error) {
  return readCsvFile(
      path, kClipsHeader,
      [&](const std::vector<std::string>& cells) -> std::string {
        if (static_cast<int>(cells.size()) != kClipsColumns) {
          return "expected " + std::to_string(kClipsColumns) + " fields, got " +
                 std::to_string(cells.size());
        }
        double v[kClipsColumns] = {};
        for (int i = 0; i < kClipsColumns; ++i) {
          if (i == 1) continue;
          if (!parseNumber(cells[static_cast<std::size_t>(i)], v[i])) {
            return "field " + std::to_string(i + 1) + " is not a number: '" +
                   cells[static_cast<std::size_t>(i)] + "'";
          }
        }
        ClipRow c;
        c.clip = static_cast<int>(v[0]);
        c.first_image = cells[1];
        c.frames = static_cast<int>(v[2]);
        c.fps = v[3];
        c.spot = v[4] != 0.0;
        c.arrive_s = v[5];
        if (c.first_image.empty()) return "first_image is empty";
        if (c.frames < 1 || c.frames != v[2]) return "frames must be a whole number >= 1";
        if (!(c.fps > 0.0)) return "fps must be > 0";
        if (v[4] != 0.0 && v[4] != 1.0) return "spot must be 0 or 1";
        c.target = Eigen::Vector3d(v[6], v[7], v[8]);
        const Eigen::Quaterniond q(v[12], v[13], v[14], v[15]);
        if (std::abs(q.norm() - 1.0) > 1e-3) return "camera quaternion is not a unit quaternion";
        c.X_BaseCamera = Eigen::Isometry3d::Identity();
        c.X_BaseCamera.linear() = q.normalized().toRotationMatrix();
        c.X_BaseCamera.translation() = Eigen::Vector3d(v[9], v[10], v[11]);
        c.intrinsics.fx = v[16];
        c.intrinsics.fy = v[17];
        c.intrinsics.cx = v[18];
        c.intrinsics.cy = v[19];
        if (!(c.intrinsics.fx > 0.0 && c.intrinsics.fy > 0.0)) return "fx and fy must be > 0";
        clips.push_back(c);
        return "";
      },
      error);
}

struct ClipJudge::Impl {
  Impl(const ClipRow& c, const perception::SpotPipelineParams& path, const ClipDwellParams& d)
      : clip(c),
        retractions(d.retractions),
        pipeline(
            [&] {
              auto d = std::make_unique<GivenCandidates>();
              given = d.get();
              return d;
            }(),
            c.X_BaseCamera, path),
        environment([&] {
          perception::DwellParams p;
          p.max_dropout_s = d.max_dropout_s;
          return p;
        }()),
        button([&] {
          perception::DwellParams p;
          p.dwell_time_s = 1.0;
          p.max_dropout_s = d.max_dropout_s;
          return p;
        }()) {}

  void track(perception::DwellTracker& tracker, DwellOutcome& out,
             const perception::SpotObservation& obs, Timestamp now) {
    if (out.kind != DwellOutcome::Kind::kNone) return;  // the first stable dwell decides
    const perception::DwellState& s = tracker.update(obs, now);
    if (!s.stable) return;
    out.after_arrival_s = toSeconds(now) - clip.arrive_s;
    if (!clip.spot) {
      out.kind = DwellOutcome::Kind::kFalseSelection;
      return;
    }
    out.error_m = (s.point - clip.target).norm();
    out.kind =
        out.error_m <= kOnTargetM ? DwellOutcome::Kind::kSelected : DwellOutcome::Kind::kWrongPlace;
  }

  ClipRow clip;
  bool retractions = true;
  std::uint32_t retractions_seen = 0;  ///< the newest observation's count
  GivenCandidates* given = nullptr;
  perception::SpotPipeline pipeline;
  perception::DwellTracker environment, button;
  DwellOutcome environment_outcome, button_outcome;
  int reported = 0;
  int no_depth = 0;
  int labelled = 0, spot_frames = 0, right = 0, wrong = 0, false_frames = 0;
  std::vector<Eigen::Vector2d> false_pixels;
};

ClipJudge::ClipJudge(const ClipRow& clip, const perception::SpotPipelineParams& path,
                     const ClipDwellParams& dwell)
    : impl_(std::make_unique<Impl>(clip, path, dwell)) {}
ClipJudge::~ClipJudge() = default;
ClipJudge::ClipJudge(ClipJudge&&) noexcept = default;
ClipJudge& ClipJudge::operator=(ClipJudge&&) noexcept = default;

void ClipJudge::frame(int index, const std::vector<perception::SpotCandidate>& candidates,
                      drivers::RgbdFrame& frame, const std::optional<Eigen::Vector2d>* label) {
  Impl& m = *impl_;
  frame.intrinsics = m.clip.intrinsics;
  frame.intrinsics.width = frame.color.width;
  frame.intrinsics.height = frame.color.height;
  frame.stamp = m.clip.stamps_s.empty()
                    ? fromSeconds(index / m.clip.fps)
                    : fromSeconds(m.clip.stamps_s.at(static_cast<std::size_t>(index)));
  frame.sequence = static_cast<std::uint64_t>(index) + 1;
  m.given->given = &candidates;
  m.pipeline.process(frame);
  m.given->given = nullptr;
  // Judged at the frame's own time: the daemon's latency is its own bench.
  const perception::SpotObservation obs = m.pipeline.latest(frame.stamp);
  m.retractions_seen = obs.retractions;
  m.reported += obs.present ? 1 : 0;
  m.no_depth += obs.status == perception::SpotStatus::kNoDepth ? 1 : 0;
  if (label != nullptr) {
    const bool right =
        obs.present && label->has_value() && (obs.pixel - **label).norm() <= kCorrectPx;
    ++m.labelled;
    m.spot_frames += label->has_value() ? 1 : 0;
    m.right += right ? 1 : 0;
    m.wrong += obs.present && !right ? 1 : 0;
    m.false_frames += obs.present && !label->has_value() ? 1 : 0;
    if (obs.present && !label->has_value()) m.false_pixels.push_back(obs.pixel);
  }
  perception::SpotObservation dwelt = obs;
  if (!m.retractions) dwelt.retractions = 0;
  m.track(m.environment, m.environment_outcome, dwelt, frame.stamp);
  m.track(m.button, m.button_outcome, dwelt, frame.stamp);
}

DwellOutcome ClipJudge::environment() const { return impl_->environment_outcome; }
DwellOutcome ClipJudge::button() const { return impl_->button_outcome; }

int ClipJudge::reportedFrames() const { return impl_->reported; }
int ClipJudge::noDepthFrames() const { return impl_->no_depth; }
int ClipJudge::labelledFrames() const { return impl_->labelled; }
int ClipJudge::spotFrames() const { return impl_->spot_frames; }
int ClipJudge::rightFrames() const { return impl_->right; }
int ClipJudge::wrongFrames() const { return impl_->wrong; }
const std::vector<Eigen::Vector2d>& ClipJudge::falsePixels() const { return impl_->false_pixels; }
int ClipJudge::falseFrames() const { return impl_->false_frames; }
int ClipJudge::retractions() const { return static_cast<int>(impl_->retractions_seen); }

const char* const kPerClipHeader =
    "dataset,clip,detector,spot,arrive_s,frames,reported,no_depth,outcome_3s,after_arrival_3s,"
    "error_m_3s,outcome_1s,after_arrival_1s,error_m_1s,spot_frames,right_frames,wrong_frames,"
    "false_frames,retractions";

namespace {
const char* outcomeName(DwellOutcome::Kind kind, bool spot) {
  switch (kind) {
    case DwellOutcome::Kind::kNone:
      return spot ? "missed" : "none";
    case DwellOutcome::Kind::kSelected:
      return "selected";
    case DwellOutcome::Kind::kWrongPlace:
      return "wrong_place";
    case DwellOutcome::Kind::kFalseSelection:
      return "false_selection";
  }
  return "?";
}
}  // namespace

std::string perClipRow(const std::string& dataset, const ClipRow& clip, const std::string& detector,
                       const ClipJudge& judge) {
  std::ostringstream row;
  row << csvQuoted(dataset) << ',' << clip.clip << ',' << csvQuoted(detector) << ','
      << (clip.spot ? 1 : 0) << ',' << clip.arrive_s << ',' << clip.frames << ','
      << judge.reportedFrames() << ',' << judge.noDepthFrames();
  for (const DwellOutcome& o : {judge.environment(), judge.button()}) {
    row << ',' << outcomeName(o.kind, clip.spot) << ',';
    if (o.kind != DwellOutcome::Kind::kNone) row << o.after_arrival_s;
    row << ',';
    if (o.kind == DwellOutcome::Kind::kSelected || o.kind == DwellOutcome::Kind::kWrongPlace) {
      row << o.error_m;
    }
  }
  row << ',' << judge.spotFrames() << ',' << judge.rightFrames() << ',' << judge.wrongFrames()
      << ',' << judge.falseFrames() << ',' << judge.retractions();
  return row.str();
}

void ClipTally::PerTracker::add(const DwellOutcome& o) {
  switch (o.kind) {
    case DwellOutcome::Kind::kNone:
      break;
    case DwellOutcome::Kind::kSelected:
      ++selected;
      after_arrival_s.push_back(o.after_arrival_s);
      return;
    case DwellOutcome::Kind::kWrongPlace:
      ++wrong_place;
      return;
    case DwellOutcome::Kind::kFalseSelection:
      ++false_selections;
      return;
  }
}

nlohmann::json ClipTally::PerTracker::json(int spot_clips) const {
  nlohmann::json j;
  j["selected"] = selected;
  j["wrong_place"] = wrong_place;
  j["missed"] = spot_clips - selected - wrong_place;
  j["selection_rate"] = spot_clips > 0 ? static_cast<double>(selected) / spot_clips : 0.0;
  j["false_selections"] = false_selections;
  j["median_s_after_arrival"] = percentile(after_arrival_s, 0.5);
  j["max_s_after_arrival"] =
      after_arrival_s.empty() ? 0.0
                              : *std::max_element(after_arrival_s.begin(), after_arrival_s.end());
  return j;
}

void ClipTally::add(const ClipRow& clip, const ClipJudge& judge) {
  ++clips_;
  spot_clips_ += clip.spot ? 1 : 0;
  reported_frames_ += judge.reportedFrames();
  frames_ += clip.frames;
  spot_frames_ += judge.spotFrames();
  // A target the camera never records (labelled, not one visible frame): no detector can
  // select it, which the selection rate alone does not say.
  unrecorded_spot_clips_ += clip.spot && judge.labelledFrames() > 0 && judge.spotFrames() == 0;
  right_frames_ += judge.rightFrames();
  wrong_frames_ += judge.wrongFrames();
  false_frames_ += judge.falseFrames();
  (clip.spot ? retractions_ : laser_off_retractions_) += judge.retractions();
  labelled_frames_ += judge.labelledFrames();
  environment_.add(judge.environment());
  button_.add(judge.button());
}

nlohmann::json ClipTally::json() const {
  nlohmann::json j;
  j["clips"] = clips_;
  j["spot_clips"] = spot_clips_;
  j["laser_off_clips"] = clips_ - spot_clips_;
  j["frames"] = frames_;
  j["frames_reported"] = reported_frames_;
  j["unrecorded_spot_clips"] = unrecorded_spot_clips_;
  j["spot_frames"] = spot_frames_;
  j["tracked_recall"] = spot_frames_ > 0 ? static_cast<double>(right_frames_) / spot_frames_ : 0.0;
  const int without_spot = labelled_frames_ - spot_frames_;
  j["false_frames"] = false_frames_;
  j["tracked_false_positive_rate"] =
      without_spot > 0 ? static_cast<double>(false_frames_) / without_spot : 0.0;
  j["wrong_frames"] = wrong_frames_;
  j["wrong_frame_rate"] =
      labelled_frames_ > 0 ? static_cast<double>(wrong_frames_) / labelled_frames_ : 0.0;
  j["retractions"] = retractions_;
  j["laser_off_retractions"] = laser_off_retractions_;
  j["dwell_3s"] = environment_.json(spot_clips_);
  j["dwell_1s"] = button_.json(spot_clips_);
  return j;
}

}  // namespace laserbt::apps
