// Shared helpers of the config tests: file access, a valid base station to
// mutate, line look-up, and a temporary directory that cleans up after itself.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace fastrack::config::test {

std::filesystem::path stations_dir(); ///< config/stations in the source tree
std::filesystem::path broad_dir();    ///< shared/data/broad
std::string read_text(const std::filesystem::path& file);
void write_text(const std::filesystem::path& file, std::string_view text);

/// A complete, valid station using every section (holder, modbus, a sphere
/// and a cylinder bolt, sequence), laid out one key per line.
extern const std::string kBaseStation;

/// 1-based number of the first line containing `needle`, 0 if none.
int line_containing(std::string_view text, std::string_view needle);
/// `text` with the first `from` replaced by `to`; aborts the test if absent.
std::string replaced(std::string text, std::string_view from, std::string_view to);
/// The ConfigError parse_station throws, or nothing when it accepts the text.
std::optional<ConfigError> parse_error(std::string_view text, const std::string& name);

using testsupport::TempDir;

} // namespace fastrack::config::test
