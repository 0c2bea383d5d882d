// `laserbt eval-detector --dataset DIR... [--detector NAME]... [--per-frame CSV] [--per-clip CSV]
// [--gate G] [--steady-s S] [--steady-px P] [--json]`:
// detection metrics on one or several labelled image folders (DESIGN.md: images, optional depth/,
// labels.csv "image,x,y,visible"), pooled over the folders in the given order, for one or several
// detectors side by side on the same frames. Several folders let a held-out set with spots and a
// large set without spots be judged as one (false-positive rates need thousands of empty frames).
// The per-frame file starts each row with the folder as given, then the image.
// Every image is judged on its own (no tracking); the detector's best candidate counts when its
// confidence reaches the gate (the daemon's, 0.55 as the reference, or --gate) and it is correct
// within 8 px. The JSON
// also gives recall and false-positive rate at other gates ("operating_points"); a gate below a
// detector's own minimum confidence gives the figures of that minimum.
// A folder with clips.csv (`laserbt render --set dwell_clips`) is also judged clip by clip
// through the temporal gate, depth and the dwell trackers (apps/eval_clips.h): the JSON of each
// detector then has "clips".
// A recording (drivers/recording.h: recording.json, frames/) taken with the laser off
// (--laser-off) is judged the same way without labels: every frame is "no spot", and the
// recording is cut into clips of --clip-s seconds in its own frame times, each a clip with the
// laser off. What the camera of a real room gives a detector and the spot path there: false
// frames and false selections.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/csv_file.h"
#include "apps/daemon/config.h"
#include "apps/daemon/perception_processor.h"
#include "apps/eval_clips.h"
#include "core/clock.h"
#include "drivers/recording.h"
#include "perception/aruco_calibration.h"
#include "perception/dwell_tracker.h"
#include "perception/exposure_check.h"
#include "perception/spot_detector.h"
#include "perception/spot_pipeline.h"

namespace laserbt::apps {

namespace {

// Gates at which recall and false-positive rate are also given ("operating_points"): what a
// stricter or looser gate in the daemon's config would trade.
constexpr double kOperatingGates[] = {0.3, 0.4, 0.5, 0.55, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98};

// Per image: (surface, placement) condition names.
using Conditions = std::map<std::string, std::pair<std::string, std::string>>;

// Optional conditions.csv of rendered sets (image, surface, ..., placement, ...): per-image
// condition names used to break recall and false positives down. Empty when absent or unusable.
Conditions readConditions(const std::filesystem::path& path) {
  Conditions out;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return out;
  const std::vector<std::string> header = csvFields(line);
  const auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int surface = col("surface"), placement = col("placement");
  if (surface >= static_cast<int>(header.size()) || placement >= static_cast<int>(header.size())) {
    return out;
  }
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = csvFields(line);
    if (cells.size() != header.size()) continue;
    out[cells[0]] = {cells[surface], cells[placement]};
  }
  return out;
}

// One labelled folder, read in full before any detector runs.
struct Dataset {
  std::string dir;  // as given on the command line
  std::vector<ImageLabel> labels;
  Conditions conditions;
  std::vector<ClipRow> clips;         // from clips.csv, when the folder has one
  std::vector<int> clip_first_label;  // index in labels of each clip's first image
  std::optional<drivers::Recording> recording;  // a recording: labels[i] is its frame i
};

// The exposure of the recorded frames (their bright levels, perception::readExposure): median,
// 5th and 95th percentiles, and how many reach the clip level. Nothing without frames.
std::optional<nlohmann::json> recordingExposure(std::vector<int> levels) {
  if (levels.empty()) return std::nullopt;
  std::sort(levels.begin(), levels.end());
  const auto at = [&](double q) {
    return levels[static_cast<std::size_t>(
        std::lround(q * static_cast<double>(levels.size() - 1)))];
  };
  const auto over = std::count_if(levels.begin(), levels.end(), [](int level) {
    return level >= perception::ExposureReading::kClipLevel;
  });
  return nlohmann::json{{"frames", levels.size()},
                        {"bright_level_median", at(0.5)},
                        {"bright_level_p5", at(0.05)},
                        {"bright_level_p95", at(0.95)},
                        {"overexposed_frames", over}};
}

// How recordings are read (--laser-off, --clip-s).
struct RecordingOptions {
  bool laser_off = false;  // the laser was off throughout every recording given
  double clip_s = 10.0;    // length of the clips a recording is cut into [s]
  std::string calibration;  // `laserbt calibrate`'s file: the camera pose (empty: identity)
};

// A recording taken with the laser off: every frame labelled "no spot", cut into clips of
// `clip_s` seconds (in the frames' own stamps) with the laser off, the camera at
// `X_BaseCamera` (the dwell radius is a distance, the same in any frame; the split-beam rule's
// "up" is the base frame's). False with a message naming the file when a frame has no colour
// image or is stamped before the one before it.
bool recordingClips(Dataset& d, double clip_s, const Eigen::Isometry3d& X_BaseCamera,
                    std::string& error) {
  const drivers::Recording& r = *d.recording;
  if (r.frameCount() == 0) {
    error = d.dir + ": error: the recording holds no frames";
    return false;
  }
  const Timestamp first = r.frame(0).stamp;
  std::vector<double> t;
  for (std::size_t i = 0; i < r.frameCount(); ++i) {
    const drivers::FrameMetadata& m = r.frame(i);
    if (m.color_file.empty()) {
      error = m.metadata_file.string() + ": error: the frame has no colour image";
      return false;
    }
    t.push_back(toSeconds(m.stamp - first));
    if (i > 0 && t[i] < t[i - 1]) {
      error = m.metadata_file.string() +
              ": error: the frame is stamped before the frame before it";
      return false;
    }
    ImageLabel l;
    l.image = m.color_file.lexically_relative(r.directory()).generic_string();
    d.labels.push_back(l);
  }
  for (std::size_t start = 0; start < t.size();) {
    std::size_t end = start + 1;
    while (end < t.size() && t[end] - t[start] < clip_s) ++end;
    ClipRow c;
    c.clip = static_cast<int>(d.clips.size()) + 1;
    c.first_image = d.labels[start].image;
    c.frames = static_cast<int>(end - start);
    const double span = t[end - 1] - t[start];
    c.fps = c.frames > 1 && span > 0.0 ? (c.frames - 1) / span : 30.0;
    c.spot = false;
    c.X_BaseCamera = X_BaseCamera;
    c.intrinsics = r.frame(start).intrinsics;
    for (std::size_t i = start; i < end; ++i) c.stamps_s.push_back(t[i] - t[start]);
    d.clips.push_back(c);
    d.clip_first_label.push_back(static_cast<int>(start));
    start = end;
  }
  return true;
}

// Reads clips.csv when present and ties each clip to its run of labels; false with a message
// naming the file when a clip does not match the images.
bool readDatasetClips(Dataset& d, std::string& error) {
  const std::filesystem::path path = std::filesystem::path(d.dir) / "clips.csv";
  if (!std::filesystem::exists(path)) return true;
  if (!readClips(path, d.clips, error)) return false;
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < d.labels.size(); ++i) index[d.labels[i].image] = static_cast<int>(i);
  int next_free = 0;
  for (const ClipRow& c : d.clips) {
    const auto it = index.find(c.first_image);
    if (it == index.end() || it->second < next_free ||
        it->second + c.frames > static_cast<int>(d.labels.size())) {
      error = path.string() + ": error: clip " + std::to_string(c.clip) + " (" + c.first_image +
              ", " + std::to_string(c.frames) +
              " frames) is not a run of images of labels.csv after the previous clip";
      return false;
    }
    d.clip_first_label.push_back(it->second);
    next_free = it->second + c.frames;
  }
  return true;
}

struct Tally {
  int with_spot = 0, correct = 0, without_spot = 0, false_positives = 0;
};

nlohmann::json toJson(const std::map<std::string, Tally>& tallies) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, t] : tallies) {
    nlohmann::json j;
    j["frames_with_spot"] = t.with_spot;
    j["recall"] = t.with_spot > 0 ? static_cast<double>(t.correct) / t.with_spot : 0.0;
    j["frames_without_spot"] = t.without_spot;
    j["false_positives"] = t.false_positives;
    out[name] = j;
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

// One detector's counts over all folders.
struct DetectorRun {
  std::unique_ptr<perception::SpotDetector> detector;
  int with_spot = 0, without_spot = 0, correct = 0, reported = 0, false_positives = 0;
  std::vector<double> errors;
  // Per frame: the best candidate's confidence (0 without one), whether the frame has a spot and
  // whether the best candidate is within kCorrectPx of it: enough for any gate.
  struct BestGuess {
    double confidence = 0.0;
    bool visible = false, at_spot = false;
  };
  std::vector<BestGuess> best;
  Duration detect_time{0};
  std::map<std::string, Tally> by_surface, by_placement;
  ClipTally clips;
  std::optional<ClipJudge> clip;  // the clip under way
  // Recordings: where the false positives were, by cell of kPlaceCellPx (a fixed camera sees
  // the same lamp or LED in the same place): frames and the sums of their pixels; of the
  // detector's best candidate, and of the spot path's false frames.
  struct Place {
    int frames = 0;
    double sum_x = 0.0, sum_y = 0.0;
  };
  using Places = std::map<std::pair<int, int>, Place>;
  Places false_places, path_false_places;
};

// Cell side [px] by which a recording's false positives are grouped into places.
constexpr double kPlaceCellPx = 16.0;

void addPlace(DetectorRun::Places& places, const Eigen::Vector2d& px) {
  DetectorRun::Place& place = places[{static_cast<int>(std::floor(px.x() / kPlaceCellPx)),
                                      static_cast<int>(std::floor(px.y() / kPlaceCellPx))}];
  ++place.frames;
  place.sum_x += px.x();
  place.sum_y += px.y();
}

// Places listed per detector, most frames first.
constexpr std::size_t kPlacesListed = 5;

// The places of a recording's false positives, most frames first: [{"x", "y", "frames"}].
nlohmann::json placesJson(const DetectorRun::Places& all) {
  std::vector<const DetectorRun::Place*> places;
  for (const auto& [cell, place] : all) places.push_back(&place);
  std::stable_sort(places.begin(), places.end(),
                   [](const auto* a, const auto* b) { return a->frames > b->frames; });
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < places.size() && i < kPlacesListed; ++i) {
    const DetectorRun::Place& p = *places[i];
    out.push_back({{"x", p.sum_x / p.frames}, {"y", p.sum_y / p.frames}, {"frames", p.frames}});
  }
  return out;
}

// What became of one frame for one detector, for the per-frame file.
const char* outcome(bool visible, bool report, bool correct) {
  if (visible) return !report ? "miss" : correct ? "hit" : "wrong_place";
  return report ? "false_positive" : "rejected";
}

// One row of the per-frame file; `error_px` < 0 when no position error applies.
void writeRow(std::ostream& out, const std::string& dataset, const ImageLabel& l,
              const std::string& detector, const std::vector<perception::SpotCandidate>& candidates,
              bool report, double error_px, bool correct) {
  out << csvQuoted(dataset) << ',' << csvQuoted(l.image) << ',' << csvQuoted(detector) << ','
      << (l.visible ? 1 : 0) << ',';
  if (l.visible)
    out << l.x << ',' << l.y;
  else
    out << ',';
  out << ',' << candidates.size() << ',' << (report ? 1 : 0) << ',';
  if (!candidates.empty()) {
    out << candidates.front().pixel.x() << ',' << candidates.front().pixel.y() << ','
        << candidates.front().confidence;
  } else {
    out << ",,";
  }
  out << ',';
  if (error_px >= 0.0) out << error_px;
  out << ',' << outcome(l.visible, report, correct) << ',';
  // Every candidate, best first: "x y confidence" separated by ';'.
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    out << (i ? ";" : "") << candidates[i].pixel.x() << ' ' << candidates[i].pixel.y() << ' '
        << candidates[i].confidence;
  }
  out << '\n';
}

// One folder: its name, as before; several: the list of names, in the given order.
nlohmann::json datasetJson(const std::vector<Dataset>& datasets) {
  if (datasets.size() == 1) return datasets.front().dir;
  nlohmann::json out = nlohmann::json::array();
  for (const Dataset& d : datasets) out.push_back(d.dir);
  return out;
}

// Recall and false-positive rate at each of kOperatingGates (the best candidate reported when
// its confidence reaches the gate).
nlohmann::json operatingPoints(const DetectorRun& run) {
  nlohmann::json out = nlohmann::json::array();
  for (const double gate : kOperatingGates) {
    int hits = 0, false_positives = 0;
    for (const DetectorRun::BestGuess& b : run.best) {
      if (b.confidence < gate) continue;
      hits += b.visible && b.at_spot ? 1 : 0;
      false_positives += b.visible ? 0 : 1;
    }
    nlohmann::json p;
    p["gate"] = gate;
    p["recall"] = run.with_spot > 0 ? static_cast<double>(hits) / run.with_spot : 0.0;
    p["false_positive_rate"] =
        run.without_spot > 0 ? static_cast<double>(false_positives) / run.without_spot : 0.0;
    out.push_back(p);
  }
  return out;
}

nlohmann::json summary(const nlohmann::json& dataset, const DetectorRun& run,
                       bool with_conditions, bool any_recording) {
  const int frames = run.with_spot + run.without_spot;
  nlohmann::json out;
  out["dataset"] = dataset;
  out["detector"] = run.detector->name();
  out["frames"] = frames;
  out["frames_with_spot"] = run.with_spot;
  out["recall"] = run.with_spot > 0 ? static_cast<double>(run.correct) / run.with_spot : 0.0;
  out["precision"] = run.reported > 0 ? static_cast<double>(run.correct) / run.reported : 0.0;
  out["false_positive_rate"] =
      run.without_spot > 0 ? static_cast<double>(run.false_positives) / run.without_spot : 0.0;
  out["false_positives"] = run.false_positives;
  out["misses"] = run.with_spot - run.correct;
  out["median_px_error"] = percentile(run.errors, 0.5);
  out["p95_px_error"] = percentile(run.errors, 0.95);
  out["ms_per_frame"] = frames > 0 ? toSeconds(run.detect_time) * 1000.0 / frames : 0.0;
  out["operating_points"] = operatingPoints(run);
  if (run.clips.clips() > 0) out["clips"] = run.clips.json();
  if (any_recording) {
    out["false_positive_places"] = placesJson(run.false_places);
    out["spot_path_false_places"] = placesJson(run.path_false_places);
  }
  if (with_conditions) {
    // Rendered sets carry their conditions: where the misses and false positives are.
    out["by_surface"] = toJson(run.by_surface);
    out["by_placement"] = toJson(run.by_placement);
  }
  return out;
}

int evalDetector(const std::vector<std::string>& dirs,
                 const std::vector<std::string>& detector_names, const std::string& per_frame_path,
                 const std::string& per_clip_path, bool json,
                 const perception::SpotPipelineParams& spot_path, const ClipDwellParams& dwell,
                 const RecordingOptions& recordings) {
  std::vector<DetectorRun> runs;
  for (const std::string& name : detector_names) {
    DetectorRun run;
    try {
      run.detector = perception::makeSpotDetector(name);
    } catch (const std::invalid_argument& e) {
      std::cerr << "laserbt eval-detector: error: " << e.what() << "\n";
      return 2;
    }
    runs.push_back(std::move(run));
  }
  // Every labels.csv up front: a broken last folder must not cost a run over the first ones.
  std::vector<Dataset> datasets;
  bool with_conditions = false;
  bool any_recording = false;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  if (!recordings.calibration.empty()) {
    try {
      X_BaseCamera = perception::loadCalibration(recordings.calibration).X_BaseCamera;
    } catch (const std::exception& e) {
      std::cerr << "laserbt eval-detector: error: " << e.what() << "\n";
      return 2;
    }
  }
  for (const std::string& dir : dirs) {
    Dataset d;
    d.dir = dir;
    std::string error;
    if (std::filesystem::exists(std::filesystem::path(dir) / "recording.json")) {
      any_recording = true;
      if (!recordings.laser_off) {
        std::cerr << "laserbt eval-detector: error: " << dir
                  << " is a recording, which has no labels: give --laser-off if the laser was "
                     "off throughout it (every frame is then judged as one without a spot)\n";
        return 2;
      }
      try {
        d.recording = drivers::Recording::open(dir);
      } catch (const std::runtime_error& e) {
        std::cerr << "laserbt eval-detector: error: " << e.what() << "\n";
        return 2;
      }
      if (!recordingClips(d, recordings.clip_s, X_BaseCamera, error)) {
        std::cerr << error << "\n";
        return 2;
      }
      datasets.push_back(std::move(d));
      continue;
    }
    if (!readLabels(std::filesystem::path(dir) / "labels.csv", d.labels, error)) {
      std::cerr << error << "\n";
      return 2;
    }
    d.conditions = readConditions(std::filesystem::path(dir) / "conditions.csv");
    if (!readDatasetClips(d, error)) {
      std::cerr << error << "\n";
      return 2;
    }
    with_conditions = with_conditions || !d.conditions.empty();
    datasets.push_back(std::move(d));
  }
  if ((recordings.laser_off || !recordings.calibration.empty()) && !any_recording) {
    std::cerr << "laserbt eval-detector: error: "
              << (recordings.laser_off ? "--laser-off" : "--calibration")
              << " is for recordings (a folder with recording.json), and no --dataset is one\n";
    return 2;
  }
  // An optional CSV output: nothing when `path` is empty, else the file with its header.
  auto openCsv = [](const std::string& path, const char* header, std::ofstream& out) {
    if (path.empty()) return true;
    out.open(path);
    if (!out) {
      std::cerr << "laserbt eval-detector: error: cannot write " << path << "\n";
      return false;
    }
    out << header << "\n";
    return true;
  };
  std::ofstream per_frame;
  std::ofstream per_clip;
  if (!openCsv(per_frame_path,
               "dataset,image,detector,visible,label_x,label_y,candidates,reported,x,y,"
               "confidence,error_px,outcome,all_candidates",
               per_frame) ||
      !openCsv(per_clip_path, kPerClipHeader, per_clip)) {
    return 2;
  }
  SteadyClock clock;  // benchmark timing in an app: the one allowed use of wall time
  std::vector<perception::SpotCandidate> candidates;
  // One frame buffer for every detector and clip judge: the images are decoded into it once.
  drivers::RgbdFrame rgbd;
  drivers::ColorImage& image = rgbd.color;
  drivers::DepthImage& depth = rgbd.depth;
  // Recordings: how brightly each frame is exposed (perception/exposure_check.h).
  std::vector<int> recorded_levels;
  for (const Dataset& d : datasets) {
    std::size_t next_clip = 0;
    int clip_frame = -1;  // index in the clip under way, -1 outside clips
    for (std::size_t li = 0; li < d.labels.size(); ++li) {
      const ImageLabel& l = d.labels[li];
      if (next_clip < d.clips.size() && d.clip_first_label[next_clip] == static_cast<int>(li)) {
        for (DetectorRun& run : runs) run.clip.emplace(d.clips[next_clip], spot_path, dwell);
        clip_frame = 0;
        ++next_clip;
      }
      if (d.recording) {
        // Colour and depth as recorded.
        const drivers::RecordResult loaded = d.recording->loadFrame(li, rgbd);
        if (!loaded.ok()) {
          std::cerr << "laserbt eval-detector: error: " << loaded.message << "\n";
          return 2;
        }
        recorded_levels.push_back(perception::readExposure(image).bright_level);
      } else {
        const std::string path = (std::filesystem::path(d.dir) / l.image).string();
        const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
        if (bgr.empty()) {
          std::cerr << "laserbt eval-detector: error: cannot read image " << path << "\n";
          return 2;
        }
        image.width = bgr.cols;
        image.height = bgr.rows;
        image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
      }
      if (clip_frame >= 0 && !d.recording) {
        const std::string depth_path = (std::filesystem::path(d.dir) / "depth" / l.image).string();
        const cv::Mat mm = cv::imread(depth_path, cv::IMREAD_ANYDEPTH);
        if (mm.empty() || mm.type() != CV_16UC1 || mm.cols != image.width ||
            mm.rows != image.height) {
          std::cerr << "laserbt eval-detector: error: cannot read 16-bit depth image " << depth_path
                    << " of the size of its colour image (clips need depth)\n";
          return 2;
        }
        depth.width = mm.cols;
        depth.height = mm.rows;
        depth.mm.assign(mm.ptr<std::uint16_t>(), mm.ptr<std::uint16_t>() + mm.total());
      }
      const auto cond = d.conditions.find(l.image);
      const std::optional<Eigen::Vector2d> label_pixel =
          l.visible ? std::optional<Eigen::Vector2d>(Eigen::Vector2d(l.x, l.y)) : std::nullopt;
      for (DetectorRun& run : runs) {
        const Timestamp t0 = clock.now();
        run.detector->detect(image, candidates);
        run.detect_time += clock.now() - t0;
        DetectorRun::BestGuess best;
        best.visible = l.visible;
        double best_error = -1.0;
        if (!candidates.empty()) {
          best.confidence = candidates.front().confidence;
          if (l.visible) {
            best_error =
                std::hypot(candidates.front().pixel.x() - l.x, candidates.front().pixel.y() - l.y);
            best.at_spot = best_error <= kCorrectPx;
          }
        }
        run.best.push_back(best);
        const bool report = best.confidence >= spot_path.gate.min_confidence;  // the daemon's gate
        run.reported += report ? 1 : 0;
        Tally frame;
        const double e = report ? best_error : -1.0;
        if (l.visible) {
          ++run.with_spot;
          frame.with_spot = 1;
          if (report && e <= kCorrectPx) {
            ++run.correct;
            frame.correct = 1;
            run.errors.push_back(e);
          }
        } else {
          ++run.without_spot;
          frame.without_spot = 1;
          if (report) ++run.false_positives;
          frame.false_positives = report ? 1 : 0;
          if (report && d.recording) addPlace(run.false_places, candidates.front().pixel);
        }
        if (cond != d.conditions.end()) {
          for (auto* t :
               {&run.by_surface[cond->second.first], &run.by_placement[cond->second.second]}) {
            t->with_spot += frame.with_spot;
            t->correct += frame.correct;
            t->without_spot += frame.without_spot;
            t->false_positives += frame.false_positives;
          }
        }
        if (per_frame.is_open()) {
          writeRow(per_frame, d.dir, l, run.detector->name(), candidates, report, e,
                   frame.correct == 1);
        }
        if (clip_frame >= 0) run.clip->frame(clip_frame, candidates, rgbd, &label_pixel);
      }
      if (clip_frame >= 0 && ++clip_frame == d.clips[next_clip - 1].frames) {
        for (DetectorRun& run : runs) {
          run.clips.add(d.clips[next_clip - 1], *run.clip);
          if (d.recording) {
            for (const Eigen::Vector2d& px : run.clip->falsePixels()) {
              addPlace(run.path_false_places, px);
            }
          }
          if (per_clip.is_open()) {
            per_clip << perClipRow(d.dir, d.clips[next_clip - 1], run.detector->name(), *run.clip)
                     << "\n";
          }
          run.clip.reset();
        }
        clip_frame = -1;
      }
    }
  }
  if (per_clip.is_open()) {
    per_clip.flush();
    if (!per_clip) {
      std::cerr << "laserbt eval-detector: error: error while writing " << per_clip_path << "\n";
      return 2;
    }
  }
  if (per_frame.is_open()) {
    per_frame.flush();
    if (!per_frame) {
      std::cerr << "laserbt eval-detector: error: error while writing " << per_frame_path << "\n";
      return 2;
    }
  }
  const nlohmann::json dataset = datasetJson(datasets);
  const std::optional<nlohmann::json> exposure = recordingExposure(recorded_levels);
  if (exposure) {
    const nlohmann::json& e = *exposure;
    std::cout << "recordings: exposure: the brightest 2 % of a frame reach level "
              << e["bright_level_median"].get<int>() << " of 255 (median; "
              << e["bright_level_p5"].get<int>() << " to " << e["bright_level_p95"].get<int>()
              << " in 90 % of the frames); " << e["overexposed_frames"].get<int>() << " of "
              << e["frames"].get<int>() << " frames at " << perception::ExposureReading::kClipLevel
              << " or more"
              << (e["overexposed_frames"].get<int>() > 0
                      ? ", where white and pale things clip and a spot on them cannot show: lower "
                        "the camera's exposure"
                      : "")
              << perception::exposureAim() << "\n";
  }
  std::string names;
  for (const Dataset& d : datasets) names += (names.empty() ? "" : " + ") + d.dir;
  nlohmann::json all = nlohmann::json::array();
  for (const DetectorRun& run : runs) {
    nlohmann::json out = summary(dataset, run, with_conditions, any_recording);
    out["gate"] = spot_path.gate.min_confidence;
    if (exposure) out["recording_exposure"] = *exposure;
    std::cout << "eval-detector " << run.detector->name() << " on " << names << ": "
              << out["frames"].get<int>() << " frames (" << run.with_spot << " with a spot)\n"
              << "  at gate " << spot_path.gate.min_confidence << ": recall "
              << out["recall"].get<double>() << ", precision " << out["precision"].get<double>()
              << ", false positive rate " << out["false_positive_rate"].get<double>() << "\n"
              << "  pixel error median " << out["median_px_error"].get<double>() << ", p95 "
              << out["p95_px_error"].get<double>() << "; " << out["ms_per_frame"].get<double>()
              << " ms per frame\n";
    for (const auto& [key, what] :
         {std::pair<const char*, const char*>{"false_positive_places", "false positives"},
          {"spot_path_false_places", "the spot path's false frames"}}) {
      if (!out.contains(key)) continue;
      std::cout << "  recordings: " << what << " by place (" << kPlaceCellPx << " px cells):";
      if (out[key].empty()) std::cout << " none";
      for (const nlohmann::json& p : out[key]) {
        std::cout << " (" << std::lround(p["x"].get<double>()) << ", "
                  << std::lround(p["y"].get<double>()) << ") " << p["frames"].get<int>()
                  << " frames;";
      }
      std::cout << "\n";
    }
    if (out.contains("clips")) {
      const perception::SteadyLightParams& steady = spot_path.steady;
      out["clips"]["steady_s"] = steady.steady_for_s;
      out["clips"]["steady_px"] = steady.steady_px;
      out["clips"]["split_rise_m"] = spot_path.split_rise_m;
      out["clips"]["dwell_dropout_s"] = dwell.max_dropout_s;
      out["clips"]["dwell_retractions"] = dwell.retractions;
      const nlohmann::json& c = out["clips"];
      std::cout << "  clips: lights steady within " << steady.steady_px << " px for "
                << steady.steady_for_s << " s are dropped (0 s: never); of two spots at once, "
                << "one " << spot_path.split_rise_m << " m higher is followed (0 m: never); "
                << "the dwells tolerate dropouts of " << dwell.max_dropout_s << " s"
                << (dwell.retractions ? " and restart on a retraction\n" : "; retractions ignored\n")
                << "  clips: spot reported within " << kCorrectPx << " px in "
                << c["tracked_recall"].get<double>() << " of " << c["spot_frames"].get<int>()
                << " frames with a spot, one where there was none in "
                << c["tracked_false_positive_rate"].get<double>() << " of the others ("
                << c["false_frames"].get<int>() << "); wrong (none there, or farther) in "
                << c["wrong_frames"].get<int>() << " of " << c["frames"].get<int>() << " frames; "
                << c["unrecorded_spot_clips"].get<int>()
                << " clips with a target whose spot no frame records; tracks retracted as "
                << "steady lights: " << c["retractions"].get<int>() << " in clips with a target, "
                << c["laser_off_retractions"].get<int>() << " with the laser off\n";
      for (const char* key : {"dwell_3s", "dwell_1s"}) {
        const nlohmann::json& t = c[key];
        std::cout << "  clips, " << key << ": selected " << t["selected"].get<int>() << " of "
                  << c["spot_clips"].get<int>() << " (median "
                  << t["median_s_after_arrival"].get<double>() << " s after arrival), wrong place "
                  << t["wrong_place"].get<int>() << ", false selections "
                  << t["false_selections"].get<int>() << " in " << c["laser_off_clips"].get<int>()
                  << " clips with the laser off\n";
      }
    }
    all.push_back(out);
  }
  if (runs.size() > 1) {
    // Side by side, one row per detector, on the same frames.
    std::printf("\n%-28s %8s %10s %8s %8s %8s %8s\n", "detector", "recall", "fp_rate", "med_px",
                "p95_px", "ms", "misses");
    for (const nlohmann::json& out : all) {
      std::printf("%-28s %8.4f %10.4f %8.2f %8.2f %8.2f %8d\n",
                  out["detector"].get<std::string>().c_str(), out["recall"].get<double>(),
                  out["false_positive_rate"].get<double>(), out["median_px_error"].get<double>(),
                  out["p95_px_error"].get<double>(), out["ms_per_frame"].get<double>(),
                  out["misses"].get<int>());
    }
    std::fflush(stdout);
  }
  if (json) {
    // One detector: its object, as before. Several: {"detectors": [...]} in the given order.
    if (runs.size() == 1) {
      std::cout << all.front().dump() << "\n";
    } else {
      nlohmann::json j;
      j["dataset"] = dataset;
      j["detectors"] = all;
      std::cout << j.dump() << "\n";
    }
  }
  return 0;
}

}  // namespace

void addEvalDetectorCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand(
      "eval-detector",
      "Detection metrics on labelled image folders and laser-off recordings, pooled");
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto detectors = std::make_shared<std::vector<std::string>>();
  auto per_frame = std::make_shared<std::string>();
  auto per_clip = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  // The daemon's spot path with its default config; the options below change what they name.
  auto path = std::make_shared<perception::SpotPipelineParams>(
      daemon::spotPathParams(daemon::DaemonConfig{}));
  perception::SteadyLightParams* steady = &path->steady;
  cmd->add_option("--dataset", *datasets,
                  "Folder with images and labels.csv, or a recording taken with the laser off "
                  "(see --laser-off); repeat it to pool the metrics over several folders, in the "
                  "given order")
      ->required();
  auto recordings = std::make_shared<RecordingOptions>();
  cmd->add_flag("--laser-off", recordings->laser_off,
                "The recordings among the --dataset folders (drivers/README.md: recording.json, "
                "frames/) were taken with the laser off: every frame is judged as one without a "
                "spot, and the spot path and dwells run on them in clips of --clip-s seconds, "
                "so false frames and false selections of a real room are counted");
  cmd->add_option("--clip-s", recordings->clip_s,
                  "Recordings: the length of the clips a recording is cut into [s]; each clip "
                  "starts the spot path afresh and counts at most one false selection per dwell")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--calibration", recordings->calibration,
                  "Recordings: the camera's calibration file (laserbt calibrate, as the daemon's "
                  "<calibration>), so that the spot path knows which way is up for its "
                  "split-beam rule (default: the camera frame as the base frame)");
  cmd->add_option("--detector", *detectors,
                  "Detector name (classical, learned, combined, hsv_baseline, yolov5:PATH; "
                  "learned and combined take ',verifier=none' for the first network alone, "
                  "',look_radius=0' to drop the first network's look around the refined pixel "
                  "and ',forward=opencv' to run their networks with OpenCV DNN; "
                  "learned+motion and combined+motion also use the image sequence, which only "
                  "clip folders have); repeat it to compare several on the same frames "
                  "(default: the daemon's default detector, " +
                      daemon::DaemonConfig{}.detector + ")")
      ->take_all();
  cmd->add_option("--per-frame", *per_frame,
                  "Write one CSV row per image and detector: folder (as given), image, "
                  "candidates, best guess, error, outcome (hit, miss, wrong_place, "
                  "false_positive, rejected) and every candidate as 'x y confidence' separated "
                  "by ';'");
  cmd->add_option("--per-clip", *per_clip,
                  "Clip folders: write one CSV row per clip and detector: outcome of the 3 s and "
                  "the 1 s dwell (selected, wrong_place, missed, false_selection, none), seconds "
                  "after arrival, metres from the target, frames reported and without depth, "
                  "labelled spot frames, frames reported right, wrong (no spot there, or farther "
                  "than 8 px) and false (no spot in view)");
  cmd->add_option("--gate", path->gate.min_confidence,
                  "The confidence a detector's best candidate needs to count as reported, as the "
                  "daemon's <perception gate>: for the recall and false-positive rate of the "
                  "summary and, in clip folders, the spot path's temporal gate")
      ->check(CLI::PositiveNumber)
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--steady-s", steady->steady_for_s,
                  "Clip folders: the spot path drops a light whose centre stays within "
                  "--steady-px for this long [s], as the daemon's <perception steady_s>; 0 turns "
                  "that off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--steady-px", steady->steady_px,
                  "Clip folders: how still a steady light is [px] (<perception steady_px>)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--split-rise-m", path->split_rise_m,
                  "Clip folders: of two spots in view at once (a beam split by an outline), the "
                  "spot path follows the one this much higher in the base frame [m], as the "
                  "daemon's <perception split_rise_m>; 0 turns that off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto dwell = std::make_shared<ClipDwellParams>();
  cmd->add_option("--dwell-dropout-s", dwell->max_dropout_s,
                  "Clip folders: the longest run of frames without the spot that the 3 s and 1 s "
                  "dwells tolerate [s], as SpotStable's and SpotInButton's max_dropout")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto no_retractions = std::make_shared<bool>(false);
  cmd->add_flag("--no-retractions", *no_retractions,
                "Clip folders: the dwells ignore retractions (a track found to be a steady "
                "light), as before 24 Dec 2026, to measure what they change");
  cmd->add_flag("--json", *json, "End with one JSON object on the last line");
  cmd->callback([datasets, detectors, per_frame, per_clip, json, path, dwell, no_retractions,
                 recordings, &result] {
    // Without --detector, what the daemon runs when its config names none (DESIGN.md).
    if (detectors->empty()) detectors->push_back(daemon::DaemonConfig{}.detector);
    dwell->retractions = !*no_retractions;
    result.exit_code = evalDetector(*datasets, *detectors, *per_frame, *per_clip, *json, *path,
                                    *dwell, *recordings);
  });
}

}  // namespace laserbt::apps
