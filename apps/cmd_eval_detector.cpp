// `laserbt eval-detector --dataset DIR [--detector NAME] [--json]`: detection metrics on a
// labelled image folder (DESIGN.md: images, optional depth/, labels.csv "image,x,y,visible").
// Every image is judged on its own (no tracking); the detector's best candidate counts when its
// confidence reaches the gate (0.55, as the reference) and it is correct within 8 px.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "core/clock.h"
#include "perception/spot_detector.h"

namespace laserbt::apps {

namespace {

constexpr double kCorrectPx = 8.0;
constexpr double kGate = 0.55;

struct Label {
  std::string image;
  bool visible = false;
  double x = 0.0, y = 0.0;
};

// Reads labels.csv; on a malformed line returns false with "FILE:LINE: error: ..." in `error`.
bool readLabels(const std::filesystem::path& path, std::vector<Label>& labels, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path.string() + ": error: cannot open";
    return false;
  }
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "image,x,y,visible") {
        error = path.string() + ":1: error: header must be 'image,x,y,visible'";
        return false;
      }
      continue;
    }
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string image, xs, ys, vs;
    std::getline(ss, image, ',');
    std::getline(ss, xs, ',');
    std::getline(ss, ys, ',');
    std::getline(ss, vs, ',');
    Label l;
    l.image = image;
    if (vs != "0" && vs != "1") {
      error = path.string() + ":" + std::to_string(n) + ": error: visible must be 0 or 1, got '" +
              vs + "'";
      return false;
    }
    l.visible = vs == "1";
    if (l.visible) {
      try {
        l.x = std::stod(xs);
        l.y = std::stod(ys);
      } catch (const std::exception&) {
        error = path.string() + ":" + std::to_string(n) + ": error: bad spot position '" + xs +
                "," + ys + "'";
        return false;
      }
    }
    labels.push_back(l);
  }
  return true;
}

// Optional conditions.csv of rendered sets (image, surface, ..., placement, ...): per-image
// condition names used to break recall and false positives down. Empty when absent or unusable.
std::map<std::string, std::pair<std::string, std::string>> readConditions(
    const std::filesystem::path& path) {
  std::map<std::string, std::pair<std::string, std::string>> out;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return out;
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string h; std::getline(ss, h, ',');) header.push_back(h);
  }
  const auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int surface = col("surface"), placement = col("placement");
  if (surface >= static_cast<int>(header.size()) || placement >= static_cast<int>(header.size())) {
    return out;
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() != header.size()) continue;
    out[cells[0]] = {cells[surface], cells[placement]};
  }
  return out;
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

int evalDetector(const std::string& dataset, const std::string& detector_name, bool json) {
  std::unique_ptr<perception::SpotDetector> detector;
  try {
    detector = perception::makeSpotDetector(detector_name);
  } catch (const std::invalid_argument& e) {
    std::cerr << "laserbt eval-detector: error: " << e.what() << "\n";
    return 2;
  }
  std::vector<Label> labels;
  std::string error;
  if (!readLabels(std::filesystem::path(dataset) / "labels.csv", labels, error)) {
    std::cerr << error << "\n";
    return 2;
  }
  const auto conditions = readConditions(std::filesystem::path(dataset) / "conditions.csv");
  std::map<std::string, Tally> by_surface, by_placement;
  SteadyClock clock;  // benchmark timing in an app: the one allowed use of wall time
  int with_spot = 0, without_spot = 0, correct = 0, reported = 0, false_positives = 0;
  std::vector<double> errors;
  Duration detect_time{0};
  std::vector<perception::SpotCandidate> candidates;
  drivers::ColorImage image;
  for (const Label& l : labels) {
    const cv::Mat bgr =
        cv::imread((std::filesystem::path(dataset) / l.image).string(), cv::IMREAD_COLOR);
    if (bgr.empty()) {
      std::cerr << "laserbt eval-detector: error: cannot read image " << l.image << "\n";
      return 2;
    }
    image.width = bgr.cols;
    image.height = bgr.rows;
    image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
    const Timestamp t0 = clock.now();
    detector->detect(image, candidates);
    detect_time += clock.now() - t0;
    const bool report = !candidates.empty() && candidates.front().confidence >= kGate;
    reported += report ? 1 : 0;
    Tally frame;
    if (l.visible) {
      ++with_spot;
      frame.with_spot = 1;
      if (report) {
        const double e =
            std::hypot(candidates.front().pixel.x() - l.x, candidates.front().pixel.y() - l.y);
        if (e <= kCorrectPx) {
          ++correct;
          frame.correct = 1;
          errors.push_back(e);
        }
      }
    } else {
      ++without_spot;
      frame.without_spot = 1;
      if (report) ++false_positives;
      frame.false_positives = report ? 1 : 0;
    }
    if (const auto it = conditions.find(l.image); it != conditions.end()) {
      for (auto* t : {&by_surface[it->second.first], &by_placement[it->second.second]}) {
        t->with_spot += frame.with_spot;
        t->correct += frame.correct;
        t->without_spot += frame.without_spot;
        t->false_positives += frame.false_positives;
      }
    }
  }
  const int frames = with_spot + without_spot;
  nlohmann::json out;
  out["dataset"] = dataset;
  out["detector"] = detector->name();
  out["frames"] = frames;
  out["frames_with_spot"] = with_spot;
  out["recall"] = with_spot > 0 ? static_cast<double>(correct) / with_spot : 0.0;
  out["precision"] = reported > 0 ? static_cast<double>(correct) / reported : 0.0;
  out["false_positive_rate"] =
      without_spot > 0 ? static_cast<double>(false_positives) / without_spot : 0.0;
  out["median_px_error"] = percentile(errors, 0.5);
  out["p95_px_error"] = percentile(errors, 0.95);
  out["ms_per_frame"] = frames > 0 ? toSeconds(detect_time) * 1000.0 / frames : 0.0;
  if (!conditions.empty()) {
    // Rendered sets carry their conditions: where the misses and false positives are.
    out["by_surface"] = toJson(by_surface);
    out["by_placement"] = toJson(by_placement);
  }
  std::cout << "eval-detector " << detector->name() << " on " << dataset << ": " << frames
            << " frames (" << with_spot << " with a spot)\n"
            << "  recall " << out["recall"].get<double>() << ", precision "
            << out["precision"].get<double>() << ", false positive rate "
            << out["false_positive_rate"].get<double>() << "\n"
            << "  pixel error median " << out["median_px_error"].get<double>() << ", p95 "
            << out["p95_px_error"].get<double>() << "; " << out["ms_per_frame"].get<double>()
            << " ms per frame\n";
  if (json) std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

void addEvalDetectorCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand("eval-detector", "Detection metrics on a labelled image folder");
  auto dataset = std::make_shared<std::string>();
  auto detector = std::make_shared<std::string>("classical");
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--dataset", *dataset, "Folder with images and labels.csv")->required();
  cmd->add_option("--detector", *detector, "Detector name (classical, hsv_baseline)");
  cmd->add_flag("--json", *json, "End with one JSON object on the last line");
  cmd->callback([dataset, detector, json, &result] {
    result.exit_code = evalDetector(*dataset, *detector, *json);
  });
}

}  // namespace laserbt::apps
