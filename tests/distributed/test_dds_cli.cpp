// Bad input to sim, node and launch: a clear message and the CLI's exit codes
// (2 invalid input, 4 a fault during the run).
#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

namespace {
void expect_error(const std::string& args, int code, const std::string& message) {
  std::string out;
  EXPECT_EQ(run_cli(args, &out), code) << args << "\n" << out;
  EXPECT_NE(out.find(message), std::string::npos) << args << "\n" << out;
}
}  // namespace

TEST(DdsCli, BadInputIsRefusedClearly) {
  const std::string d = kDoors + " --set time.duration=1";
  expect_error("node " + d + " --robot purple/4 --domain 150", 2, "group purple has robots 0-3, not '4'");
  expect_error("node " + d + " --robot green/0 --domain 150", 2, "no group named 'green'; robots: purple (0-3), orange (0-3)");
  expect_error("node " + d + " --robot purple --domain 150", 2, "expected GROUP/INDEX");
  expect_error("node " + d + " --domain 150", 2, "--robot is required");
  expect_error("launch " + d + " --transport zmq", 2, "--transport zmq: expected inproc or dds");
  expect_error("sim " + d + " --transport zmq", 2, "expected inproc or dds");
  expect_error("launch " + d + " --mode realtime", 2, "--mode: goes with --transport dds");
  expect_error("launch " + d + " --transport dds --mode fast", 2, "expected lockstep or realtime");
  expect_error("launch " + d + " --transport dds --domain 300", 2, "a DDS domain id is 0-232");
  expect_error("launch " + d + " --transport dds --dds-config /no/such.xml", 2, "--dds-config /no/such.xml: no such file");
  expect_error("launch " + d + " --transport dds --loss 1", 2, "the loss must be in [0, 1)");
  expect_error("launch " + d + " --transport dds --mode realtime --rate 0", 2, "the rate must be a positive number");
  // Options of the other mode would be ignored: refused instead.
  expect_error("launch " + d + " --transport dds --rate 4", 2, "--rate is a realtime option");
  expect_error("launch " + d + " --transport dds --mode realtime --timeout 3", 2, "--timeout is a lockstep option");
  expect_error("launch " + d + " --transport dds --kill purple/1@500", 2, "the kill time must lie within the run");
  expect_error("launch " + d + " --transport dds --kill purple/1@0.2 --kill purple/1@0.5", 2, "is killed twice");
  expect_error("node " + d + " --robot purple/01 --domain 150", 2, "not '01'");
  expect_error("launch " + d + " --transport dds --kill purple/9@0.5", 2, "group purple has robots 0-3");
  expect_error("launch " + d + " --transport dds --kill purple/1", 2, "expected GROUP/INDEX@T");
  // A sensing section runs in the nodes (test_lockstep_sensing.cpp); a bad one is refused at its key.
  const std::string bad_delay = kSrc + "/scenarios/doors_noisy.yaml --set sensing.delay=0.03";
  for (const char* cmd : {"launch", "sim"})
    expect_error(std::string(cmd) + " " + bad_delay + " --transport dds --domain 150", 2,
                 "sensing.delay: delay (0.03 s) must be a multiple of time.dt");
  expect_error("node " + bad_delay + " --robot purple/0 --domain 150", 2, "sensing.delay: delay (0.03 s) must be a multiple");
}

TEST(DdsCli, MissingPeersAreAFaultWithTheirNames) {
  // A simulator without nodes, and a node without a simulator, give up after their start timeout.
  const std::string dir = temp_dir("no_nodes");
  expect_error("sim " + kDoors + " --set time.duration=1 --transport dds --domain 151 --dds-config " + kLoopback +
                   " --start-timeout 1 --quiet --force --out " + dir,
               4, "none from purple/0, purple/1, purple/2, purple/3, orange/0");
  EXPECT_NE(read(dir + "/status.json").find("failed"), std::string::npos);
  expect_error("node " + kDoors + " --set time.duration=1 --robot orange/2 --domain 152 --dds-config " + kLoopback +
                   " --start-timeout 1",
               4, "node orange/2: no simulator on DDS domain 152");
}
