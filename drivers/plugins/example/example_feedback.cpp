#include "drivers/plugins/example/example_feedback.h"

#include <stdexcept>

namespace laserbt::drivers::example {

ExampleFeedbackParams ExampleFeedbackParams::fromParameters(plugin::Parameters& p) {
  ExampleFeedbackParams out;
  out.log_file = p.getString("log_file", "");
  return out;
}

ExampleFeedback::ExampleFeedback(const ExampleFeedbackParams& params, const Clock& clock)
    : clock_(clock) {
  if (params.log_file.empty()) throw std::invalid_argument("parameter 'log_file' is required");
  out_.open(params.log_file, std::ios::app);
  if (!out_) throw std::invalid_argument("cannot open log_file '" + params.log_file + "'");
}

void ExampleFeedback::beep(BeepKind kind) {
  std::lock_guard lock(mutex_);
  out_ << clock_.now().count() << " beep " << toString(kind) << '\n' << std::flush;
}

void ExampleFeedback::say(std::string_view word) {
  std::lock_guard lock(mutex_);
  out_ << clock_.now().count() << " say " << word << '\n' << std::flush;
}

}  // namespace laserbt::drivers::example
