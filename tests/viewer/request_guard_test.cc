#include "viewer/request_guard.h"

#include <gtest/gtest.h>

namespace pif {
namespace {

TEST(RequestGuard, MethodsOtherThanGetAndHeadAreRefused) {
  EXPECT_TRUE(IsAllowedMethod("GET"));
  EXPECT_TRUE(IsAllowedMethod("HEAD"));
  for (const char* m : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "CONNECT", "get", ""})
    EXPECT_FALSE(IsAllowedMethod(m)) << m;
}

TEST(RequestGuard, PlainTargetsPass) {
  for (const char* t : {"/", "/maps.bin", "/viewer.js", "/?light=dir:0.1,0.2,0.9:1,1,1&readback=1",
                        "/a%20b", "/dataset.json?x=../y"})
    EXPECT_TRUE(IsSafeTarget(t)) << t;
}

TEST(RequestGuard, TraversalAndAbsolutePathsAreRefused) {
  for (const char* t : {"/..",
                        "/../etc/passwd",
                        "/viewer.js/../dataset.json",
                        "/./maps.bin",
                        "/%2e%2e/etc/passwd",
                        "/%2E%2E/%2e%2E/etc/passwd",
                        "/.%2e/x",
                        "//etc/passwd",
                        "/%2fetc/passwd",
                        "/a//b",
                        "/..%5c..%5cwindows",
                        "/a\\b",
                        "http://127.0.0.1:8080/maps.bin",
                        "etc/passwd",
                        "C:/Windows",
                        "",
                        "/%",
                        "/%2",
                        "/%zz",
                        "/%00",
                        "/a b",
                        "/a\tb"})
    EXPECT_FALSE(IsSafeTarget(t)) << t;
}

TEST(RequestGuard, LoopbackHosts) {
  for (const char* h : {"127.0.0.1", "127.0.0.1:8080", "localhost", "localhost:1", "[::1]:8080"})
    EXPECT_TRUE(IsLoopbackHost(h)) << h;
  for (const char* h : {"", "evil.example", "127.0.0.1.evil.example", "localhost:", "localhost:x",
                        "127.0.0.1:99999", "[::2]:80", "localhost.:80"})
    EXPECT_FALSE(IsLoopbackHost(h)) << h;
}

TEST(RequestGuard, OneRangeInsideTheResource) {
  ByteRange r;
  ASSERT_TRUE(ParseSingleRange("bytes=0-7", 100, &r));
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(r.last, 7u);
  ASSERT_TRUE(ParseSingleRange("bytes=90-", 100, &r));
  EXPECT_EQ(r.first, 90u);
  EXPECT_EQ(r.last, 99u);
  ASSERT_TRUE(ParseSingleRange("bytes=-10", 100, &r));
  EXPECT_EQ(r.first, 90u);
  EXPECT_EQ(r.last, 99u);
  ASSERT_TRUE(ParseSingleRange("bytes=99-99", 100, &r));
}

TEST(RequestGuard, HugeOrMalformedRangesAreRefused) {
  ByteRange r;
  const std::string many = "bytes=" + std::string(40, '0') + "-1";
  for (const std::string& v :
       {std::string("bytes=0-100"), std::string("bytes=100-"), std::string("bytes=-101"),
        std::string("bytes=-0"), std::string("bytes=5-2"), std::string("bytes=0-1,2-3"),
        std::string("bytes=0-99999999999999999999"), std::string("bytes=abc"),
        std::string("bytes= 0-1"), std::string("items=0-1"), std::string("bytes=-"),
        std::string("bytes=0x1-2"), std::string("bytes=+1-2"), many})
    EXPECT_FALSE(ParseSingleRange(v, 100, &r)) << v;
  EXPECT_FALSE(ParseSingleRange("bytes=0-", 0, &r));  // nothing to serve from an empty resource
}

}  // namespace
}  // namespace pif
