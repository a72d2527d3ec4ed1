// Locale-independent text helpers for the readers: whole-file loading with a
// size cap, line splitting that accepts LF, CRLF and CR, and strict number
// parsing with std::from_chars (a comma decimal is an error, not 0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift {

inline constexpr std::uint64_t kMaxInputFileBytes = 2ull << 30;  // 2 GiB.

// Reads a whole file. Fails (naming the path) when it is missing, is a
// directory, or is larger than max_bytes.
StatusOr<std::string> ReadFileToString(const std::string& path,
                                       std::uint64_t max_bytes = kMaxInputFileBytes);

// True when the text starts with a UTF-8 byte-order mark.
bool HasUtf8Bom(std::string_view text);

// Splits text into lines; "\r\n", "\n" and "\r" all end a line. A final
// line without an end is kept; a trailing empty line is not.
std::vector<std::string_view> SplitLines(std::string_view text);

// Splits on a single-character delimiter, keeping empty fields.
std::vector<std::string_view> SplitFields(std::string_view line, char delim);
// The same into *out (its storage reused: no allocation per line).
void SplitFields(std::string_view line, char delim, std::vector<std::string_view>* out);
// Splits on runs of spaces and tabs.
std::vector<std::string_view> SplitWhitespace(std::string_view line);

std::string_view Trim(std::string_view s);

// Parses the whole field as a double ("nan"/"inf" accepted as such: callers
// decide whether non-finite is allowed). Leading '+' allowed.
std::optional<double> ParseDouble(std::string_view s);
std::optional<long long> ParseInt(std::string_view s);

// Formats a double so that it reads back to exactly the same value (shortest
// round-trip form, '.' decimal).
std::string FormatDouble(double v);
// Formats with a fixed number of digits after the point, correctly rounded
// (as std::to_chars), with no "-0.000".
std::string FormatFixed(double v, int decimals);
// The same, appended to *out: no allocation per number (the BVH and CSV
// writers format millions).
void AppendFixed(std::string* out, double v, int decimals);

bool IEquals(std::string_view a, std::string_view b);
bool EndsWith(std::string_view s, std::string_view suffix);
std::string ToLower(std::string_view s);

// "1 frame", "2 frames": a count and its noun, singular for one.
std::string Count(long long n, std::string_view noun);

}  // namespace gaitlift
