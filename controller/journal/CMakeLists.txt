# controller/journal: the station's SQLite journal of cycles, fastenings and events.
file(GLOB journal_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_journal SOURCES ${journal_sources}
  PUBLIC fastrack_interlock fastrack_config PRIVATE SQLite::SQLite3)
# The private headers (statement.hpp, schema.hpp) stay in src/.
