// stationd's real-time request (issue 12): SCHED_FIFO for the calling thread, said in one
// line whether granted or not (a warning, never a failure), and normal_priority() for the
// threads that must not inherit it (the journal writer).
#include <fastrack/controller/realtime.hpp>

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <thread>

namespace fastrack::controller {
namespace {

int policy_of_this_thread() {
  int policy = -1;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  return policy;
}

TEST(Realtime, PriorityZeroAsksForNothing) {
  const RealtimeOutcome out = request_realtime(0);
  EXPECT_FALSE(out.scheduled);
  EXPECT_FALSE(out.locked);
  EXPECT_NE(out.text.find("normal scheduling"), std::string::npos) << out.text;
  EXPECT_EQ(policy_of_this_thread(), SCHED_OTHER);
}

TEST(Realtime, SaysWhatItGotAndLaterThreadsCanDropIt) {
  // Run on a thread of its own, so the test process keeps its scheduling.
  RealtimeOutcome out;
  int policy_after = -1;
  int child_policy = -1;
  int child_after_drop = -1;
  std::thread([&] {
    out = request_realtime(5);
    policy_after = policy_of_this_thread();
    std::thread([&] {
      child_policy = policy_of_this_thread(); // inherited
      normal_priority();
      child_after_drop = policy_of_this_thread();
    }).join();
    normal_priority();
  }).join();
  EXPECT_NE(out.text.find("SCHED_FIFO 5"), std::string::npos) << out.text;
  if (out.scheduled) {
    EXPECT_NE(out.text.find("granted"), std::string::npos) << out.text;
    EXPECT_EQ(policy_after, SCHED_FIFO);
    EXPECT_EQ(child_policy, SCHED_FIFO) << "threads started afterwards inherit the policy";
  } else {
    EXPECT_NE(out.text.find("NOT granted"), std::string::npos) << out.text;
    EXPECT_NE(out.text.find("warning"), std::string::npos) << out.text;
    EXPECT_EQ(policy_after, SCHED_OTHER);
  }
  EXPECT_EQ(child_after_drop, SCHED_OTHER);
}

} // namespace
} // namespace fastrack::controller
