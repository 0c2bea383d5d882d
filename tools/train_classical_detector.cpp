// Fits the classical spot detector's confidence model (boosted depth-2 trees on the logistic
// loss) on rendered tuning sets and writes perception/classical_detector_model.cpp.
// Method and the tuning seeds: perception/DETECTOR.md ("Tuning and evaluation").
//
// Usage: train_classical_detector OUT.cpp [--shift-bias D] DATASET_DIR...
//        [--calibrate FPR DATASET_DIR...]
// --shift-bias adds D (log-odds) to the fitted bias: the operating point, chosen on validation
// sets (DETECTOR.md records the value and why).
// With --calibrate, the bias is then shifted (the ranking of candidates does not change) so
// that on the calibration folders (not the training ones) at most the share FPR of the images
// without a spot has a best candidate at or above the pipeline's gate, 0.55.
// Every candidate the detector measures (confidence gate off) is a sample: positive within
// 2.5 px of a visible label (6 px for a re-grown streak), ignored from there to 8 px, negative
// otherwise.
// Build and run: the commands are in perception/DETECTOR.md ("Tuning and evaluation").

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "perception/detector_features.h"
#include "perception/spot_detector.h"

namespace {

using laserbt::perception::kClassicalFeatureCount;
using Features = std::array<double, kClassicalFeatureCount>;

struct Sample {
  Features x;
  double y;   // 1 spot, 0 not
  int frame;  // index of the image among the no-spot images of the folders (-1: has a spot)
};

constexpr double kPositivePx = 2.5;  // a candidate this close to the label is the spot
// A re-grown streak (motion blur): its centre is less precise than a round spot's.
constexpr double kStreakPositivePx = 6.0;
constexpr int kBins = 64;
constexpr int kRounds = 400;
constexpr double kShrinkage = 0.25;
constexpr double kLambda = 1.0;  // L2 on leaf values (Newton step regulariser)

bool collect(const std::filesystem::path& dir, std::vector<Sample>& samples, int& no_spot) {
  std::ifstream labels(dir / "labels.csv");
  if (!labels) {
    std::cerr << "cannot open " << (dir / "labels.csv") << "\n";
    return false;
  }
  laserbt::perception::ClassicalDetectorParams params;
  params.min_confidence = 0.0;
  params.max_candidates = 1000;
  auto detector = laserbt::perception::makeClassicalDetector(params);
  std::vector<laserbt::perception::SpotCandidate> candidates;
  std::vector<laserbt::perception::SpotFeatures> features;
  laserbt::drivers::ColorImage image;
  std::string line;
  std::getline(labels, line);
  int frames = 0, pos = 0;
  while (std::getline(labels, line)) {
    std::stringstream ss(line);
    std::string name, xs, ys, vs;
    std::getline(ss, name, ',');
    std::getline(ss, xs, ',');
    std::getline(ss, ys, ',');
    std::getline(ss, vs, ',');
    const bool visible = vs == "1";
    const double lx = visible ? std::stod(xs) : 0.0, ly = visible ? std::stod(ys) : 0.0;
    const cv::Mat bgr = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    if (bgr.empty()) {
      std::cerr << "cannot read " << (dir / name) << "\n";
      return false;
    }
    image.width = bgr.cols;
    image.height = bgr.rows;
    image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
    detector->detect(image, candidates);
    laserbt::perception::lastClassicalFeatures(*detector, features);
    for (const auto& f : features) {
      if (f.radius_px < params.min_radius_px || f.radius_px > params.max_radius_px) continue;
      const double e = visible ? std::hypot(f.pixel.x() - lx, f.pixel.y() - ly) : 1e9;
      const double positive_px = f.streak_growth > 0.0 ? kStreakPositivePx : kPositivePx;
      if (e > positive_px && e <= 8.0) continue;
      samples.push_back({laserbt::perception::featureVector(f), e <= positive_px ? 1.0 : 0.0,
                         visible ? -1 : no_spot});
      pos += e <= positive_px ? 1 : 0;
    }
    ++frames;
    if (!visible) ++no_spot;
  }
  std::cerr << dir.string() << ": " << frames << " frames, " << pos << " positive samples\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: train_classical_detector OUT.cpp [--shift-bias D] DATASET_DIR... "
                 "[--calibrate FPR DATASET_DIR...]\n";
    return 2;
  }
  std::vector<Sample> samples, calibration;
  int no_spot = 0, calibration_no_spot = 0;
  double target_fpr = -1.0;
  double bias_shift = 0.0;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--shift-bias" && i + 1 < argc) {
      bias_shift = std::stod(argv[++i]);
      continue;
    }
    if (std::string(argv[i]) == "--calibrate" && i + 1 < argc) {
      target_fpr = std::stod(argv[++i]);
      continue;
    }
    const bool ok = target_fpr < 0.0 ? collect(argv[i], samples, no_spot)
                                     : collect(argv[i], calibration, calibration_no_spot);
    if (!ok) return 1;
  }
  const std::size_t n = samples.size();
  double npos = 0;
  for (const Sample& s : samples) npos += s.y;
  std::cerr << n << " samples, " << npos << " positive\n";

  // Quantile thresholds per feature, and every sample's bin.
  std::vector<std::array<double, kBins - 1>> cuts(kClassicalFeatureCount);
  std::vector<std::vector<std::uint8_t>> bin(kClassicalFeatureCount, std::vector<std::uint8_t>(n));
  std::vector<double> column(n);
  for (std::size_t f = 0; f < kClassicalFeatureCount; ++f) {
    for (std::size_t i = 0; i < n; ++i) column[i] = samples[i].x[f];
    std::vector<double> sorted = column;
    std::sort(sorted.begin(), sorted.end());
    for (int b = 0; b < kBins - 1; ++b) {
      const double a = sorted[(b + 1) * (n - 1) / kBins];
      const double c = sorted[std::min(n - 1, (b + 1) * (n - 1) / kBins + 1)];
      cuts[f][b] = 0.5 * (a + c);
    }
    for (std::size_t i = 0; i < n; ++i) {
      bin[f][i] = static_cast<std::uint8_t>(
          std::upper_bound(cuts[f].begin(), cuts[f].end(), column[i]) - cuts[f].begin());
    }
  }

  const double bias = std::log((npos + 1.0) / (n - npos + 1.0));
  std::vector<double> z(n, bias), g(n), h(n);
  std::vector<laserbt::perception::ScoreTree> trees;
  std::vector<std::uint8_t> side(n);
  // The best split of the samples with side == which (all when which < 0) over all features.
  struct Split {
    double gain = -1.0, gl = 0.0, hl = 0.0, g = 0.0, h = 0.0;
    int feature = 0, bin = 0;
  };
  auto bestSplit = [&](int which) {
    Split best;
    double G = 0.0, H = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (which >= 0 && side[i] != which) continue;
      G += g[i];
      H += h[i];
    }
    best.g = G;
    best.h = H;
    for (std::size_t f = 0; f < kClassicalFeatureCount; ++f) {
      std::array<double, kBins> gs{}, hs{};
      for (std::size_t i = 0; i < n; ++i) {
        if (which >= 0 && side[i] != which) continue;
        gs[bin[f][i]] += g[i];
        hs[bin[f][i]] += h[i];
      }
      double gl = 0, hl = 0;
      for (int b = 0; b < kBins - 1; ++b) {
        gl += gs[b];
        hl += hs[b];
        const double gr = G - gl, hr = H - hl;
        const double gain = gl * gl / (hl + kLambda) + gr * gr / (hr + kLambda);
        if (gain > best.gain) {
          best.gain = gain;
          best.feature = static_cast<int>(f);
          best.bin = b;
          best.gl = gl;
          best.hl = hl;
        }
      }
    }
    return best;
  };
  auto leafValue = [](double G, double H) { return -kShrinkage * G / (H + kLambda); };
  for (int round = 0; round < kRounds; ++round) {
    double loss = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double p = 1.0 / (1.0 + std::exp(-z[i]));
      g[i] = p - samples[i].y;
      h[i] = std::max(p * (1.0 - p), 1e-6);
      loss -= samples[i].y > 0.5 ? std::log(std::max(p, 1e-12)) : std::log(std::max(1 - p, 1e-12));
    }
    // Depth 2: the best root split, then the best split of each side on its own.
    const Split root = bestSplit(-1);
    for (std::size_t i = 0; i < n; ++i) side[i] = bin[root.feature][i] <= root.bin ? 0 : 1;
    const Split below = bestSplit(0), above = bestSplit(1);
    laserbt::perception::ScoreTree t;
    t.feature = root.feature;
    t.threshold = cuts[root.feature][root.bin];
    t.below_feature = below.feature;
    t.below_threshold = cuts[below.feature][below.bin];
    t.above_feature = above.feature;
    t.above_threshold = cuts[above.feature][above.bin];
    t.leaf = {leafValue(below.gl, below.hl), leafValue(below.g - below.gl, below.h - below.hl),
              leafValue(above.gl, above.hl), leafValue(above.g - above.gl, above.h - above.hl)};
    trees.push_back(t);
    for (std::size_t i = 0; i < n; ++i) {
      const Split& s = side[i] == 0 ? below : above;
      z[i] += t.leaf[side[i] * 2 + (bin[s.feature][i] <= s.bin ? 0 : 1)];
    }
    if (round % 50 == 0) std::cerr << "round " << round << " loss " << loss / n << "\n";
  }

  double bias_out = bias + bias_shift;
  if (target_fpr >= 0.0 && calibration_no_spot > 0) {
    // Best score per calibration image without a spot; the gate must lie above all but the
    // allowed share of them.
    std::vector<double> best(calibration_no_spot, -1e9);
    for (const Sample& s : calibration) {
      if (s.frame < 0) continue;
      double zs = bias;
      for (const auto& t : trees) {
        const bool above = s.x[t.feature] >= t.threshold;
        const bool child_above = above ? s.x[t.above_feature] >= t.above_threshold
                                       : s.x[t.below_feature] >= t.below_threshold;
        zs += t.leaf[(above ? 2 : 0) + (child_above ? 1 : 0)];
      }
      best[s.frame] = std::max(best[s.frame], zs);
    }
    std::sort(best.begin(), best.end(), std::greater<>());
    const auto allowed = static_cast<std::size_t>(std::floor(target_fpr * calibration_no_spot));
    const double z_gate = allowed < best.size() ? best[allowed] + 1e-3 : -1e9;
    const double logit_gate = std::log(0.55 / 0.45);
    bias_out = bias + std::min(0.0, logit_gate - z_gate);  // only ever stricter (no shift)
    std::cerr << "calibration: " << calibration_no_spot << " images without a spot, gate score "
              << z_gate << ", bias " << bias << " -> " << bias_out << "\n";
  }

  std::ofstream out(argv[1]);
  out << "// The classical detector's confidence model: boosted depth-2 trees fitted offline on "
         "the\n// features of rendered tuning sets by tools/train_classical_detector.cpp (seeds "
         "and\n// procedure: perception/DETECTOR.md). Generated data, regenerate rather than edit "
         "by hand.\n\n#include <vector>\n\n#include \"perception/spot_detector.h\"\n\n"
         "namespace laserbt::perception {\n\nnamespace {\n\n"
         "// feature, threshold, below: feature, threshold, above: feature, threshold, leaves\n"
         "// clang-format off\n"
         "const ScoreTree kTrees[] = {\n";
  char buf[320];
  for (const auto& t : trees) {
    std::snprintf(buf, sizeof(buf),
                  "    {%d, %.9g, %d, %.9g, %d, %.9g, {%.6g, %.6g, %.6g, %.6g}},\n", t.feature,
                  t.threshold, t.below_feature, t.below_threshold, t.above_feature,
                  t.above_threshold, t.leaf[0], t.leaf[1], t.leaf[2], t.leaf[3]);
    out << buf;
  }
  std::snprintf(buf, sizeof(buf), "%.9g", bias_out);
  out << "};\n// clang-format on\n\n}  // namespace\n\ndouble defaultClassicalModelBias() { return "
      << buf
      << "; }\n\nstd::vector<ScoreTree> defaultClassicalModel() {\n"
         "  return std::vector<ScoreTree>(std::begin(kTrees), std::end(kTrees));\n}\n\n"
         "}  // namespace laserbt::perception\n";
  std::cerr << "wrote " << trees.size() << " trees to " << argv[1] << "\n";
  return out ? 0 : 1;
}
