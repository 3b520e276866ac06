// `fastrack toolsim` as a program: control lines on stdin, clean exit on SIGINT / SIGTERM,
// clear errors for bad options.
#include "child_process.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <iterator>
#include <sys/wait.h>

namespace fastrack::toolsim {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::TempDir;

std::string fastrack() {
  return std::string(FASTRACK_BINARY_DIR) + "/tools/fastrack";
}

void expect_clean_exit_on(int sig) {
  TempDir dir;
  ChildProcess sim({fastrack(), "toolsim", "--listen", "tcp://127.0.0.1:0"},
                   dir.path() / "err.txt");
  const auto line = sim.read_line(20s);
  ASSERT_TRUE(line);
  EXPECT_EQ(line->rfind("toolsim: listening tcp://127.0.0.1:", 0), 0U) << *line;
  sim.write_line("status");
  const auto status = sim.read_line(10s);
  ASSERT_TRUE(status);
  EXPECT_NE(status->find("\"enabled\":false"), std::string::npos) << *status;
  sim.write_line("attempt sideways");
  EXPECT_NE(sim.read_line(10s).value_or("").find("\"error\""), std::string::npos);
  sim.signal(sig);
  const auto exit = sim.wait(10s);
  ASSERT_TRUE(exit);
  EXPECT_TRUE(WIFEXITED(*exit));
  EXPECT_EQ(WEXITSTATUS(*exit), 0);
}

TEST(ToolsimCli, SigtermEndsCleanly) {
  expect_clean_exit_on(SIGTERM);
}
TEST(ToolsimCli, SigintEndsCleanly) {
  expect_clean_exit_on(SIGINT);
}

TEST(ToolsimCli, BadListenEndpointIsAnErrorNamingTheOffset) {
  TempDir dir;
  ChildProcess sim({fastrack(), "toolsim", "--listen", "rtu:/dev/ttyS1?parity=Q"},
                   dir.path() / "err.txt");
  const auto exit = sim.wait(20s);
  ASSERT_TRUE(exit);
  EXPECT_EQ(WEXITSTATUS(*exit), 1);
  std::ifstream err(dir.path() / "err.txt");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("at offset 22: parity \"Q\" is not N, E or O"), std::string::npos) << text;
}

} // namespace
} // namespace fastrack::toolsim
