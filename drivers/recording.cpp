#include "drivers/recording.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace laserbt::drivers {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kManifest = "recording.json";
constexpr const char* kFormatName = "laserbt-recording";
constexpr const char* kFramesDir = "frames";
constexpr const char* kJointStatesFile = "joint_states.jsonl";
constexpr const char* kGripperStatesFile = "gripper_states.jsonl";

std::string frameStem(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", index);
  return buf;
}

// Non-finite numbers have no JSON spelling: they are written as null and read back as NaN.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}
double readNumber(const json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}
std::vector<double> readNumbers(const json& j) {
  std::vector<double> out;
  for (const json& x : j) out.push_back(readNumber(x));
  return out;
}

json toJson(const JointState& s) {
  return json{{"stamp_ns", s.stamp.count()},
              {"names", s.names},
              {"position", numbers(s.position)},
              {"velocity", numbers(s.velocity)},
              {"effort", numbers(s.effort)}};
}

json toJson(const GripperState& s) {
  return json{{"stamp_ns", s.stamp.count()},
              {"position", number(s.position)},
              {"effort", number(s.effort)},
              {"holding", s.holding}};
}

JointState jointStateFromJson(const json& j) {
  JointState s;
  s.stamp = Timestamp{j.at("stamp_ns").get<std::int64_t>()};
  s.names = j.at("names").get<std::vector<std::string>>();
  s.position = readNumbers(j.at("position"));
  s.velocity = readNumbers(j.at("velocity"));
  s.effort = readNumbers(j.at("effort"));
  return s;
}

GripperState gripperStateFromJson(const json& j) {
  GripperState s;
  s.stamp = Timestamp{j.at("stamp_ns").get<std::int64_t>()};
  s.position = readNumber(j.at("position"));
  s.effort = readNumber(j.at("effort"));
  s.holding = j.at("holding").get<bool>();
  return s;
}

json intrinsicsToJson(const CameraIntrinsics& k) {
  return json{{"width", k.width}, {"height", k.height}, {"fx", k.fx},
              {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
}

CameraIntrinsics intrinsicsFromJson(const json& j) {
  CameraIntrinsics k;
  k.width = j.at("width").get<int>();
  k.height = j.at("height").get<int>();
  k.fx = j.at("fx").get<double>();
  k.fy = j.at("fy").get<double>();
  k.cx = j.at("cx").get<double>();
  k.cy = j.at("cy").get<double>();
  return k;
}

json readJsonFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + file.string() + "' is not valid JSON: " + e.what());
  }
}

// Writes `text` to `file` through a temporary name, so a reader never sees half a file.
bool writeFileAtomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out << text;
    out.flush();
    if (!out) return false;
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  return !ec;
}

template <class State>
std::vector<State> readJsonLines(const fs::path& file, State (*parse)(const json&)) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  std::vector<State> out;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (std::all_of(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); })) {
      continue;
    }
    try {
      out.push_back(parse(json::parse(line)));
    } catch (const json::exception& e) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Recorder

struct Recorder::Impl {
  fs::path dir;
  fs::path frames_dir;
  RecorderParams params;
  std::mutex frame_mutex;
  std::mutex state_mutex;
  std::size_t frames = 0;
  std::ofstream joints;
  std::ofstream gripper;

  RecordResult writeImage(const fs::path& file, const cv::Mat& image) const {
    try {
      if (cv::imwrite(file.string(), image,
                      {cv::IMWRITE_PNG_COMPRESSION, params.png_compression})) {
        return {};
      }
    } catch (const cv::Exception& e) {
      return {RecordStatus::kIoError, "cannot write '" + file.string() + "': " + e.what()};
    }
    return {RecordStatus::kIoError, "cannot write '" + file.string() + "'"};
  }
};

Recorder::Recorder(const fs::path& dir, const RecorderParams& params)
    : impl_(std::make_unique<Impl>()) {
  if (params.png_compression < 0 || params.png_compression > 9) {
    throw std::invalid_argument("png_compression must be 0..9, got " +
                                std::to_string(params.png_compression));
  }
  impl_->dir = dir;
  impl_->frames_dir = dir / kFramesDir;
  impl_->params = params;
  if (fs::exists(dir / kManifest)) {
    throw std::runtime_error("'" + dir.string() + "' already holds a recording");
  }
  std::error_code ec;
  fs::create_directories(impl_->frames_dir, ec);
  if (ec) {
    throw std::runtime_error("cannot create recording directory '" + dir.string() +
                             "': " + ec.message());
  }
  const json manifest{{"format", kFormatName}, {"version", kRecordingFormatVersion}};
  if (!writeFileAtomically(dir / kManifest, manifest.dump(2) + "\n")) {
    throw std::runtime_error("cannot write '" + (dir / kManifest).string() + "'");
  }
  impl_->joints.open(dir / kJointStatesFile, std::ios::trunc);
  impl_->gripper.open(dir / kGripperStatesFile, std::ios::trunc);
  if (!impl_->joints || !impl_->gripper) {
    throw std::runtime_error("cannot create the state files in '" + dir.string() + "'");
  }
}

Recorder::~Recorder() = default;

std::size_t Recorder::frameCount() const {
  std::lock_guard lock(impl_->frame_mutex);
  return impl_->frames;
}

RecordResult Recorder::writeFrame(const RgbdFrame& frame) {
  const ColorImage& c = frame.color;
  const DepthImage& d = frame.depth;
  const bool has_color = !c.bgr.empty();
  const bool has_depth = !d.mm.empty();
  if (has_color && (c.width <= 0 || c.height <= 0 ||
                    c.bgr.size() != static_cast<std::size_t>(c.width) * c.height * 3)) {
    return {RecordStatus::kInvalidData, "colour image " + std::to_string(c.width) + "x" +
                                            std::to_string(c.height) + " has " +
                                            std::to_string(c.bgr.size()) + " bytes"};
  }
  if (has_depth && (d.width <= 0 || d.height <= 0 ||
                    d.mm.size() != static_cast<std::size_t>(d.width) * d.height)) {
    return {RecordStatus::kInvalidData, "depth image " + std::to_string(d.width) + "x" +
                                            std::to_string(d.height) + " has " +
                                            std::to_string(d.mm.size()) + " pixels"};
  }
  if (!has_color && !has_depth) return {RecordStatus::kInvalidData, "frame has no image"};

  std::lock_guard lock(impl_->frame_mutex);
  const std::string stem = frameStem(impl_->frames);
  json meta{{"index", impl_->frames},     {"stamp_ns", frame.stamp.count()},
            {"sequence", frame.sequence}, {"intrinsics", intrinsicsToJson(frame.intrinsics)},
            {"color", nullptr},           {"depth", nullptr}};
  if (has_color) {
    const std::string name = stem + ".color.png";
    // OpenCV only reads through the header; the const_cast does not lead to a write.
    const cv::Mat m(c.height, c.width, CV_8UC3, const_cast<std::uint8_t*>(c.bgr.data()));
    if (RecordResult r = impl_->writeImage(impl_->frames_dir / name, m); !r.ok()) return r;
    meta["color"] = json{{"file", name}, {"width", c.width}, {"height", c.height}};
  }
  if (has_depth) {
    const std::string name = stem + ".depth.png";
    const cv::Mat m(d.height, d.width, CV_16UC1, const_cast<std::uint16_t*>(d.mm.data()));
    if (RecordResult r = impl_->writeImage(impl_->frames_dir / name, m); !r.ok()) return r;
    meta["depth"] = json{{"file", name}, {"width", d.width}, {"height", d.height}, {"unit", "mm"}};
  }
  const fs::path meta_file = impl_->frames_dir / (stem + ".json");
  if (!writeFileAtomically(meta_file, meta.dump(2) + "\n")) {
    return {RecordStatus::kIoError, "cannot write '" + meta_file.string() + "'"};
  }
  ++impl_->frames;
  return {};
}

RecordResult Recorder::writeJointState(const JointState& state) {
  std::lock_guard lock(impl_->state_mutex);
  impl_->joints << toJson(state).dump() << '\n' << std::flush;
  if (!impl_->joints) {
    return {RecordStatus::kIoError,
            "cannot write '" + (impl_->dir / kJointStatesFile).string() + "'"};
  }
  return {};
}

RecordResult Recorder::writeGripperState(const GripperState& state) {
  std::lock_guard lock(impl_->state_mutex);
  impl_->gripper << toJson(state).dump() << '\n' << std::flush;
  if (!impl_->gripper) {
    return {RecordStatus::kIoError,
            "cannot write '" + (impl_->dir / kGripperStatesFile).string() + "'"};
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Recording

namespace {

FrameMetadata parseMetadata(const fs::path& file, std::size_t expected_index) {
  const json j = readJsonFile(file);
  FrameMetadata m;
  m.metadata_file = file;
  try {
    m.index = j.at("index").get<std::size_t>();
    m.stamp = Timestamp{j.at("stamp_ns").get<std::int64_t>()};
    m.sequence = j.at("sequence").get<std::uint64_t>();
    m.intrinsics = intrinsicsFromJson(j.at("intrinsics"));
    const json& color = j.at("color");
    if (!color.is_null()) {
      m.color_file = file.parent_path() / color.at("file").get<std::string>();
      m.color_width = color.at("width").get<int>();
      m.color_height = color.at("height").get<int>();
    }
    const json& depth = j.at("depth");
    if (!depth.is_null()) {
      m.depth_file = file.parent_path() / depth.at("file").get<std::string>();
      m.depth_width = depth.at("width").get<int>();
      m.depth_height = depth.at("height").get<int>();
      if (depth.at("unit").get<std::string>() != "mm") {
        throw std::runtime_error("'" + file.string() + "': depth unit '" +
                                 depth.at("unit").get<std::string>() + "' is not 'mm'");
      }
    }
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + file.string() + "' is not valid frame metadata: " + e.what());
  }
  if (m.index != expected_index) {
    throw std::runtime_error("'" + file.string() + "' says index " + std::to_string(m.index) +
                             ", expected " + std::to_string(expected_index));
  }
  if (m.color_file.empty() && m.depth_file.empty()) {
    throw std::runtime_error("'" + file.string() + "' names no image");
  }
  for (const fs::path& image : {m.color_file, m.depth_file}) {
    if (!image.empty() && !fs::is_regular_file(image)) {
      throw std::runtime_error("'" + image.string() + "' is missing (named by '" + file.string() +
                               "')");
    }
  }
  return m;
}

// Reads `file` as an image of exactly `type` and size, or says what is wrong with it.
RecordResult readImage(const fs::path& file, int type, int width, int height, cv::Mat& out) {
  try {
    // Unchanged: a grey or 16-bit file must not be converted silently into what we expect.
    out = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return {RecordStatus::kCorrupt, "cannot decode '" + file.string() + "': " + e.what()};
  }
  if (out.empty()) {
    return {fs::exists(file) ? RecordStatus::kCorrupt : RecordStatus::kIoError,
            "cannot decode '" + file.string() + "'"};
  }
  if (out.type() != type || out.cols != width || out.rows != height) {
    return {RecordStatus::kCorrupt, "'" + file.string() + "' is " + std::to_string(out.cols) + "x" +
                                        std::to_string(out.rows) + " of type " +
                                        std::to_string(out.type()) + ", metadata says " +
                                        std::to_string(width) + "x" + std::to_string(height) +
                                        " of type " + std::to_string(type)};
  }
  return {};
}

}  // namespace

Recording Recording::open(const fs::path& dir) {
  const fs::path manifest_file = dir / kManifest;
  const json manifest = readJsonFile(manifest_file);
  if (!manifest.is_object() || manifest.value("format", std::string()) != kFormatName) {
    throw std::runtime_error("'" + manifest_file.string() + "' is not a laserbt recording");
  }
  if (!manifest.contains("version") || !manifest["version"].is_number_integer() ||
      manifest["version"].get<int>() != kRecordingFormatVersion) {
    throw std::runtime_error("'" + manifest_file.string() + "' has format version " +
                             (manifest.contains("version") ? manifest["version"].dump() : "none") +
                             ", this laserbt reads " + std::to_string(kRecordingFormatVersion));
  }
  // Collect NNNNNN.json files; they must be numbered 0..N-1 without a gap.
  const fs::path frames_dir = dir / kFramesDir;
  std::map<std::size_t, fs::path> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
    const fs::path& p = entry.path();
    const std::string stem = p.stem().string();
    if (p.extension() != ".json" || stem.empty() ||
        !std::all_of(stem.begin(), stem.end(), [](unsigned char ch) { return std::isdigit(ch); })) {
      continue;
    }
    found.emplace(std::stoull(stem), p);
  }
  if (ec) {
    throw std::runtime_error("cannot list '" + frames_dir.string() + "': " + ec.message());
  }
  Recording r;
  r.dir_ = dir;
  std::size_t expected = 0;
  for (const auto& [index, path] : found) {
    if (index != expected) {
      throw std::runtime_error("'" + (frames_dir / (frameStem(expected) + ".json")).string() +
                               "' is missing (found '" + path.filename().string() + "')");
    }
    r.frames_.push_back(parseMetadata(path, index));
    ++expected;
  }
  return r;
}

RecordResult Recording::loadFrame(std::size_t i, RgbdFrame& out) const {
  const FrameMetadata& m = frames_.at(i);
  out.stamp = m.stamp;
  out.sequence = m.sequence;
  out.intrinsics = m.intrinsics;
  cv::Mat image;
  if (!m.color_file.empty()) {
    if (RecordResult r = readImage(m.color_file, CV_8UC3, m.color_width, m.color_height, image);
        !r.ok()) {
      return r;
    }
    out.color.width = image.cols;
    out.color.height = image.rows;
    out.color.bgr.assign(image.datastart, image.dataend);
  } else {
    out.color = ColorImage{};
  }
  if (!m.depth_file.empty()) {
    if (RecordResult r = readImage(m.depth_file, CV_16UC1, m.depth_width, m.depth_height, image);
        !r.ok()) {
      return r;
    }
    out.depth.width = image.cols;
    out.depth.height = image.rows;
    const auto* px = reinterpret_cast<const std::uint16_t*>(image.datastart);
    out.depth.mm.assign(px, px + image.total());
  } else {
    out.depth = DepthImage{};
  }
  return {};
}

void Recording::verify() const {
  RgbdFrame frame;
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (RecordResult r = loadFrame(i, frame); !r.ok()) throw std::runtime_error(r.message);
  }
}

std::vector<JointState> Recording::readJointStates() const {
  return readJsonLines<JointState>(dir_ / kJointStatesFile, &jointStateFromJson);
}

std::vector<GripperState> Recording::readGripperStates() const {
  return readJsonLines<GripperState>(dir_ / kGripperStatesFile, &gripperStateFromJson);
}

}  // namespace laserbt::drivers
