// vflink param NAME=VALUE: each assignment is checked against the parameter
// table (vf/parameters.hpp) before anything is sent.
#include "param_args.hpp"

#include "vf/parameters.hpp"

#include <string>

#include <CppUTest/TestHarness.h>

using vf::protocol::ParamEntry;

namespace {

std::string problem(const std::string& a) {
  ParamEntry e;
  return vflink::parse_param_assignment(a, &e);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_GROUP(VflinkParam){};

TEST(VflinkParam, testThatAValidAssignmentBecomesItsEntry) {
  ParamEntry e;
  STRCMP_EQUAL("", vflink::parse_param_assignment("c_tau=0.3", &e).c_str());
  CHECK_EQUAL(static_cast<unsigned>(vf::ParamKey::CTau), e.param);
  CHECK_EQUAL(0.3F, e.value);
  STRCMP_EQUAL("", vflink::parse_param_assignment("v_max=-1", &e).c_str());  // infinity
  CHECK_EQUAL(-1.0F, e.value);
  STRCMP_EQUAL("", vflink::parse_param_assignment("telemetry_decimation=1000", &e).c_str());
}

TEST(VflinkParam, testThatAValueThatIsNotAWholeFiniteSingleIsRefused) {
  for (const char* bad : {"c_tau=abc", "c_tau=", "c_tau=1e39", "c_tau=0.3abc", "c_tau= 0.3", "c_tau=nan",
                          "c_tau=inf", "c_tau=1e300"}) {
    const std::string p = problem(bad);
    CHECK_TRUE_TEXT(contains(p, bad), (std::string(bad) + ": " + p).c_str());
  }
  CHECK_TRUE(contains(problem("c_tau=1e39"), "single precision"));
  CHECK_TRUE(contains(problem("c_tau=0.3abc"), "is not a number"));
}

TEST(VflinkParam, testThatAnOutOfRangeValueStatesTheTablesRange) {
  CHECK_TRUE(contains(problem("c_tau=1.5"), "c_tau must be in [0, 1]"));
  CHECK_TRUE(contains(problem("c=-0.001"), vf::param_info(vf::ParamKey::C).problem));
  CHECK_TRUE(contains(problem("telemetry_decimation=1001"), "[1, 1000]"));
  CHECK_TRUE(contains(problem("telemetry_decimation=2.5"), "integer"));
  CHECK_TRUE(contains(problem("v_max=0"), "(0, 10]"));
}

TEST(VflinkParam, testThatAnUnknownNameListsTheAllowedNames) {
  const std::string p = problem("radius=0.001");  // a fixture key, not a ParamSet one
  CHECK_TRUE_TEXT(contains(p, "unknown parameter 'radius'"), p.c_str());
  for (std::size_t i = 0; i < vf::param_count(); ++i) {
    const vf::ParamInfo& row = vf::param_at(i);
    if (row.live != vf::Live::NotSettable) CHECK_TRUE_TEXT(contains(p, row.name), row.name);
  }
  CHECK_TRUE(contains(problem("c_tau"), "is not NAME=VALUE"));
}
