#pragma once
// Optional output to the user: a beep or a spoken word ("open", "target set"). Devices may be a
// buzzer, a speaker with text-to-speech, or nothing at all (the daemon then uses none).

#include <string_view>

namespace laserbt::drivers {

/// What a beep means; a device maps it to a tone or a pattern.
enum class BeepKind {
  kInfo,     ///< something happened (a button was selected)
  kConfirm,  ///< a command was accepted (a target was set, the gripper closes)
  kWarning,  ///< attention (the spot left the view while a motion runs)
  kError,    ///< a command failed (no plan, device fault)
};

/// User feedback. Calls return at once (the sound plays asynchronously), never throw, and may
/// be made from any thread. A device that cannot speak beeps kInfo instead.
class Feedback {
 public:
  virtual ~Feedback() = default;
  virtual void beep(BeepKind kind) = 0;
  /// Speaks `word` (a short UTF-8 phrase, a few words at most).
  virtual void say(std::string_view word) = 0;
};

constexpr std::string_view toString(BeepKind k) {
  switch (k) {
    case BeepKind::kInfo:
      return "info";
    case BeepKind::kConfirm:
      return "confirm";
    case BeepKind::kWarning:
      return "warning";
    case BeepKind::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace laserbt::drivers
