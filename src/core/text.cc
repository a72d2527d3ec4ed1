#include "gaitlift/core/text.h"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sys/stat.h>

namespace gaitlift {

StatusOr<std::string> ReadFileToString(const std::string& path, std::uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return IoError(path + ": cannot open (no such file)");
  if (S_ISDIR(st.st_mode)) return IoError(path + ": is a folder, expected a file");
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    return InvalidArgument(path + ": file is " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                           std::to_string(max_bytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open for reading");
  std::string data;
  data.resize(static_cast<size_t>(st.st_size));
  if (!data.empty() && !in.read(data.data(), static_cast<std::streamsize>(data.size()))) {
    return IoError(path + ": read failed");
  }
  return data;
}

bool HasUtf8Bom(std::string_view text) { return text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF"; }

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      lines.push_back(text.substr(start, i - start));
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      start = i + 1;
    }
  }
  if (start < text.size()) lines.push_back(text.substr(start));
  return lines;
}

std::vector<std::string_view> SplitFields(std::string_view line, char delim) {
  std::vector<std::string_view> out;
  SplitFields(line, delim, &out);
  return out;
}

void SplitFields(std::string_view line, char delim, std::vector<std::string_view>* out) {
  out->clear();
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == delim) {
      out->push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return std::nullopt;
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> ParseInt(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  std::array<char, 64> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec != std::errc()) return "nan";
  return std::string(buf.data(), ptr);
}

void AppendFixed(std::string* out, double v, int decimals) {
  if (std::isnan(v)) {
    *out += "nan";
    return;
  }
  // Fast path: v * 10^decimals rounded to an integer, then its digits. The
  // product's rounding error is at most half an ulp, so the integer is the
  // correctly rounded one unless the product lies within a few ulps of a
  // half; those cases (and large or odd inputs) go to std::to_chars, which
  // rounds the exact binary value.
  static constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (decimals >= 0 && decimals <= 9) {
    const double x = std::abs(v) * kPow10[decimals];
    if (x < 1e15) {
      const double whole = std::floor(x), frac = x - whole;  // Both exact below 2^52.
      if (std::abs(frac - 0.5) > x * 0x1p-50) {  // Four ulps of x or more.
        const auto n = static_cast<std::uint64_t>(whole) + (frac > 0.5 ? 1u : 0u);
        char buf[32];
        char* end = buf + sizeof buf;
        char* p = end;
        std::uint64_t q = n;
        for (int d = 0; d < decimals; ++d) {
          *--p = static_cast<char>('0' + q % 10);
          q /= 10;
        }
        if (decimals > 0) *--p = '.';
        do {
          *--p = static_cast<char>('0' + q % 10);
          q /= 10;
        } while (q != 0);
        if (std::signbit(v) && n != 0) *--p = '-';
        out->append(p, end);
        return;
      }
    }
  }
  std::array<char, 128> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  if (ec != std::errc()) {
    *out += FormatDouble(v);
    return;
  }
  const std::string_view s(buf.data(), static_cast<size_t>(ptr - buf.data()));
  const bool negative_zero = s[0] == '-' && s.find_first_not_of("-0.") == std::string_view::npos;
  out->append(negative_zero ? s.substr(1) : s);
}

std::string FormatFixed(double v, int decimals) {
  std::string out;
  AppendFixed(&out, v, decimals);
  return out;
}

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string Count(long long n, std::string_view noun) {
  std::string out = std::to_string(n) + " " + std::string(noun);
  if (n != 1 && n != -1) out += "s";
  return out;
}

}  // namespace gaitlift
