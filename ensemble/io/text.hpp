#pragma once
/// Text output without fixed-size buffers: printf-style formatting into a std::string, CSV
/// fields (RFC 4180 quoting) and numbers that are empty in CSV and null in JSON when undefined
/// (NaN: an interval from one realisation).
#include <nlohmann/json.hpp>

#include <string>

namespace sdem {

/// printf into a string of whatever length the result needs.
std::string format_text(const char* format, ...) __attribute__((format(printf, 1, 2)));
/// A CSV field: quoted (with doubled quotes inside) when it holds a comma, quote or line break.
std::string csv_field(const std::string& text);
/// A number with 10 significant digits; "" when it is NaN (undefined).
std::string csv_number(double value);
/// A JSON number, or null when it is not finite.
nlohmann::json json_number(double value);
/// Writes `bytes` to `path` whole or not at all: into `path.part`, then renamed into place; the
/// part file is removed on failure (RunFailure naming the file and the OS error).
void write_file_whole(const std::string& path, const std::string& bytes);
/// The whole of a regular file of at most `limit` bytes, reading no more than limit + 1 of it:
/// InputError naming the path, what it is (`what`: "a study file") and the limit for anything
/// else (a directory, a FIFO, a device such as /dev/zero, a larger file) or a file that cannot
/// be opened. Nothing waits: a FIFO is refused before it is opened.
std::string read_file_bounded(const std::string& path, std::size_t limit, const std::string& what);

}  // namespace sdem
