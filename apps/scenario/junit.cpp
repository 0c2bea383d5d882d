#include "apps/scenario/junit.h"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace laserbt::apps::scenario {
namespace {

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids most control characters even escaped.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' && c != '\r') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string seconds(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << s;
  return o.str();
}

}  // namespace

std::string toJUnitXml(const std::vector<ScenarioResult>& results,
                       const std::vector<ScenarioSetupError>& errors) {
  std::size_t tests = errors.size(), failures = 0;
  double time = 0;
  for (const auto& r : results) {
    tests += r.steps.size();
    for (const auto& s : r.steps) failures += s.passed ? 0 : 1;
    time += r.wall_seconds;
  }
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<testsuites name=\"laserbt test-tree\" tests=\"" << tests << "\" failures=\"" << failures
    << "\" errors=\"" << errors.size() << "\" time=\"" << seconds(time) << "\">\n";
  for (const auto& r : results) {
    std::size_t f = 0;
    for (const auto& s : r.steps) f += s.passed ? 0 : 1;
    o << "  <testsuite name=\"" << escape(r.name) << "\" file=\"" << escape(r.file.string())
      << "\" tests=\"" << r.steps.size() << "\" failures=\"" << f << "\" errors=\"0\" time=\""
      << seconds(r.wall_seconds) << "\">\n";
    if (!r.measurements.empty()) {
      o << "    <properties>\n";
      for (const auto& m : r.measurements) {
        o << "      <property name=\"" << escape(m.name + " [" + m.unit + "]") << "\" value=\""
          << m.value << "\"/>\n";
      }
      o << "    </properties>\n";
    }
    for (const auto& s : r.steps) {
      o << "    <testcase classname=\"" << escape(r.name) << "\" name=\""
        << escape(std::to_string(s.index + 1) + ": " + s.description) << "\" file=\""
        << escape(r.file.string()) << "\" line=\"" << s.line << "\" time=\""
        << seconds(toSeconds(s.end - s.start)) << "\"";
      if (s.passed) {
        o << "/>\n";
      } else {
        o << ">\n      <failure message=\"" << escape(s.message) << "\">"
          << escape(r.file.string() + ":" + std::to_string(s.line) + ": " + s.description + ": " +
                    s.message)
          << "</failure>\n    </testcase>\n";
      }
    }
    o << "  </testsuite>\n";
  }
  for (const auto& e : errors) {
    o << "  <testsuite name=\"" << escape(e.file.string()) << "\" tests=\"1\" failures=\"0\" "
      << "errors=\"1\" time=\"0\">\n    <testcase classname=\"" << escape(e.file.string())
      << "\" name=\"load\">\n      <error message=\"invalid scenario\">" << escape(e.message)
      << "</error>\n    </testcase>\n  </testsuite>\n";
  }
  o << "</testsuites>\n";
  return o.str();
}

void writeJUnitXml(const std::filesystem::path& out, const std::vector<ScenarioResult>& results,
                   const std::vector<ScenarioSetupError>& errors) {
  std::ofstream f(out);
  if (!f) throw std::runtime_error("cannot write the JUnit file '" + out.string() + "'");
  f << toJUnitXml(results, errors);
  if (!f) throw std::runtime_error("cannot write the JUnit file '" + out.string() + "'");
}

}  // namespace laserbt::apps::scenario
