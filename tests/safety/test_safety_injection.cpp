// The fault injectors (host_sim/faults) on their own, and every fault
// scenario of host_sim/scenarios/faults run in process against its pass
// criteria.
#include "toml_reader.hpp"
#include "vfsim/faults/scenario.hpp"

#include "fakes/fake_encoders.hpp"
#include "fakes/fake_force_adc.hpp"
#include "fakes/fake_serial_port.hpp"
#include "support/frames.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <filesystem>
#include <string>

using namespace vfsim::faults;

TEST_GROUP(SafetyInjection){};

TEST(SafetyInjection, testThatChannelModesDoWhatTheySay) {
  vf_test::FakeForceAdc inner;
  FaultyForceAdc adc(inner, 7);
  std::int32_t codes[8];
  auto read_with = [&](std::int32_t value) {
    inner.set_code(0, value);
    return adc.read(codes);
  };
  ChannelFault f;
  f.start_tick = 2;
  f.mode = ChannelMode::Stuck;
  adc.set_fault(f);
  CHECK_EQUAL(0, read_with(10));
  CHECK_EQUAL(10, codes[0]);
  CHECK_EQUAL(0, read_with(11));
  CHECK_EQUAL(0, read_with(12));
  CHECK_EQUAL(11, codes[0]);  // stuck at the last good sample, and no status bit
  f.mode = ChannelMode::Off;
  f.start_tick = 0;
  adc.set_fault(f);
  CHECK_EQUAL(vf::hal::kForceTimeout, read_with(13));
  CHECK_EQUAL(0, codes[0]);
  f.mode = ChannelMode::Delayed;
  f.delay_ticks = 3;
  adc.set_fault(f);
  for (std::int32_t v = 100; v < 110; ++v) (void)read_with(v);
  CHECK_EQUAL(106, codes[0]);  // the sample of 3 reads ago
  f.mode = ChannelMode::NoiseBurst;
  f.noise_amplitude = 50;
  f.burst_ticks = 5;
  adc.set_fault(f);
  int changed = 0;
  for (int k = 0; k < 20; ++k) {
    (void)read_with(1000);
    if (codes[0] != 1000) ++changed;
    CHECK_TRUE(codes[0] >= 950 && codes[0] <= 1050);
  }
  CHECK_TRUE(changed >= 3 && changed <= 6);  // only during the burst
  f.mode = ChannelMode::Intermittent;
  f.dropout_probability = 0.5;
  adc.set_fault(f);
  int off = 0;
  for (int k = 0; k < 1000; ++k) off += read_with(1) == vf::hal::kForceTimeout ? 1 : 0;
  CHECK_TRUE(off > 400 && off < 600);
  vf_test::FakeEncoders enc_inner;
  FaultyEncoders enc(enc_inner, 3);
  f.mode = ChannelMode::Garbage;
  enc.set_fault(f);
  std::uint32_t counts[3];
  std::uint32_t distinct = 0, last = 0;
  for (int k = 0; k < 20; ++k) {
    (void)enc.read(counts);
    distinct += counts[0] != last ? 1U : 0U;
    last = counts[0];
  }
  CHECK_TRUE(distinct >= 19);
}

TEST(SafetyInjection, testThatLinkFaultsDropFlipTruncateDuplicateAndReorder) {
  vf_test::Bytes stream;
  for (std::uint16_t i = 0; i < 200; ++i) {
    vf::protocol::Command c;
    c.command = 1;
    vf_test::append_frame(stream, c, i);
  }
  auto decoded_with = [&](const LinkFaultConfig& config, LinkFaultCounters* counters) {
    LinkFaults faults(config, 11);
    std::vector<std::uint8_t> out;
    faults.process(stream.data(), stream.size(), out);
    if (counters != nullptr) *counters = faults.counters();
    vf::protocol::FrameDecoder d;
    std::vector<std::uint16_t> sequences;
    for (const auto& f : vf_test::decode_all(d, out.data(), out.size())) sequences.push_back(f.sequence);
    return sequences;
  };
  CHECK_EQUAL(200U, decoded_with({}, nullptr).size());  // no faults: everything arrives
  LinkFaultCounters n;
  LinkFaultConfig dup;
  dup.duplicate_frame = 0.2;
  const auto d = decoded_with(dup, &n);
  CHECK_EQUAL(200U + n.duplicated, d.size());
  CHECK_TRUE(n.duplicated > 10);
  LinkFaultConfig reorder;
  reorder.reorder_frame = 0.2;
  const auto r = decoded_with(reorder, &n);
  CHECK_EQUAL(200U, r.size());
  CHECK_FALSE(std::is_sorted(r.begin(), r.end()));
  LinkFaultConfig cut;
  cut.truncate_frame = 0.2;
  const std::size_t after_cuts = decoded_with(cut, &n).size();
  CHECK_TRUE(n.truncated > 10);
  CHECK_TRUE(after_cuts <= 200U - n.truncated + 1);  // a cut frame may merge with the next, never decode
  LinkFaultConfig flips;
  flips.flip_bit = 0.01;
  flips.drop_byte = 0.005;
  flips.burst_start = 0.005;
  const auto f = decoded_with(flips, &n);
  CHECK_TRUE(f.size() < 200U);
  CHECK_TRUE(n.flipped > 0);
  CHECK_TRUE(n.dropped > 0);
  CHECK_TRUE(n.bursts > 0);
}

TEST(SafetyInjection, testThatTheFaultySerialPortFiltersWhatTheControllerReceives) {
  vf_test::FakeSerialPort inner;
  LinkFaultConfig config;
  config.drop_byte = 1.0;
  FaultySerialPort port(inner, config, 1);
  const std::uint8_t bytes[4] = {1, 2, 3, 0};
  CHECK_TRUE(inner.push_rx(bytes, sizeof bytes));
  std::uint8_t got[8];
  CHECK_EQUAL(0U, port.read(got, sizeof got));
  CHECK_EQUAL(4U, port.faults().counters().dropped);
  CHECK_EQUAL(4U, port.write(bytes, sizeof bytes));  // outgoing bytes untouched
  CHECK_EQUAL(4U, inner.tx_size());
}

TEST(SafetyInjection, testThatEveryFaultScenarioPassesInProcess) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(VFSIM_FAULT_SCENARIO_DIR)) {
    if (e.path().extension() == ".toml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  CHECK_TRUE(files.size() >= 10);
  for (const std::string& file : files) {
    const FaultScenario s = load_fault_scenario(file);
    const FaultRunResult r = run_fault_scenario(s);
    std::string why = s.name;
    for (const std::string& f : r.failures) why += "; " + f;
    CHECK_TEXT(r.passed, why.c_str());
  }
}

TEST(SafetyInjection, testThatABadScenarioFileNamesTheKey) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/bad_fault_scenario.toml";
  FILE* f = std::fopen(path.c_str(), "w");
  CHECK_TRUE(f != nullptr);
  std::fputs("[scenario]\nname = \"x\"\ndescription = \"y\"\nduration_s = 1\n[fault]\nchannel = \"radio\"\nstart_s = 0.1\n[expect]\n", f);
  std::fclose(f);
  try {
    (void)load_fault_scenario(path);
    FAIL("no error");
  } catch (const vfsim::ConfigError& e) {
    const std::string what = e.what();
    CHECK_TRUE(what.find("channel") != std::string::npos);
    CHECK_TRUE(what.find("bad_fault_scenario.toml") != std::string::npos);
  }
}
