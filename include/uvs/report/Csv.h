#pragma once
/// \file Csv.h
/// CSV tables with a header row, numbers at full round-trip precision.

#include <string>
#include <vector>

namespace uvs::report {

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);
  /// Appends one row. \throws std::invalid_argument if its size differs from the header's.
  void addRow(const std::vector<double>& row);
  std::size_t rows() const { return rows_; }
  const std::string& text() const { return text_; }

 private:
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::string text_;
};

}  // namespace uvs::report
