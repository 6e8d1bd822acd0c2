#pragma once
// Wire messages -> the controller's requests (vf/runtime/requests.hpp), and
// its answers -> Nack reasons. This is the one place where protocol types
// meet the domain's: nothing below the host link sees a wire type.
//
// A float that arrived not computable (NaN, inf, or too large to compute
// with) latches Fault::NonFinite here, naming the first such field; the
// request is then refused.
#include "vf/protocol/messages.hpp"
#include "vf/runtime/reply.hpp"
#include "vf/runtime/requests.hpp"
#include "vf/runtime/vision.hpp"
#include "vf/safety/fault_latch.hpp"

namespace vf::runtime {

protocol::NackReason nack_reason(Refusal r);

// False for a code that names no command.
bool command_from_wire(std::uint8_t code, RunCommand& out);

// Every value is checked (the first one not computable latches NonFinite and
// arrives as NaN, which the controller refuses); kappa and v_max: a
// negative value on the wire stands for infinity.
ParamRequest params_from_wire(const protocol::ParamSet& m, safety::FaultLatch& faults);

// The fields as they came; the vision detector judges them.
VisionSample sample_from_wire(const protocol::TrackerMeasurement& m);

// False (NonFinite latched) when a field is not computable.
bool camera_from_wire(const protocol::CameraCalibration& m, safety::FaultLatch& faults, CameraCalibration& out);

// Every float of a TaskUpload part, in the order the part carries them;
// false (NonFinite latched) when one is not computable. `bad_key`, when
// given, is set to the key of the first such value (vf/parameters.hpp).
bool check_task_values(const protocol::TaskUpload& m, safety::FaultLatch& faults, ParamKey* bad_key = nullptr);

}  // namespace vf::runtime
