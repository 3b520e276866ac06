// kill -9 in the middle of a cycle loses no committed result: a child process
// records fastenings and reports each one after record_fastening() returned;
// the parent SIGKILLs it mid-stream, reopens the journal and finds every
// acknowledged result, and the open cycle resumes at the first bolt not OK.
#include "journal_fixture.hpp"

#include <csignal>
#include <cstdint>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fastrack::journal::testing {
namespace {

constexpr int kSequenceLength = 100000; // more than the child can write before the kill

/// Kills and reaps the child however the test ends.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

bool read_all(int fd, void* buf, std::size_t n) {
  auto* p = static_cast<char*>(buf);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r <= 0) {
      return false;
    }
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

[[noreturn]] void child_main(const std::filesystem::path& path, int out) {
  try {
    Journal j(path);
    std::vector<std::string> sequence;
    sequence.reserve(kSequenceLength);
    for (int i = 0; i < kSequenceLength; ++i) {
      sequence.push_back("B" + std::to_string(i + 1));
    }
    const std::int64_t cycle = j.start_cycle("kill-test", sequence, 1);
    if (::write(out, &cycle, sizeof cycle) != static_cast<ssize_t>(sizeof cycle)) {
      ::_exit(3);
    }
    for (std::int32_t i = 0; i < kSequenceLength; ++i) {
      // Every third bolt needs a second attempt: a NOK row, then the OK one.
      if (i % 3 == 2) {
        j.record_fastening(make_fastening(cycle, i, false, 1));
        j.record_event({cycle, i, "FasteningResult", "", "", "NOK"});
      }
      j.record_fastening(make_fastening(cycle, i, true, i % 3 == 2 ? 2 : 1));
      if (::write(out, &i, sizeof i) != static_cast<ssize_t>(sizeof i)) {
        ::_exit(4);
      }
    }
  } catch (...) {
    ::_exit(2);
  }
  ::_exit(0);
}

class JournalKill : public JournalTest, public ::testing::WithParamInterface<int> {};

TEST_P(JournalKill, LosesNoAcknowledgedResult) {
  const int kill_after = GetParam();
  const auto path = dir / "journal.db";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  Child child;
  child.pid = ::fork();
  ASSERT_GE(child.pid, 0);
  if (child.pid == 0) {
    ::close(fds[0]);
    child_main(path, fds[1]);
  }
  ::close(fds[1]);
  std::int64_t cycle = 0;
  ASSERT_TRUE(read_all(fds[0], &cycle, sizeof cycle));
  std::int32_t acknowledged = -1;
  for (int n = 0; n < kill_after; ++n) {
    std::int32_t i = 0;
    ASSERT_TRUE(read_all(fds[0], &i, sizeof i)) << "child stopped after " << n;
    ASSERT_EQ(i, acknowledged + 1);
    acknowledged = i;
  }
  // The child goes on writing: the kill lands somewhere in a later commit.
  ASSERT_EQ(::kill(child.pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child.pid, &status, 0), child.pid);
  child.pid = -1;
  ::close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the child ended by itself (status " << status << ")";

  Journal j(path);
  const auto open = j.open_cycle();
  ASSERT_TRUE(open.has_value());
  EXPECT_EQ(open->cycle.id, cycle);
  EXPECT_EQ(open->cycle.station, "kill-test");
  ASSERT_EQ(open->cycle.sequence.size(), static_cast<std::size_t>(kSequenceLength));
  // Every acknowledged result is there, intact.
  const auto positions = open->ok_positions();
  ASSERT_GE(positions.size(), static_cast<std::size_t>(acknowledged + 1));
  for (std::int32_t i = 0; i <= acknowledged; ++i) {
    ASSERT_EQ(positions[static_cast<std::size_t>(i)], i);
    EXPECT_EQ(open->ok[static_cast<std::size_t>(i)],
              make_fastening(cycle, i, true, i % 3 == 2 ? 2 : 1));
  }
  // The child may have gone further than we read; whatever it committed is a
  // gap-free run from the first bolt, and the cycle resumes right after it.
  for (std::size_t i = 0; i < positions.size(); ++i) {
    ASSERT_EQ(positions[i], static_cast<int>(i));
  }
  EXPECT_EQ(open->resume_position(), static_cast<int>(positions.size()));
  // The journal still takes writes after the crash.
  j.record_fastening(make_fastening(cycle, open->resume_position(), true));
  EXPECT_EQ(j.open_cycle()->resume_position(), open->resume_position() + 1);
}

INSTANTIATE_TEST_SUITE_P(AfterSomeResults, JournalKill, ::testing::Values(1, 7, 25));

} // namespace
} // namespace fastrack::journal::testing
