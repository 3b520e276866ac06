# controller/realtime: the scheduling of stationd's threads (SCHED_FIFO for the event loop,
# SCHED_OTHER for every thread off the enable path), shared by the daemon, the plant
# publisher and the HMI server.
find_package(Threads REQUIRED)
fastrack_library(fastrack_realtime SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/realtime.cpp
  PUBLIC Threads::Threads)
