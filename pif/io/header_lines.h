#pragma once
// A cursor over a file held in memory whose ASCII header lines precede binary data (the `.rti` and
// `.ptm` files): bounded lines, strict numbers, and the binary rest. Never reads past the end.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pif {

// Longest header line the RTI/PTM readers accept (bytes, without the line end).
constexpr size_t kHeaderMaxLine = 4096;

// Reads header lines, then hands out the binary rest.
class HeaderLines {
 public:
  explicit HeaderLines(std::string_view bytes) : bytes_(bytes) {}

  // The next line without its "\n" or "\r\n" end. False at the end of the data, or if no line end
  // comes within kHeaderMaxLine bytes.
  bool NextLine(std::string_view* line);
  // Whether the next byte is `c` (false at the end).
  bool PeekIs(char c) const { return pos_ < bytes_.size() && bytes_[pos_] == c; }
  // Bytes not consumed yet.
  size_t remaining() const { return bytes_.size() - pos_; }
  // Consumes `n` bytes (n <= remaining()) and returns them.
  std::string_view Take(size_t n);
  // 1-based number of the line NextLine returned last.
  int line_number() const { return line_; }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
  int line_ = 0;
};

// Splits a line at spaces and tabs.
std::vector<std::string_view> SplitFields(std::string_view line);

// Parses a whole field as a base-10 integer in [lo, hi].
bool ParseIntField(std::string_view field, int64_t lo, int64_t hi, int64_t* value);

// Parses a whole field as a finite floating-point number (C locale).
bool ParseFloatField(std::string_view field, double* value);

// A line quoted for an error message: at most 40 printable characters.
std::string QuoteLine(std::string_view line);

// Appends a float as 4 little-endian bytes (IEEE 754 binary32).
void AppendFloat32Le(float value, std::string* out);

// Reads 4 little-endian bytes as a float.
float ReadFloat32Le(const char* bytes);

}  // namespace pif
