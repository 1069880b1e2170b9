#include "pif/io/header_lines.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace pif {

bool HeaderLines::NextLine(std::string_view* line) {
  if (pos_ >= bytes_.size()) return false;
  const size_t window = std::min(bytes_.size() - pos_, kHeaderMaxLine + 2);
  const size_t end = bytes_.substr(pos_, window).find('\n');
  if (end == std::string_view::npos) return false;
  std::string_view text = bytes_.substr(pos_, end);
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  if (text.size() > kHeaderMaxLine) return false;
  pos_ += end + 1;
  ++line_;
  *line = text;
  return true;
}

std::string_view HeaderLines::Take(size_t n) {
  const std::string_view out = bytes_.substr(pos_, n);
  pos_ += out.size();
  return out;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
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

bool ParseIntField(std::string_view field, int64_t lo, int64_t hi, int64_t* value) {
  if (field.empty() || field.size() > 19) return false;
  size_t i = (field[0] == '-' || field[0] == '+') ? 1 : 0;
  if (i == field.size()) return false;
  int64_t v = 0;
  for (; i < field.size(); ++i) {
    if (field[i] < '0' || field[i] > '9') return false;
    // 19 digits can pass int64's range: such a value is out of every field's range anyway.
    if (v > (std::numeric_limits<int64_t>::max() - 9) / 10) return false;
    v = v * 10 + (field[i] - '0');
  }
  if (field[0] == '-') v = -v;
  if (v < lo || v > hi) return false;
  *value = v;
  return true;
}

bool ParseFloatField(std::string_view field, double* value) {
  if (field.empty() || field.size() > 64) return false;
  const std::string copy(field);
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size() || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

std::string QuoteLine(std::string_view line) {
  std::string out = "'";
  for (size_t i = 0; i < line.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(line[i]);
    out += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  return out + (line.size() > 40 ? "...'" : "'");
}

void AppendFloat32Le(float value, std::string* out) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
}

float ReadFloat32Le(const char* bytes) {
  uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) bits |= uint32_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  float value;
  std::memcpy(&value, &bits, 4);
  return value;
}

}  // namespace pif
