// Atomic JSON and CSV output; see json_output.hpp.
#include "aqueous/io/json_output.hpp"

#include "aqueous/common/error.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace aqueous::io {
namespace fs = std::filesystem;

void write_json_atomic(const fs::path& path, const nlohmann::json& value) {
  write_text_atomic(path, value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

namespace {

std::string csv_quote(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string q = "\"";
  for (char ch : text) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

}  // namespace

CsvWriter::CsvWriter(fs::path path, std::vector<std::string> header, int precision)
    : file_(std::move(path)), header_(std::move(header)), precision_(precision) {
  if (header_.empty()) throw std::invalid_argument("CSV table '" + file_.path().string() + "' needs a header");
  stream_ = std::fopen(file_.temp_path().c_str(), "wb");
  if (!stream_) throw InputError("cannot write '" + file_.path().string() + "': " + std::strerror(errno));
  std::string line;
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (i) line += ',';
    line += csv_quote(header_[i]);
  }
  write_line(line);
}

CsvWriter::~CsvWriter() {
  if (stream_) std::fclose(stream_);  // file_ then removes the temporary
}

std::string CsvWriter::format(double value) const {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision_, value);
  return buf;
}

void CsvWriter::check_width(std::size_t n) const {
  if (n != header_.size())
    throw std::invalid_argument("CSV table '" + file_.path().string() + "': row " + std::to_string(n_rows_ + 1) +
                                " has " + std::to_string(n) + " cells, header has " +
                                std::to_string(header_.size()));
}

void CsvWriter::write_line(const std::string& line) {
  if (!stream_) throw std::logic_error("CsvWriter: '" + file_.path().string() + "' is already committed");
  if (std::fputs(line.c_str(), stream_) < 0 || std::fputc('\n', stream_) == EOF) failed_ = true;
}

void CsvWriter::add_row(std::span<const double> values) {
  check_width(values.size());
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += format(values[i]);
  }
  write_line(line);
  ++n_rows_;
}

void CsvWriter::add_row(std::span<const CsvCell> cells) {
  check_width(cells.size());
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ",";
    if (const double* x = std::get_if<double>(&cells[i]))
      line += format(*x);
    else
      line += csv_quote(std::get<std::string>(cells[i]));
  }
  write_line(line);
  ++n_rows_;
}

void CsvWriter::commit() {
  if (!stream_) throw std::logic_error("CsvWriter: '" + file_.path().string() + "' is already committed");
  const bool write_error = failed_ || std::ferror(stream_);
  const int saved_errno = errno;
  const bool close_error = std::fclose(stream_) != 0;
  stream_ = nullptr;
  if (write_error || close_error)
    throw InputError("cannot write '" + file_.path().string() + "': " +
                     std::strerror(write_error ? saved_errno : errno));
  file_.commit();
}

}  // namespace aqueous::io
