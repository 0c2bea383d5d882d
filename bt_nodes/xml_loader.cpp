#include "bt_nodes/xml_loader.h"

#include <algorithm>

#include "bt_nodes/xml_document.h"

namespace laserbt::bt {

std::string Diagnostic::toString() const {
  const char* level = severity == Severity::Error ? "error" : "warning";
  if (line <= 0) return file + ": " + level + ": " + message;
  return file + ":" + std::to_string(line) + ": " + level + ": " + message;
}

bool ValidationReport::ok() const {
  return std::none_of(diagnostics.begin(), diagnostics.end(), [](const Diagnostic& d) {
    return d.severity == Diagnostic::Severity::Error;
  });
}

std::string ValidationReport::toString() const {
  std::string out;
  for (const auto& d : diagnostics) out += d.toString() + "\n";
  return out;
}

LoadError::LoadError(ValidationReport report)
    : std::runtime_error("invalid tree:\n" + report.toString()), report_(std::move(report)) {}

XmlLoader::XmlLoader(const NodeRegistry& registry, LoadOptions options)
    : registry_(registry), options_(std::move(options)) {}

namespace {

ValidationReport check(xml::Document& doc, const NodeRegistry& registry,
                       const LoadOptions& options) {
  ValidationReport report;
  report.main_tree = xml::validate(doc, registry, options);
  for (const auto& t : doc.trees) report.tree_ids.push_back(t.id);
  report.files = doc.files;
  // By file (in the order files were read), then by line.
  auto file_rank = [&](const std::string& f) {
    return std::find(doc.files.begin(), doc.files.end(), f) - doc.files.begin();
  };
  std::stable_sort(doc.diagnostics.begin(), doc.diagnostics.end(),
                   [&](const Diagnostic& a, const Diagnostic& b) {
                     const auto fa = file_rank(a.file), fb = file_rank(b.file);
                     return fa != fb ? fa < fb : a.line < b.line;
                   });
  report.diagnostics = doc.diagnostics;
  return report;
}

}  // namespace

ValidationReport XmlLoader::validateFile(const std::filesystem::path& file) const {
  auto doc = xml::parse(file, nullptr, options_);
  return check(doc, registry_, options_);
}

ValidationReport XmlLoader::validateText(std::string_view xml, const std::string& file_name) const {
  const std::string text(xml);
  auto doc = xml::parse(file_name, &text, options_);
  return check(doc, registry_, options_);
}

Tree XmlLoader::buildFromFile(const std::filesystem::path& file, const Clock& clock,
                              Blackboard::Ptr blackboard) const {
  auto doc = xml::parse(file, nullptr, options_);
  auto report = check(doc, registry_, options_);
  if (!report.ok()) throw LoadError(std::move(report));
  return xml::build(doc, report.main_tree, registry_, clock, std::move(blackboard));
}

Tree XmlLoader::buildFromText(std::string_view xml, const Clock& clock, Blackboard::Ptr blackboard,
                              const std::string& file_name) const {
  const std::string text(xml);
  auto doc = xml::parse(file_name, &text, options_);
  auto report = check(doc, registry_, options_);
  if (!report.ok()) throw LoadError(std::move(report));
  return xml::build(doc, report.main_tree, registry_, clock, std::move(blackboard));
}

}  // namespace laserbt::bt
