#pragma once
// The checks every request of the viewer's server passes before routing: pure functions of the
// request line and headers, so each refusal is tested without a socket. The server serves only a
// fixed table of in-memory resources (nothing is read from disk), and these checks refuse anything
// that is not a plain request for one of them.

#include <cstddef>
#include <string>

namespace pif {

// Longest Range header value accepted (one "bytes=first-last" of two 19-digit numbers fits).
constexpr size_t kMaxRangeHeaderChars = 64;

// Whether `method` may be served: GET and HEAD only (the caller answers 405 otherwise).
bool IsAllowedMethod(const std::string& method);

// Whether a raw request target is a plain origin-form path: it starts with one '/', and neither it
// nor its percent-decoded form holds a "." or ".." segment, an empty segment ("//"), a backslash,
// a NUL or a control byte, or a malformed %-escape. A query ("?...") is allowed and not checked
// beyond its bytes. The caller answers 400 otherwise.
bool IsSafeTarget(const std::string& target);

// Whether a Host header names the loopback interface ("127.0.0.1", "localhost", "[::1]", with an
// optional ":port"): a loopback-only server refuses other names (DNS rebinding).
bool IsLoopbackHost(const std::string& host);

// A byte range [first, last] of a resource, inclusive.
struct ByteRange {
  size_t first = 0;
  size_t last = 0;
};

// Parses a Range header against a resource of `size` bytes: exactly one "bytes=a-b", "bytes=a-"
// or "bytes=-n" range, decimal digits only, at most kMaxRangeHeaderChars characters, inside the
// resource (a <= b < size, 0 < n <= size). False for anything else, a last byte beyond the end
// included (stricter than RFC 9110, which clamps it: cpp-httplib 0.11 would not), and the caller
// answers 416.
bool ParseSingleRange(const std::string& value, size_t size, ByteRange* range);

}  // namespace pif
