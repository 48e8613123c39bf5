#pragma once
// Summaries (JSON) and tables (CSV), written atomically (atomic_file.hpp).
#include "aqueous/io/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace aqueous::io {

/// Writes `value` pretty-printed (2-space indent, trailing newline) to `path`
/// atomically. Non-finite numbers become null (JSON has no NaN); invalid UTF-8
/// in strings is replaced by U+FFFD.
/// @throws InputError naming the path if it cannot be written.
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& value);

/// One CSV cell: a number (printed with CsvWriter's precision) or text.
using CsvCell = std::variant<double, std::string>;

/// A CSV table: header row, then rows of numbers (or mixed cells), published at
/// path() on commit(). Rows stream to a temporary file; destroying the writer
/// without commit() leaves no file and any previous table untouched.
///
/// Numbers are printed with "%.<precision>g" (default 10 significant digits),
/// non-finite values as "nan", "inf", "-inf" (read by numpy and pandas). Text
/// cells containing a comma, quote or newline are quoted per RFC 4180.
class CsvWriter {
public:
  /// @throws InputError naming the path if the temporary cannot be created;
  ///         std::invalid_argument if the header is empty.
  CsvWriter(std::filesystem::path path, std::vector<std::string> header, int precision = 10);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  const std::filesystem::path& path() const { return file_.path(); }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t n_rows() const { return n_rows_; }

  /// Appends a row. @throws std::invalid_argument if its size differs from the header's.
  void add_row(std::span<const double> values);
  void add_row(std::initializer_list<double> values) { add_row(std::span<const double>(values.begin(), values.size())); }
  void add_row(std::span<const CsvCell> cells);
  void add_row(std::initializer_list<CsvCell> cells) { add_row(std::span<const CsvCell>(cells.begin(), cells.size())); }

  /// Closes the file and renames it onto path().
  /// @throws InputError naming the path on a write error.
  void commit();

  /// A number as the table prints it.
  std::string format(double value) const;

private:
  void write_line(const std::string& line);
  void check_width(std::size_t n) const;

  AtomicFile file_;
  std::vector<std::string> header_;
  int precision_;
  std::FILE* stream_ = nullptr;  // open on file_.temp_path() until commit
  bool failed_ = false;          // a write error happened
  std::size_t n_rows_ = 0;
};

}  // namespace aqueous::io
