// A small CSV table reader shared by the tracks and joints readers: header
// names, numeric cells with missing markers, and error messages that name
// the file, line and column.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift::io {

class CsvTable {
 public:
  // Parses the header; splits rows lazily. Fails on a BOM-only file, an empty
  // file, duplicate column names or a missing header. The table keeps the
  // text (moved in, not copied, when the caller passes it on).
  static StatusOr<CsvTable> Parse(std::string text, const std::string& name);

  const std::vector<std::string>& header() const { return header_; }
  size_t num_rows() const { return rows_.size(); }
  // Index of a column, or -1.
  int Column(std::string_view name) const;
  // The 1-based line number of data row r in the file.
  size_t LineOf(size_t r) const { return row_lines_[r]; }
  const std::string& name() const { return name_; }

  // Splits row r into cells; fails when it has the wrong number of cells.
  Status Cells(size_t r, std::vector<std::string_view>* cells) const;

  // Reads cell c of the row as a number. Returns nullopt for a missing cell
  // (empty or "nan"); an error for text that is not a number or is infinite.
  StatusOr<std::optional<double>> Number(const std::vector<std::string_view>& cells, size_t r, int c) const;

  Status Error(size_t r, int c, const std::string& what) const;

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::vector<std::string_view> rows_;
  std::vector<size_t> row_lines_;
  std::shared_ptr<const std::string> text_;
};

}  // namespace gaitlift::io
