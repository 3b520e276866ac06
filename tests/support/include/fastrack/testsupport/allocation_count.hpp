// Heap allocations counted by a replacement of the global operator new, for the tests
// that prove "no heap allocation per sample / per update" (architecture.md,
// "Performance shape"). Replacing operator new is per program, so the replacement is
// not in fastrack_test_support: a test executable lists ${FASTRACK_COUNTING_ALLOCATOR}
// among its SOURCES.
#pragma once

namespace fastrack::testsupport {

/// Calls of operator new / new[] since the program started.
long allocations();

} // namespace fastrack::testsupport
