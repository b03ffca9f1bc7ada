// Fast CSV rows: numbers formatted once, straight into a buffer, as iostream's default format
// prints them (6 significant digits, printf's %g), so a file reads the same as one written
// through `stream << x`, at a fraction of the cost (std::to_chars, no locale, no virtual calls).
#pragma once

#include <charconv>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace gaitlab {

class CsvRows {
 public:
  /// Rows go to `out` whenever the buffer holds more than `flush_bytes`, and on Flush().
  explicit CsvRows(std::ostream& out, std::size_t flush_bytes = std::size_t{1} << 20)
      : out_(out), flush_bytes_(flush_bytes) {
    buf_.reserve(flush_bytes_ + 4096);
  }
  ~CsvRows() { Flush(); }
  CsvRows(const CsvRows&) = delete;
  CsvRows& operator=(const CsvRows&) = delete;

  /// One field (a comma first, unless it opens the row).
  void Add(double x) {
    Separator();
    char tmp[32];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, x, std::chars_format::general, 6);
    buf_.append(tmp, r.ptr);
  }
  void Add(int x) {
    Separator();
    char tmp[16];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, x);
    buf_.append(tmp, r.ptr);
  }
  void Add(std::string_view text) {
    Separator();
    buf_.append(text);
  }
  void EndRow() {
    buf_.push_back('\n');
    row_open_ = false;
    if (buf_.size() > flush_bytes_) Flush();
  }
  void Flush() {
    out_.write(buf_.data(), std::streamsize(buf_.size()));
    buf_.clear();
  }

 private:
  void Separator() {
    if (row_open_) buf_.push_back(',');
    row_open_ = true;
  }
  std::ostream& out_;
  std::size_t flush_bytes_;
  std::string buf_;
  bool row_open_ = false;
};

/// The comma-separated cells of one line (no quoting: the project's CSVs have none).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  return cells;
}

}  // namespace gaitlab
