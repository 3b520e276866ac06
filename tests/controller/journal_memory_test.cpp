// stationd's resident size over a shift: the journal's SQLite page cache is
// bounded, so writing a long shift's events does not grow the process.
#include <fastrack/journal/journal.hpp>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace fastrack {
namespace {

TEST(ControllerJournalMemory, PageCacheStaysBoundedAsTheJournalGrows) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("controller-journal-memory-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    journal::Journal journal(dir / "journal.db");
    const std::int64_t cycle = journal.start_cycle("soak", {"B1", "B2"}, 1);
    const std::string message(160, 'x'); // a typical event line
    for (int i = 0; i < 8000; ++i) {
      journal.record_event(journal::EventRecord{cycle, 1000 + i, "Blocked", "B2", "B1", message});
    }
    const auto file_bytes = std::filesystem::file_size(dir / "journal.db") +
                            std::filesystem::file_size(dir / "journal.db-wal");
    const sqlite3_int64 used = sqlite3_memory_used();
    // The file has grown past SQLite's default 2 MiB page cache; the journal's cap is 256 KiB.
    EXPECT_GT(file_bytes, 1'500'000u);
    EXPECT_LT(used, 900'000) << "SQLite holds " << used << " bytes for a " << file_bytes
                             << "-byte journal";
  }
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace fastrack
