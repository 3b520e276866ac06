#include <fastrack/controller/realtime.hpp>

#include <cerrno>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace fastrack::controller {

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

} // namespace

RealtimeOutcome request_realtime(int priority) {
  RealtimeOutcome out;
  if (priority <= 0) {
    out.text = "realtime: not asked for (realtime_priority = 0): normal scheduling";
    return out;
  }
  sched_param param{};
  param.sched_priority = priority;
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param);
  out.scheduled = rc == 0;
  out.text = "realtime: SCHED_FIFO " + std::to_string(priority) +
             (out.scheduled ? " granted"
                            : std::string(" NOT granted (") + std::strerror(rc) +
                                  "; warning: the event loop runs at normal priority)");
  if (kAddressSanitizer) {
    // The sanitizer's shadow memory is terabytes of reserved address space: locking it
    // is neither possible nor wanted in a test build.
    out.text += "; memory lock skipped (AddressSanitizer build)";
    return out;
  }
  // MCL_ONFAULT: pages are locked as they are touched, not all populated now (mlock(2)).
  out.locked = ::mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0;
  out.text += out.locked ? "; memory locked"
                         : std::string("; memory NOT locked (") + std::strerror(errno) +
                               "; warning: page faults may stall the loop)";
  return out;
}

void normal_priority() {
  sched_param param{};
  param.sched_priority = 0;
  ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &param);
}

} // namespace fastrack::controller
