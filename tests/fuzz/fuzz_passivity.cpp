// libFuzzer: passivity as a property (docs/fuzzing.md, "Passivity"). Each
// input is one random case of tests/support/passivity_cases.hpp: a CRC-valid
// task upload of any kind and segments, a vision mode, Start, then ticks with
// random pushes and tool motion, ParamSets and TrackerMeasurements between
// them, into a Controller with fake devices. Byte 0 bit 0 lets the case draw
// parameters outside their ranges; the words after it are the draws; when
// they run out, a xorshift stream seeded from the input continues them, so a
// short input is a whole case too. An upload that is Acked must give ticks
// that are finite, within v_max and passive against the filtered force the
// fixture was given; anything else aborts with the tick and the case.
//
// Local development only: VF_PASSIVITY_VALID_ONLY=1 in the environment keeps
// every parameter in range (the law's own violations, without the refusals
// that parameter validation owes). run-short never sets it.
#include "support/passivity_cases.hpp"

#include <cstdlib>

namespace {

class ByteSource {
 public:
  ByteSource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
    for (std::size_t i = 0; i < size; ++i) state_ = (state_ ^ data[i]) * 0x100000001B3ULL;
  }
  std::uint32_t bits() {
    if (next_ + 4 <= size_) {
      const std::uint8_t* p = data_ + next_;
      next_ += 4;
      return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
             static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
    }
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return static_cast<std::uint32_t>(state_ >> 32);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t next_ = 1;  // byte 0 holds the flags
  std::uint64_t state_ = 0xCBF29CE484222325ULL;
};

bool valid_only() {
  static const bool on = [] {
    const char* v = std::getenv("VF_PASSIVITY_VALID_ONLY");
    return v != nullptr && v[0] == '1';
  }();
  return on;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool edgy = size > 0 && (data[0] & 1U) != 0 && !valid_only();
  ByteSource source(data, size);
  const vf_test::CaseResult r = vf_test::run_passivity_case(source, edgy, 200);
  if (r.broken) {
    std::fprintf(stderr, "passivity broken: %s\n%s%s\n", r.what.c_str(),
                 r.edges.empty() ? "every parameter in range" : "accepted out of range: ", r.edges.c_str());
    std::abort();
  }
  return 0;
}
