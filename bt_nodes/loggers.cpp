#include "bt_nodes/loggers.h"

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <stdexcept>

namespace laserbt::bt {
namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Splits one CSV record; false when quotes are unbalanced.
bool splitCsv(const std::string& line, std::vector<std::string>& fields) {
  fields.assign(1, {});
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return !quoted;
}

}  // namespace

ConsoleLogger::ConsoleLogger(Tree& tree, std::ostream& out) {
  subscription_ = tree.addObserver([&out](const StatusChange& c) {
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "[%8.3f s] ", toSeconds(c.time));
    out << stamp << c.node->path() << "  " << toString(c.from) << " -> " << toString(c.to) << "\n";
  });
}

FileTransitionLogger::FileTransitionLogger(Tree& tree, const std::filesystem::path& file)
    : out_(file) {
  if (!out_) throw std::runtime_error("cannot write transition log '" + file.string() + "'");
  out_ << "time_s,path,from,to\n";
  subscription_ = tree.addObserver([this](const StatusChange& c) {
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "%.6f", toSeconds(c.time));
    out_ << stamp << ',' << csvField(c.node->path()) << ',' << toString(c.from) << ','
         << toString(c.to) << '\n';
  });
}

void FileTransitionLogger::flush() { out_.flush(); }

std::vector<Transition> readTransitionLog(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read transition log '" + file.string() + "'");
  std::vector<Transition> out;
  std::string line;
  std::vector<std::string> f;
  int number = 0;
  int record_start = 0;
  auto bad = [&](const std::string& why) {
    return std::runtime_error(file.string() + ":" + std::to_string(record_start) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++number;
    record_start = number;
    // A quoted field may hold line breaks: read on until the quotes balance.
    while (std::count(line.begin(), line.end(), '"') % 2 != 0) {
      std::string more;
      if (!std::getline(in, more)) break;
      ++number;
      line += '\n' + more;
    }
    if (number == 1) {
      if (line != "time_s,path,from,to")
        throw bad("not a transition log (header is '" + line + "')");
      continue;
    }
    if (line.empty()) continue;
    if (!splitCsv(line, f) || f.size() != 4) throw bad("expected 4 fields: time_s,path,from,to");
    Transition t;
    try {
      t.time_s = Convert<double>::fromString(f[0]);
    } catch (const std::invalid_argument& e) {
      throw bad(e.what());
    }
    t.path = f[1];
    const auto from = parseNodeStatus(f[2]), to = parseNodeStatus(f[3]);
    if (!from || !to) throw bad("unknown status '" + (from ? f[3] : f[2]) + "'");
    t.from = *from;
    t.to = *to;
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace laserbt::bt
