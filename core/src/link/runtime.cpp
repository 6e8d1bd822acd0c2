#include "vf/link/runtime.hpp"

namespace vf::runtime {

ConfigError Runtime::configure(const ControllerConfig& config) {
  // A measurement received before the reconfiguration is handled before it.
  link_.hand_over_measurement();
  const ConfigError e = controller_.configure(config, devices_.watchdog.caused_last_reset());
  // The configuration's fixture has replaced the storage an upload writes
  // its segments to: an upload in progress starts again from Begin.
  if (e.ok()) link_.abandon_task_upload();
  return e;
}

void Runtime::tick() {
  const std::uint64_t now_us = devices_.clock.now_us();
  link_.poll(devices_.host_link, now_us);
  // Bad frames and host silence, from the decoder's counters.
  const protocol::DecoderCounters& link = link_.decoder_counters();
  controller_.check_link(link.dropped(), link.frames_ok, now_us);
  controller_.tick(devices_.encoders, devices_.force, devices_.motors, now_us);
  link_.publish(devices_.host_link);
  devices_.watchdog.kick();
}

}  // namespace vf::runtime
