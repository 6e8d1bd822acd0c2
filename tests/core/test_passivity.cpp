// Passivity as a property (docs/fuzzing.md, "Passivity"): thousands of
// seeded random cases (tests/support/passivity_cases.hpp) through a
// Controller with fake devices. With every parameter inside its range, no
// tick outside the snap-to schemes may command a velocity against the force
// the fixture was given, above v_max, or not finite. With some parameters out
// of range, each upload or ParamSet is either refused or keeps the same
// property. tests/fuzz/fuzz_passivity.cpp runs the same cases from fuzzer
// bytes.
#include "support/passivity_cases.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

namespace {

struct RngSource {
  explicit RngSource(std::uint64_t seed) : rng(seed) {}
  std::uint32_t bits() { return static_cast<std::uint32_t>(rng.next() >> 32); }
  vf_test::Rng rng;
};

constexpr int kModes = static_cast<int>(vf::Mode::Invalid) + 1;

struct Totals {
  std::uint32_t cases = 0, uploaded = 0, started = 0, ticks_running = 0;
  std::uint32_t mode_ticks[kModes] = {};
};

// Runs `count` cases from consecutive seeds; fails on the first violation,
// naming the seed so that it can be replayed.
Totals run_cases(std::uint64_t first_seed, std::uint32_t count, bool edgy) {
  Totals t;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint64_t seed = first_seed + i;
    RngSource source(seed);
    const vf_test::CaseResult r = vf_test::run_passivity_case(source, edgy);
    ++t.cases;
    t.uploaded += r.uploaded ? 1U : 0U;
    t.started += r.started ? 1U : 0U;
    t.ticks_running += r.ticks_running;
    for (int m = 0; m < kModes; ++m) t.mode_ticks[m] += r.mode_ticks[m];
    if (r.broken) {
      const std::string message = "seed " + std::to_string(seed) + ": " + r.what +
                                  (r.edges.empty() ? std::string(" (every parameter in range)")
                                                   : " (accepted out of range: " + r.edges + ")");
      FAIL(message.c_str());
    }
  }
  return t;
}

}  // namespace

TEST_GROUP(Passivity){};

// Class (ii): the law itself (hard walls, ramps, task blends, positioning
// slow-down and smoothing, vision modes) with valid parameters.
TEST(Passivity, ValidParametersNeverOpposeThePush) {
  const Totals t = run_cases(1, 3000, false);
  // The cases must mostly reach the ticks they are about.
  CHECK_TRUE(t.uploaded > t.cases / 3);
  CHECK_TRUE(t.ticks_running > 300U * t.cases / 4);
  // Every mode the property is about was run (reached, the rarest, for
  // about a hundred ticks).
  using vf::Mode;
  for (const Mode m : {Mode::Isotropic, Mode::Target, Mode::Curve, Mode::Degenerate, Mode::Plane, Mode::Tube,
                       Mode::Cone, Mode::FineFree, Mode::FineHard, Mode::Reached}) {
    CHECK_TEXT(t.mode_ticks[static_cast<int>(m)] > 0, vf::mode_name(m));
  }
}

// Class (i): out-of-range values must be Nacked (or be harmless).
TEST(Passivity, OutOfRangeParametersAreRefusedOrHarmless) {
  const Totals t = run_cases(100001, 1500, true);
  CHECK_TRUE(t.uploaded > 0);
}
