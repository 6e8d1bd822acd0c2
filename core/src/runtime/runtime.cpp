#include "vf/runtime/runtime.hpp"

namespace vf::runtime {

ConfigError Runtime::configure(const ControllerConfig& config) {
  return controller_.configure(config, devices_.watchdog.caused_last_reset());
}

void Runtime::tick() {
  const std::uint64_t now_us = devices_.clock.now_us();
  // A tick that starts more than 1.5 periods after the last one overran.
  const Real period_us = controller_.period_s() * 1e6F;
  if (ticked_ && static_cast<Real>(now_us - last_tick_us_) > Real(1.5) * period_us) ++overruns_;
  last_tick_us_ = now_us;
  ticked_ = true;

  link_.poll(devices_.host_link, now_us);
  // Bad frames and host silence, from the decoder's counters.
  controller_.supervisor().check_link(link_.decoder_counters(), now_us);
  controller_.tick(devices_.encoders, devices_.force, devices_.motors, now_us);
  link_.publish(devices_.host_link);
  devices_.watchdog.kick();
}

}  // namespace vf::runtime
