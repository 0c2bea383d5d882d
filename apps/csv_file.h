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

}  // namespace laserbt::apps
