#pragma once
// Fault injection, for the in-process simulator and for HIL. The
// injectors wrap the HAL device interfaces and byte streams, so the same
// firmware code runs behind them unchanged: a FaultyForceAdc is a
// vf::hal::ForceAdc that reads its inner ADC and corrupts the sample, a
// FaultySerialPort is a vf::hal::SerialPort whose received bytes pass
// through a LinkFaults filter. Host code (heap and std:: allowed); every
// draw comes from a seeded generator, so a run is reproducible.
#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/hal/serial_port.hpp"
#include "vf/protocol/messages.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace vfsim::faults {

// SplitMix64: small, well mixed and identical on every platform. Kept here
// (not the world's generator) so that a HIL tool needs only this library.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();                   // [0, 1)
  bool chance(double p) { return uniform() < p; }
  std::int64_t between(std::int64_t lo, std::int64_t hi);  // [lo, hi]

 private:
  std::uint64_t state_;
};

// What a sensing channel does.
enum class ChannelMode : std::uint8_t {
  Normal,        // passes the inner device through
  Off,           // no data: zeros, and the driver's timeout bit
  Stuck,         // the last good sample, forever (no status bit: the driver does not know)
  Garbage,       // random codes over the whole range of the type
  Delayed,       // the sample of delay_ticks reads ago
  Intermittent,  // Off with probability dropout_probability per read, else Normal
  NoiseBurst,    // Normal plus uniform noise of +-noise_amplitude codes for burst_ticks reads
};
const char* channel_mode_name(ChannelMode m);
// "off", "stuck", ...; false when the name is unknown.
bool parse_channel_mode(const std::string& name, ChannelMode& mode);

struct ChannelFault {
  ChannelMode mode = ChannelMode::Normal;
  std::uint32_t start_tick = 0;   // reads before the fault begins
  std::uint32_t delay_ticks = 10;
  double dropout_probability = 0.3;
  std::int64_t noise_amplitude = 1000;
  std::uint32_t burst_ticks = 20;
};

// Applies a ChannelFault to one sample of N integer channels. Returns the
// status bits to add (the timeout bit of the device when Off).
template <class Code, std::size_t N>
class ChannelInjector {
 public:
  ChannelInjector(const ChannelFault& fault, std::uint64_t seed) : fault_(fault), draw_(seed) {}
  void set(const ChannelFault& fault) {
    fault_ = fault;
    reads_ = 0;
  }
  const ChannelFault& fault() const { return fault_; }
  // `codes` holds the inner device's sample; returns true when this read is
  // "off" (no fresh sample).
  bool apply(Code (&codes)[N]);

 private:
  ChannelFault fault_;
  Draw draw_;
  std::uint32_t reads_ = 0;
  bool have_last_ = false;
  Code last_[N] = {};
  std::deque<std::vector<Code>> history_;
};

class FaultyEncoders final : public vf::hal::Encoders {
 public:
  FaultyEncoders(vf::hal::Encoders& inner, std::uint64_t seed) : inner_(inner), injector_({}, seed) {}
  std::uint8_t read(std::uint32_t (&counts)[vf::hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return inner_.counter_bits(); }
  void set_fault(const ChannelFault& f) { injector_.set(f); }

 private:
  vf::hal::Encoders& inner_;
  ChannelInjector<std::uint32_t, vf::hal::kAxisCount> injector_;
};

class FaultyForceAdc final : public vf::hal::ForceAdc {
 public:
  FaultyForceAdc(vf::hal::ForceAdc& inner, std::uint64_t seed) : inner_(inner), injector_({}, seed) {}
  std::uint8_t read(std::int32_t (&codes)[vf::hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override { return inner_.channel_count(); }
  void set_fault(const ChannelFault& f) { injector_.set(f); }

 private:
  vf::hal::ForceAdc& inner_;
  ChannelInjector<std::int32_t, vf::hal::kMaxForceChannels> injector_;
};

// The vision channel: the same modes applied to the tracker's measurement
// stream (one call per camera frame). Off and Intermittent drop frames,
// Stuck repeats the last frame (same sequence number), Garbage sends random
// bit patterns in every float (NaN and inf included), Delayed sends the
// frame of delay_ticks frames ago, NoiseBurst adds noise_amplitude um to the
// point for burst_ticks frames.
class VisionInjector {
 public:
  VisionInjector(const ChannelFault& fault, std::uint64_t seed) : fault_(fault), draw_(seed) {}
  void set(const ChannelFault& fault) {
    fault_ = fault;
    frames_ = 0;
  }
  // Returns false when the frame is not sent.
  bool apply(vf::protocol::TrackerMeasurement& m);

 private:
  ChannelFault fault_;
  Draw draw_;
  std::uint32_t frames_ = 0;
  bool have_last_ = false;
  vf::protocol::TrackerMeasurement last_;
  std::deque<vf::protocol::TrackerMeasurement> history_;
};

// Serial-link faults on a byte stream. Probabilities are per byte (drop,
// flip, burst start) or per frame (truncate, duplicate, reorder); frames are
// the bytes up to and including a 0x00 delimiter.
struct LinkFaultConfig {
  double drop_byte = 0;       // a byte disappears
  double flip_bit = 0;        // one random bit of a byte flips
  double truncate_frame = 0;  // a frame loses a random tail (its delimiter kept)
  double duplicate_frame = 0; // a frame is sent twice
  double reorder_frame = 0;   // a frame is held back and sent after the next one
  double burst_start = 0;     // a burst of burst_bytes random bytes replaces the stream
  std::uint32_t burst_bytes = 32;
  bool any() const {
    return drop_byte > 0 || flip_bit > 0 || truncate_frame > 0 || duplicate_frame > 0 || reorder_frame > 0 ||
           burst_start > 0;
  }
};

struct LinkFaultCounters {
  std::uint64_t bytes_in = 0, bytes_out = 0, dropped = 0, flipped = 0, truncated = 0, duplicated = 0,
                reordered = 0, bursts = 0;
};

class LinkFaults {
 public:
  LinkFaults(const LinkFaultConfig& config, std::uint64_t seed) : config_(config), draw_(seed) {}
  void set(const LinkFaultConfig& config) { config_ = config; }
  // Feeds bytes; whatever is ready to go out is appended to `out`. Frame
  // faults act on whole frames, so a partial frame waits for its delimiter.
  void process(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>& out);
  const LinkFaultCounters& counters() const { return counters_; }

 private:
  void frame_done(std::vector<std::uint8_t>& out);
  void emit(const std::vector<std::uint8_t>& frame, std::vector<std::uint8_t>& out);

  LinkFaultConfig config_;
  Draw draw_;
  std::vector<std::uint8_t> frame_;
  std::vector<std::uint8_t> held_;  // a frame waiting to be reordered
  bool holding_ = false;
  std::uint32_t burst_left_ = 0;
  LinkFaultCounters counters_;
};

// A SerialPort whose received bytes pass through LinkFaults (the direction
// towards the controller); what the controller sends goes out unchanged.
class FaultySerialPort final : public vf::hal::SerialPort {
 public:
  FaultySerialPort(vf::hal::SerialPort& inner, const LinkFaultConfig& config, std::uint64_t seed)
      : inner_(inner), faults_(config, seed) {}
  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override { return inner_.write(data, size); }
  bool take_overrun() override { return inner_.take_overrun(); }
  LinkFaults& faults() { return faults_; }

 private:
  vf::hal::SerialPort& inner_;
  LinkFaults faults_;
  std::vector<std::uint8_t> pending_;
  std::size_t pending_pos_ = 0;
};

}  // namespace vfsim::faults
