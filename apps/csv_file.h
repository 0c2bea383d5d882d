#pragma once
// The small CSV files of labelled folders (labels.csv, clips.csv): no quoting, one header
// line, problems reported as "FILE:LINE: error: ...".

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace laserbt::apps {

/// The fields of one line; a trailing comma gives a trailing empty field.
inline std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string field; std::getline(ss, field, ',');) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// `value` as one field of a CSV file that other programs read: in double quotes (inner quotes
/// doubled, RFC 4180) when it holds a comma, a quote or a line break, as a detector name with
/// options ("combined,verifier=none") or a folder name may; else as it is.
inline std::string csvQuoted(const std::string& value) {
  if (value.find_first_of(",\"\r\n") == std::string::npos) return value;
  std::string out = "\"";
  for (const char c : value) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

/// Reads `path`: the first line must be `header`; every later non-empty line (a trailing CR
/// removed) goes to `row` as fields, which returns "" or what is wrong with the line. Returns
/// false at the first problem with "FILE:LINE: error: ..." (or "FILE: error: ...") in `error`.
inline bool readCsvFile(const std::filesystem::path& path, const std::string& header,
                        const std::function<std::string(const std::vector<std::string>&)>& row,
                        std::string& error) {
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
    std::string problem;
    if (n == 1) {
      if (line != header) problem = "header must be '" + header + "'";
    } else if (!line.empty()) {
      problem = row(csvFields(line));
    }
    if (!problem.empty()) {
      error = path.string() + ":" + std::to_string(n) + ": error: " + problem;
      return false;
    }
  }
  if (n == 0) {
    error = path.string() + ": error: empty file (no header)";
    return false;
  }
  return true;
}

/// One row of a labelled folder's labels.csv: the image file (relative to the folder) and
/// where the spot is in it, if anywhere.
struct ImageLabel {
  std::string image;
  bool visible = false;
  double x = 0.0, y = 0.0;  ///< spot centre [px] when visible
};

/// Reads labels.csv ("image,x,y,visible", ../shared/DESIGN.md) and appends its rows to
/// `labels`; on a malformed line returns false with "FILE:LINE: error: ..." in `error`.
inline bool readLabels(const std::filesystem::path& path, std::vector<ImageLabel>& labels,
                       std::string& error) {
  return readCsvFile(
      path, "image,x,y,visible",
      [&](const std::vector<std::string>& f) -> std::string {
        const auto field = [&](std::size_t i) { return i < f.size() ? f[i] : std::string(); };
        ImageLabel l;
        l.image = field(0);
        const std::string xs = field(1), ys = field(2), vs = field(3);
        if (l.image.empty()) return "no image name";
        if (vs != "0" && vs != "1") return "visible must be 0 or 1, got '" + vs + "'";
        l.visible = vs == "1";
        if (l.visible) {
          try {
            l.x = std::stod(xs);
            l.y = std::stod(ys);
          } catch (const std::exception&) {
            return "bad spot position '" + xs + "," + ys + "'";
          }
        }
        labels.push_back(l);
        return "";
      },
      error);
}

}  // namespace laserbt::apps
