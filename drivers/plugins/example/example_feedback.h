#pragma once
// The example plugin's feedback device: appends one line per beep or word to a text file
// ("STAMP_NS beep KIND" / "STAMP_NS say WORD"), stamped with the Clock it is given.

#include <fstream>
#include <mutex>
#include <string>

#include "drivers/feedback.h"
#include "drivers/plugin_params.h"

namespace laserbt::drivers::example {

struct ExampleFeedbackParams {
  std::string log_file;  ///< [log_file] required: file to append to

  static ExampleFeedbackParams fromParameters(plugin::Parameters& p);
};

class ExampleFeedback final : public Feedback {
 public:
  /// Throws std::invalid_argument when log_file is empty or cannot be opened.
  ExampleFeedback(const ExampleFeedbackParams& params, const Clock& clock);
  void beep(BeepKind kind) override;
  void say(std::string_view word) override;

 private:
  const Clock& clock_;
  std::mutex mutex_;
  std::ofstream out_;
};

}  // namespace laserbt::drivers::example
