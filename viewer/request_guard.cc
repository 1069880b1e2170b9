#include "viewer/request_guard.h"

#include <cctype>
#include <string_view>

namespace pif {
namespace {

// Value of one hex digit, or -1.
int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decodes `in`; false on a malformed escape ("%", "%g1").
bool PercentDecode(std::string_view in, std::string* out) {
  out->clear();
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out->push_back(in[i]);
      continue;
    }
    const int hi = i + 1 < in.size() ? HexValue(in[i + 1]) : -1;
    const int lo = i + 2 < in.size() ? HexValue(in[i + 2]) : -1;
    if (hi < 0 || lo < 0) return false;
    out->push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return true;
}

// Whether a path (raw or decoded) is "/" followed by non-empty segments other than "." and "..",
// with no backslash and no control byte.
bool IsPlainPath(std::string_view path) {
  if (path.empty() || path[0] != '/') return false;
  for (char c : path) {
    if (c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  }
  if (path == "/") return true;
  size_t start = 1;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    const std::string_view segment = path.substr(start, end - start);
    if (segment.empty() || segment == "." || segment == "..") return false;
    start = end + 1;
  }
  return true;
}

// Parses a non-empty run of at most 18 decimal digits (no overflow in size_t).
bool ParseDigits(std::string_view s, size_t* value) {
  if (s.empty() || s.size() > 18) return false;
  size_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<size_t>(c - '0');
  }
  *value = v;
  return true;
}

}  // namespace

bool IsAllowedMethod(const std::string& method) { return method == "GET" || method == "HEAD"; }

bool IsSafeTarget(const std::string& target) {
  const std::string_view t(target);
  const size_t q = t.find('?');
  const std::string_view path = t.substr(0, q);
  for (char c : t) {
    if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) return false;
  }
  std::string decoded;
  if (!PercentDecode(path, &decoded)) return false;
  return IsPlainPath(path) && IsPlainPath(decoded);
}

bool IsLoopbackHost(const std::string& host) {
  std::string_view h(host);
  if (h.rfind("[::1]", 0) == 0) {
    h.remove_prefix(5);
  } else {
    const size_t colon = h.find(':');
    const std::string_view name = h.substr(0, colon);
    if (name != "127.0.0.1" && name != "localhost") return false;
    h.remove_prefix(name.size());
  }
  if (h.empty()) return true;
  size_t port = 0;
  return h[0] == ':' && ParseDigits(h.substr(1), &port) && port > 0 && port < 65536;
}

bool ParseSingleRange(const std::string& value, size_t size, ByteRange* range) {
  std::string_view v(value);
  if (v.size() > kMaxRangeHeaderChars || v.rfind("bytes=", 0) != 0) return false;
  v.remove_prefix(6);
  const size_t dash = v.find('-');
  if (dash == std::string_view::npos) return false;
  const std::string_view a = v.substr(0, dash), b = v.substr(dash + 1);
  size_t first = 0, last = 0;
  if (a.empty()) {  // suffix range: the last n bytes
    if (!ParseDigits(b, &last) || last == 0 || last > size) return false;
    *range = {size - last, size - 1};
    return true;
  }
  if (!ParseDigits(a, &first) || first >= size) return false;
  if (b.empty()) {
    last = size - 1;
  } else if (!ParseDigits(b, &last) || last < first || last >= size) {
    return false;
  }
  *range = {first, last};
  return true;
}

}  // namespace pif
