#pragma once
// Aligned plain-text tables for people (the default --format table).
#include <ostream>
#include <string>
#include <vector>

namespace wncs::cli::render {

class Table {
 public:
  explicit Table(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  /// Columns are right-aligned except the first; a rule separates the header.
  void print(std::ostream& os) const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

/// Fixed, locale-independent number formatting shared by table and CSV writers ("%.*g").
std::string num(double v, int significant = 6);

/// CSV writer: one header line then rows; fields with commas or quotes are quoted.
void print_csv(std::ostream& os, const std::vector<std::string>& headers,
               const std::vector<std::vector<std::string>>& rows);

}  // namespace wncs::cli::render
