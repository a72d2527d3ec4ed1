#include "csv_table.h"

#include <cmath>
#include <memory>
#include <set>
#include <utility>

#include "gaitlift/core/text.h"
#include "gaitlift/io/tracks_csv.h"

namespace gaitlift::io {

StatusOr<CsvTable> CsvTable::Parse(std::string text, const std::string& name) {
  CsvTable t;
  t.name_ = name;
  if (HasUtf8Bom(text)) text.erase(0, 3);
  auto owned = std::make_shared<std::string>(std::move(text));
  t.text_ = owned;
  std::vector<std::string_view> lines = SplitLines(*owned);
  size_t first = 0;
  while (first < lines.size() && Trim(lines[first]).empty()) ++first;
  if (first == lines.size()) return InvalidArgument(name + ": file is empty; expected a header row such as frame,time,LHip_x,...");
  const std::vector<std::string_view> head = SplitFields(lines[first], ',');
  std::set<std::string> seen;
  for (size_t c = 0; c < head.size(); ++c) {
    std::string h(Trim(head[c]));
    if (h.size() >= 2 && h.front() == '"' && h.back() == '"') h = h.substr(1, h.size() - 2);
    if (h.empty()) {
      return InvalidArgument(name + ": line " + std::to_string(first + 1) + ": column " + std::to_string(c + 1) +
                             " of the header is empty; every column needs a name");
    }
    if (!seen.insert(h).second) {
      return InvalidArgument(name + ": line " + std::to_string(first + 1) + ": column '" + h +
                             "' appears twice in the header; each column once");
    }
    t.header_.push_back(h);
  }
  for (size_t i = first + 1; i < lines.size(); ++i) {
    if (Trim(lines[i]).empty()) continue;
    if (t.rows_.size() >= kMaxFrames) {
      return InvalidArgument(name + ": more than " + std::to_string(kMaxFrames) + " rows; split the file");
    }
    t.rows_.push_back(lines[i]);
    t.row_lines_.push_back(i + 1);
  }
  return t;
}

int CsvTable::Column(std::string_view n) const {
  for (size_t c = 0; c < header_.size(); ++c) {
    if (header_[c] == n) return static_cast<int>(c);
  }
  return -1;
}

Status CsvTable::Error(size_t r, int c, const std::string& what) const {
  std::string where = name_ + ": line " + std::to_string(LineOf(r));
  if (c >= 0) where += ", column " + header_[c];
  return InvalidArgument(where + ": " + what);
}

Status CsvTable::Cells(size_t r, std::vector<std::string_view>* cells) const {
  SplitFields(rows_[r], ',', cells);
  if (cells->size() != header_.size()) {
    return Error(r, -1,
                 "has " + std::to_string(cells->size()) + " cells, expected " + std::to_string(header_.size()) +
                     " as in the header (a comma decimal such as 0,5 also splits a cell; use 0.5)");
  }
  return Status::Ok();
}

StatusOr<std::optional<double>> CsvTable::Number(const std::vector<std::string_view>& cells, size_t r,
                                                 int c) const {
  const std::string_view s = Trim(cells[c]);
  if (s.empty() || IEquals(s, "nan")) return std::optional<double>();
  const std::optional<double> v = ParseDouble(s);
  if (!v) return Error(r, c, "'" + std::string(s) + "' is not a number (expected e.g. 412.5, or empty when missing)");
  if (!std::isfinite(*v)) return Error(r, c, "'" + std::string(s) + "' is not finite; leave the cell empty when missing");
  return std::optional<double>(*v);
}

}  // namespace gaitlift::io
