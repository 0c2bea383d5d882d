#pragma once
// Status and fault values shared by the device interfaces (arm, gripper). These are the
// normal-operation error channel of the driver layer: commands return a CommandStatus, a
// device in trouble reports a Fault. Drivers never throw from a command or a state read.

#include <string>
#include <string_view>

namespace laserbt::drivers {

/// What a device did with a command.
enum class CommandStatus {
  kAccepted,         ///< the command replaced whatever the device was doing
  kRejectedFault,    ///< the device is faulted; clear the fault first
  kRejectedInvalid,  ///< wrong number of values, NaN/inf, times not increasing, effort not 0..1
  kRejectedLimits,   ///< a value (position, velocity, speed between waypoints) is out of limits
  kRejectedExpired,  ///< a velocity command whose validity window had already ended
  kUnsupported,      ///< this device does not implement the command
};

/// Kind of a device fault. kNone means the device is healthy.
enum class FaultCode {
  kNone,
  kJointLimit,     ///< a joint reached a position limit while moving
  kOverload,       ///< effort/current above what the device tolerates
  kCollision,      ///< the device detected a contact it did not expect
  kCommunication,  ///< the link to the hardware dropped or timed out
  kEmergencyStop,  ///< the hardware e-stop is engaged (clearFault() fails while it is)
  kInternal,       ///< anything else the driver cannot recover from by itself
};

/// A device fault: a code for the program and a message for the person.
struct Fault {
  FaultCode code = FaultCode::kNone;
  std::string message;  ///< human-readable, names the joint/value when there is one
  bool active() const { return code != FaultCode::kNone; }
};

constexpr std::string_view toString(CommandStatus s) {
  switch (s) {
    case CommandStatus::kAccepted:
      return "accepted";
    case CommandStatus::kRejectedFault:
      return "rejected_fault";
    case CommandStatus::kRejectedInvalid:
      return "rejected_invalid";
    case CommandStatus::kRejectedLimits:
      return "rejected_limits";
    case CommandStatus::kRejectedExpired:
      return "rejected_expired";
    case CommandStatus::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

constexpr std::string_view toString(FaultCode c) {
  switch (c) {
    case FaultCode::kNone:
      return "none";
    case FaultCode::kJointLimit:
      return "joint_limit";
    case FaultCode::kOverload:
      return "overload";
    case FaultCode::kCollision:
      return "collision";
    case FaultCode::kCommunication:
      return "communication";
    case FaultCode::kEmergencyStop:
      return "emergency_stop";
    case FaultCode::kInternal:
      return "internal";
  }
  return "unknown";
}

}  // namespace laserbt::drivers
