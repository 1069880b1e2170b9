#include "pif/io/lp_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "pif/io/atomic_file.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The line without leading and trailing white space (CR included).
std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

// A token of a line and where it starts.
struct Token {
  std::string_view text;
  size_t pos;
};

std::vector<Token> Tokens(std::string_view line) {
  std::vector<Token> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > start) out.push_back({line.substr(start, i - start), start});
  }
  return out;
}

// Parses a whole token as a double (C locale, no trailing characters).
bool ParseDouble(std::string_view s, double* v) {
  if (s.empty() || s.size() > 64) return false;
  std::string copy(s);  // from_chars for double is missing in some standard libraries
  char* end = nullptr;
  *v = std::strtod(copy.c_str(), &end);
  return end == copy.c_str() + copy.size();
}

bool IsDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Digits without leading zeros ("0" stays "0").
std::string StripZeros(std::string_view s) {
  while (s.size() > 1 && s.front() == '0') s.remove_prefix(1);
  return std::string(s);
}

// The trailing run of digits of a file stem ("image07" -> "07"), or "".
std::string_view TrailingDigits(std::string_view stem) {
  size_t i = stem.size();
  while (i > 0 && stem[i - 1] >= '0' && stem[i - 1] <= '9') --i;
  return stem.substr(i);
}

std::string At(const std::string& source, int line) {
  return source + ":" + std::to_string(line) + ": ";
}

// Parses the count line: a positive integer, extra tokens ignored.
Status ParseCount(std::string_view line, const std::string& source, int line_no, int* count) {
  const std::vector<Token> tokens = Tokens(line);
  long long n = 0;
  const std::string_view t = tokens.empty() ? std::string_view() : tokens[0].text;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), n);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size()) {
    return Status::InvalidInput(At(source, line_no) +
                                "the first line must be the light count, got '" +
                                std::string(line.substr(0, 40)) + "' (is this an .lp file?)");
  }
  if (n <= 0 || n > kLpMaxLights) {
    return Status::InvalidInput(At(source, line_no) + "light count " + std::to_string(n) +
                                " is out of range 1.." + std::to_string(kLpMaxLights));
  }
  *count = static_cast<int>(n);
  return Status::Ok();
}

// Parses one `filename x y z` line (the filename may contain spaces).
Status ParseLight(std::string_view line, const std::string& source, int line_no, LpLight* light) {
  const std::vector<Token> tokens = Tokens(line);
  if (tokens.size() < 4) {
    return Status::InvalidInput(At(source, line_no) + "expected 'filename x y z', got " +
                                std::to_string(tokens.size()) + " fields");
  }
  const size_t n = tokens.size();
  double v[3];
  for (int k = 0; k < 3; ++k) {
    const std::string_view t = tokens[n - 3 + k].text;
    if (!ParseDouble(t, &v[k]) || !std::isfinite(v[k])) {
      const bool comma = t.find(',') != std::string_view::npos;
      return Status::InvalidInput(At(source, line_no) + "light component '" + std::string(t) +
                                  "' is not a number" +
                                  (comma ? " (use '.' as the decimal separator)" : ""));
    }
  }
  light->dir_lp = Eigen::Vector3d(v[0], v[1], v[2]);
  const double norm = light->dir_lp.stableNorm();  // no overflow for huge components
  if (!(norm >= kLpMinNorm)) {
    return Status::InvalidInput(At(source, line_no) +
                                "zero-length light vector (each light needs a direction)");
  }
  light->dir_lp /= norm;
  std::string name(Trim(line.substr(0, tokens[n - 3].pos)));
  std::replace(name.begin(), name.end(), '\\', '/');
  light->name = std::move(name);
  light->line = line_no;
  return Status::Ok();
}

// Walks `rel` from `base` one component at a time, matching each case-insensitively when the exact
// name is absent. Returns an empty path when a component is missing.
fs::path FindIgnoringCase(const fs::path& base, const fs::path& rel) {
  fs::path cur = base;
  std::error_code ec;
  for (const fs::path& part : rel) {
    if (part.empty() || part == ".") continue;
    if (fs::exists(cur / part, ec)) {
      cur /= part;
      continue;
    }
    const std::string want = Lower(part.string());
    fs::path found;
    for (fs::directory_iterator it(cur, ec), end; !ec && it != end; it.increment(ec)) {
      if (Lower(it->path().filename().string()) == want) found = it->path();
    }
    if (found.empty()) return {};
    cur = found;
  }
  return fs::is_regular_file(cur, ec) ? cur : fs::path();
}

}  // namespace

Status ParseLp(std::string_view text, const std::string& source, std::vector<LpLight>* lights) {
  lights->clear();
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  int count = -1;
  int line_no = 0;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = Trim(text.substr(begin, end - begin));
    begin = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    if (count < 0) {
      const Status s = ParseCount(line, source, line_no, &count);
      if (!s.ok()) return s;
      lights->reserve(std::min(count, 4096));
      continue;
    }
    if (static_cast<int>(lights->size()) == count) {
      return Status::InvalidInput(At(source, line_no) + "more lights than the count " +
                                  std::to_string(count) + " on the first line");
    }
    LpLight light;
    const Status s = ParseLight(line, source, line_no, &light);
    if (!s.ok()) return s;
    lights->push_back(std::move(light));
  }
  if (count < 0) return Status::InvalidInput(source + ": empty .lp file (no light count)");
  if (static_cast<int>(lights->size()) != count) {
    return Status::InvalidInput(At(source, line_no) + "the first line says " +
                                std::to_string(count) + " lights but the file lists " +
                                std::to_string(lights->size()));
  }
  return Status::Ok();
}

Status ReadLp(const std::string& path, std::vector<LpLight>* lights) {
  std::string text;
  Status s = ReadFile(path, &text);
  if (!s.ok()) return s;
  return ParseLp(text, path, lights);
}

std::string FormatLp(const std::vector<LpLight>& lights) {
  std::string out = std::to_string(lights.size()) + "\n";
  char buf[128];
  for (const LpLight& l : lights) {
    std::snprintf(buf, sizeof(buf), " %.6f %.6f %.6f\n", l.dir_lp.x(), l.dir_lp.y(), l.dir_lp.z());
    out += l.name + buf;
  }
  return out;
}

Eigen::Vector3d LightDirFromLp(const Eigen::Vector3d& dir_lp) {
  const double norm = dir_lp.stableNorm();
  if (!std::isfinite(norm) || norm < kLpMinNorm) {
    throw std::invalid_argument("LightDirFromLp: zero-length or non-finite light vector");
  }
  return dir_lp / norm;  // same axes: x right, y up in the image, z towards the camera
}

Eigen::Vector3d LpFromLightDir(const Eigen::Vector3d& light_dir) {
  return LightDirFromLp(light_dir);  // the identity on axes, so its own inverse
}

Status ResolveLpImage(const std::string& dir, const LpLight& light, const std::string& lp_source,
                      std::string* path) {
  const fs::path base(dir);
  std::error_code ec;
  const fs::path written = light.name.empty() ? fs::path() : FindIgnoringCase(base, light.name);
  if (!written.empty()) {
    *path = written.string();
    return Status::Ok();
  }
  const std::string leaf = Lower(fs::path(light.name).filename().string());
  const bool index = IsDigits(leaf);
  std::vector<fs::path> by_digits;
  for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const fs::path& p = it->path();
    if (Lower(p.filename().string()) == leaf) {
      *path = p.string();
      return Status::Ok();
    }
    if (!index) continue;
    const std::string stem = p.stem().string();
    if (IsDigits(stem) && StripZeros(stem) == StripZeros(leaf)) {
      *path = p.string();
      return Status::Ok();
    }
    const std::string_view digits = TrailingDigits(stem);
    if (!digits.empty() && StripZeros(digits) == StripZeros(leaf)) by_digits.push_back(p);
  }
  if (by_digits.size() == 1) {
    *path = by_digits[0].string();
    return Status::Ok();
  }
  if (ec) return Status::NotFound("image folder '" + dir + "' cannot be read: " + ec.message());
  return Status::NotFound(At(lp_source, light.line) + "image '" + light.name + "' not found in '" +
                          dir + "'" + (by_digits.size() > 1 ? " (the index is ambiguous)" : ""));
}

}  // namespace pif
