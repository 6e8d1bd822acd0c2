#include "vfsim/faults/injectors.hpp"

#include <cstring>
#include <utility>
#include <limits>

namespace vfsim::faults {

std::uint64_t Draw::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double Draw::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

std::int64_t Draw::between(std::int64_t lo, std::int64_t hi) {
  const auto span = static_cast<std::uint64_t>(hi - lo) + 1U;
  return lo + static_cast<std::int64_t>(span == 0 ? next() : next() % span);
}

const char* channel_mode_name(ChannelMode m) {
  switch (m) {
    case ChannelMode::Normal: return "normal";
    case ChannelMode::Off: return "off";
    case ChannelMode::Stuck: return "stuck";
    case ChannelMode::Garbage: return "garbage";
    case ChannelMode::Delayed: return "delayed";
    case ChannelMode::Intermittent: return "intermittent";
    case ChannelMode::NoiseBurst: return "noise-burst";
  }
  return "unknown";
}

bool parse_channel_mode(const std::string& name, ChannelMode& mode) {
  for (int i = 0; i <= static_cast<int>(ChannelMode::NoiseBurst); ++i) {
    const auto m = static_cast<ChannelMode>(i);
    if (name == channel_mode_name(m)) {
      mode = m;
      return true;
    }
  }
  return false;
}

namespace {

// The mode of this sample (counting it): Normal before start_tick, and an
// intermittent channel drawn Off or Normal. The delay line always runs, so
// a delayed fault starts with real history.
template <class Reading>
ChannelMode sample_mode(const ChannelFault& fault, std::uint32_t& count, Draw& draw, std::deque<Reading>& history,
                        Reading sample, bool& started) {
  started = count >= fault.start_tick;
  if (count < std::numeric_limits<std::uint32_t>::max()) ++count;
  history.push_back(std::move(sample));
  while (history.size() > fault.delay_ticks + 1) history.pop_front();
  const ChannelMode mode = started ? fault.mode : ChannelMode::Normal;
  if (mode != ChannelMode::Intermittent) return mode;
  return draw.chance(fault.dropout_probability) ? ChannelMode::Off : ChannelMode::Normal;
}

}  // namespace

template <class Code, std::size_t N>
bool ChannelInjector<Code, N>::apply(Code (&codes)[N]) {
  bool started = false;
  const ChannelMode mode = sample_mode(fault_, reads_, draw_, history_, std::vector<Code>(codes, codes + N), started);
  bool off = false;
  switch (mode) {
    case ChannelMode::Normal:
    case ChannelMode::Intermittent:
      break;
    case ChannelMode::Off:
      for (Code& c : codes) c = 0;
      off = true;
      break;
    case ChannelMode::Stuck:
      if (have_last_) std::memcpy(codes, last_, sizeof last_);
      break;
    case ChannelMode::Garbage:
      for (Code& c : codes) {
        c = static_cast<Code>(draw_.between(std::numeric_limits<Code>::min(), std::numeric_limits<Code>::max()));
      }
      break;
    case ChannelMode::Delayed:
      for (std::size_t i = 0; i < N; ++i) codes[i] = history_.front()[i];
      break;
    case ChannelMode::NoiseBurst:
      if (reads_ - fault_.start_tick <= fault_.burst_ticks) {
        for (Code& c : codes) c = static_cast<Code>(static_cast<std::int64_t>(c) + draw_.between(-fault_.noise_amplitude, fault_.noise_amplitude));
      }
      break;
  }
  if (!started || mode != ChannelMode::Stuck) {
    std::memcpy(last_, codes, sizeof last_);
    have_last_ = true;
  }
  return off;
}

template class ChannelInjector<std::uint32_t, vf::hal::kAxisCount>;
template class ChannelInjector<std::int32_t, vf::hal::kMaxForceChannels>;

std::uint8_t FaultyEncoders::read(std::uint32_t (&counts)[vf::hal::kAxisCount]) {
  std::uint8_t status = inner_.read(counts);
  if (injector_.apply(counts)) status |= vf::hal::kEncoderTimeout;
  return status;
}

std::uint8_t FaultyForceAdc::read(std::int32_t (&codes)[vf::hal::kMaxForceChannels]) {
  std::uint8_t status = inner_.read(codes);
  if (injector_.apply(codes)) status |= vf::hal::kForceTimeout;
  return status;
}

bool VisionInjector::apply(vf::protocol::TrackerMeasurement& m) {
  bool started = false;
  const ChannelMode mode = sample_mode(fault_, frames_, draw_, history_, m, started);
  bool send = true;
  switch (mode) {
    case ChannelMode::Normal:
    case ChannelMode::Intermittent:
      break;
    case ChannelMode::Off:
      send = false;
      break;
    case ChannelMode::Stuck:
      if (have_last_) m = last_;
      break;
    case ChannelMode::Garbage: {
      float* fields[7] = {&m.point[0], &m.point[1], &m.point[2], &m.tangent[0], &m.tangent[1], &m.tangent[2], &m.half_width};
      for (float* f : fields) {
        const auto bits = static_cast<std::uint32_t>(draw_.next());
        std::memcpy(f, &bits, sizeof bits);
      }
      break;
    }
    case ChannelMode::Delayed:
      m = history_.front();
      break;
    case ChannelMode::NoiseBurst:
      if (frames_ - fault_.start_tick <= fault_.burst_ticks) {
        for (float& p : m.point) {
          p += static_cast<float>(1e-6 * static_cast<double>(draw_.between(-fault_.noise_amplitude, fault_.noise_amplitude)));
        }
      }
      break;
  }
  if (!started || mode != ChannelMode::Stuck) {
    last_ = m;
    have_last_ = true;
  }
  return send;
}

void LinkFaults::emit(const std::vector<std::uint8_t>& frame, std::vector<std::uint8_t>& out) {
  out.insert(out.end(), frame.begin(), frame.end());
  counters_.bytes_out += frame.size();
}

void LinkFaults::frame_done(std::vector<std::uint8_t>& out) {
  if (draw_.chance(config_.truncate_frame) && frame_.size() > 2) {
    // Cut a random tail but keep the delimiter: the decoder must resync.
    const auto keep = static_cast<std::size_t>(draw_.between(1, static_cast<std::int64_t>(frame_.size()) - 2));
    frame_.erase(frame_.begin() + static_cast<std::ptrdiff_t>(keep), frame_.end() - 1);
    ++counters_.truncated;
  }
  const bool duplicate = draw_.chance(config_.duplicate_frame);
  if (holding_) {
    emit(frame_, out);
    emit(held_, out);  // the held frame comes after the one that followed it
    holding_ = false;
  } else if (draw_.chance(config_.reorder_frame)) {
    held_ = frame_;
    holding_ = true;
    ++counters_.reordered;
  } else {
    emit(frame_, out);
  }
  if (duplicate && !holding_) {
    emit(frame_, out);
    ++counters_.duplicated;
  }
  frame_.clear();
}

void LinkFaults::process(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>& out) {
  for (std::size_t i = 0; i < size; ++i) {
    ++counters_.bytes_in;
    std::uint8_t b = data[i];
    if (burst_left_ == 0 && draw_.chance(config_.burst_start)) {
      burst_left_ = config_.burst_bytes;
      ++counters_.bursts;
    }
    if (burst_left_ > 0) {
      --burst_left_;
      b = static_cast<std::uint8_t>(draw_.next());
    }
    if (draw_.chance(config_.drop_byte)) {
      ++counters_.dropped;
      continue;
    }
    if (draw_.chance(config_.flip_bit)) {
      b = static_cast<std::uint8_t>(b ^ (1U << draw_.between(0, 7)));
      ++counters_.flipped;
    }
    frame_.push_back(b);
    if (b == 0x00) frame_done(out);
  }
}

std::size_t FaultySerialPort::read(std::uint8_t* data, std::size_t capacity) {
  std::uint8_t chunk[512];
  const std::size_t n = inner_.read(chunk, sizeof chunk);
  if (pending_pos_ == pending_.size()) {
    pending_.clear();
    pending_pos_ = 0;
  }
  faults_.process(chunk, n, pending_);
  std::size_t k = pending_.size() - pending_pos_;
  if (k > capacity) k = capacity;
  if (k > 0) std::memcpy(data, pending_.data() + pending_pos_, k);
  pending_pos_ += k;
  return k;
}

}  // namespace vfsim::faults
