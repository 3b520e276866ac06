// A TCP port for a test's server: bind 127.0.0.1:0, read the port, release it.
#pragma once

namespace fastrack::testsupport {

/// A port on 127.0.0.1 that was free a moment ago; throws std::runtime_error.
int free_tcp_port();

} // namespace fastrack::testsupport
