#include "uvs/report/Csv.h"

#include <cstdio>
#include <stdexcept>

namespace uvs::report {

CsvTable::CsvTable(std::vector<std::string> header) : columns_(header.size()) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i) text_ += ',';
    text_ += header[i];
  }
  text_ += '\n';
}

void CsvTable::addRow(const std::vector<double>& row) {
  if (row.size() != columns_)
    throw std::invalid_argument("CsvTable::addRow: " + std::to_string(row.size()) + " values for " +
                                std::to_string(columns_) + " columns");
  char buf[32];
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i) text_ += ',';
    std::snprintf(buf, sizeof buf, "%.17g", row[i]);
    text_ += buf;
  }
  text_ += '\n';
  ++rows_;
}

}  // namespace uvs::report
