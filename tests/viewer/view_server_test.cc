// The viewer end to end: the server in-process on a free loopback port with a small synthetic
// dataset, raw HTTP requests for the refusals, and (when /usr/bin/chromium exists) the page in
// headless Chromium on SwiftShader, its read-back pixels compared with RelightLinear.
#include "viewer/view_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "dataset/rti_relight.h"
#include "pif/io/image_file.h"
#include "pif/srgb.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// An 8-bit PNG read back from WebGL matches the C++ relighting to within rounding: the half-float
// maps (rel. 5e-4), fp32 shader arithmetic and the unorm8 conversion cost well under 1 code value;
// 40 dB (rms 2.6 code values) is the brief's bar, and leaves room for a different rounding mode.
constexpr double kMinBrowserPsnrDb = 40.0;
constexpr const char* kChromium = "/usr/bin/chromium";
// Chromium on a CPU-only machine: WebGL2 through ANGLE on SwiftShader, which Chromium 139+ only
// enables for WebGL when asked (--enable-unsafe-swiftshader). The DOM is dumped when the virtual
// time budget is spent; virtual time runs on while a fetch streams in, so the budget is large (it
// is fast-forwarded once the page is idle) and `timeout` bounds the run instead.
constexpr const char* kChromiumFlags =
    "--headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
    "--disable-dev-shm-usage --no-first-run --virtual-time-budget=1000000000 --dump-dom";
constexpr int kChromiumTimeoutS = 120;  // hard stop of the browser run (`timeout`)

// A dataset written to a temporary .pif: smooth random maps, RGB, lmax 3.
struct TestDataset {
  std::string path;
  ShMaps decoded;  // what the server serves (the maps after the codec)
  PifColourSpace colour_space;
};

TestDataset WriteDataset(const fs::path& dir, const std::string& name, PifColourSpace space,
                         ShBasisKind basis, const std::string& metadata) {
  ShMaps maps = testing::SmoothMaps(40, 28, 3, 3, 11, 0.0);
  maps.basis = basis;
  PifHeader header;
  header.colour_space = space;
  CodecOptions codec;
  codec.quality = 90;
  codec.peak = 1.0;  // radiance peak for the encoder's PSNR (no test basis given)
  PifDataset ds = MakePifDataset(maps, header, codec, nullptr, nullptr, nullptr);
  ds.metadata_json = metadata;
  TestDataset out{(dir / name).string(), DecodePifMaps(ds), space};
  ThrowIfError(WritePifFile(out.path, ds));
  return out;
}

// A fresh temporary folder, removed by the fixture.
fs::path MakeTempDir() {
  std::string templ = (fs::temp_directory_path() / "pif_view_test_XXXXXX").string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  return templ;
}

// Whether `answer` holds a whole response: headers and Content-Length bytes of body (none for a
// HEAD request).
bool Complete(const std::string& answer, bool head) {
  const size_t end = answer.find("\r\n\r\n");
  if (end == std::string::npos) return false;
  const size_t at = answer.find("Content-Length: ");
  if (head || at == std::string::npos || at > end) return true;
  return answer.size() - end - 4 >= std::stoull(answer.substr(at + 16));
}

// Sends raw bytes to 127.0.0.1:port and returns the answer: until the response is complete or the
// server closes (so a keep-alive connection does not wait for its timeout).
std::string RawExchange(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return "";
  }
  send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  const bool head = request.rfind("HEAD ", 0) == 0;
  std::string answer;
  char buf[65536];
  for (ssize_t n; !Complete(answer, head) && (n = recv(fd, buf, sizeof(buf), 0)) > 0;)
    answer.append(buf, n);
  close(fd);
  return answer;
}

// The status code of an HTTP answer (0 if none).
int StatusOf(const std::string& answer) {
  int code = 0;
  return std::sscanf(answer.c_str(), "HTTP/1.%*d %d", &code) == 1 ? code : 0;
}

// The body of an HTTP answer (after the blank line).
std::string BodyOf(const std::string& answer) {
  const size_t at = answer.find("\r\n\r\n");
  return at == std::string::npos ? "" : answer.substr(at + 4);
}

class ViewServerTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir(); }
  void TearDown() override {
    if (server_) server_->Stop();
    fs::remove_all(dir_);
  }

  // Loads a dataset and starts the server on a free loopback port.
  void Serve(const TestDataset& ds) {
    ViewContent content;
    const Status s = LoadViewContent(ds.path, 2, &content);
    ASSERT_TRUE(s.ok()) << s.message();
    maps_bin_ = content.maps_bin;
    server_ = std::make_unique<ViewServer>(std::move(content));
    const Status started = server_->Start(ViewServerOptions{});
    ASSERT_TRUE(started.ok()) << started.message();
  }

  // GET-like request with a Host header and Connection: close; returns the raw answer.
  std::string Request(const std::string& method, const std::string& target,
                      const std::string& extra_headers = "",
                      const std::string& host = "127.0.0.1") {
    return RawExchange(server_->port(), method + " " + target + " HTTP/1.1\r\nHost: " + host +
                                            "\r\n" + extra_headers + "Connection: close\r\n\r\n");
  }

  int Code(const std::string& method, const std::string& target,
           const std::string& extra_headers = "") {
    return StatusOf(Request(method, target, extra_headers));
  }

  fs::path dir_;
  std::unique_ptr<ViewServer> server_;
  std::string maps_bin_;
};

TEST_F(ViewServerTest, ServesThePageTheDatasetAndTheMaps) {
  Serve(WriteDataset(dir_, "a.pif", PifColourSpace::kLinearRec709, ShBasisKind::kSh, ""));
  EXPECT_EQ(server_->Url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  const std::string page = Request("GET", "/?light=dir:0,0,1&readback=1");
  EXPECT_EQ(StatusOf(page), 200);
  EXPECT_NE(page.find("<canvas id=\"image\""), std::string::npos);
  EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
  for (const char* path : {"/relight.js", "/viewer.js", "/viewer.css", "/dataset.json"})
    EXPECT_EQ(Code("GET", path), 200) << path;
  EXPECT_NE(BodyOf(Request("GET", "/dataset.json")).find("\"width\":40"), std::string::npos);
  EXPECT_EQ(BodyOf(Request("GET", "/maps.bin")), maps_bin_);
  const std::string head = Request("HEAD", "/maps.bin");
  EXPECT_EQ(StatusOf(head), 200);
  EXPECT_NE(head.find("Content-Length: " + std::to_string(maps_bin_.size())), std::string::npos);
  EXPECT_EQ(BodyOf(head), "");
  const std::string part = Request("GET", "/maps.bin", "Range: bytes=0-7\r\n");
  EXPECT_EQ(StatusOf(part), 206);
  EXPECT_EQ(BodyOf(part), "PIFVIEW1");
}

TEST_F(ViewServerTest, RefusesTraversalAbsolutePathsMethodsAndBadRanges) {
  Serve(WriteDataset(dir_, "a.pif", PifColourSpace::kLinearRec709, ShBasisKind::kSh, ""));
  for (const char* t : {"/../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/%2E%2E/a.pif",
                        "/viewer.js/../dataset.json", "/./maps.bin", "//etc/passwd",
                        "/%2fetc%2fpasswd", "/..%5c..%5ca.pif"})
    EXPECT_EQ(Code("GET", t), 400) << t;
  const std::string absolute = "http://127.0.0.1:" + std::to_string(server_->port()) + "/maps.bin";
  EXPECT_EQ(Code("GET", absolute), 400);
  EXPECT_EQ(Code("GET", "/etc/passwd"), 404);  // nothing is read from disk: just not a route
  EXPECT_EQ(Code("GET", "/a.pif"), 404);
  for (const char* m : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS"}) {
    const std::string answer = Request(m, "/dataset.json", "Content-Length: 0\r\n");
    EXPECT_EQ(StatusOf(answer), 405) << m;
    EXPECT_NE(answer.find("Allow: GET, HEAD"), std::string::npos) << m;
  }
  EXPECT_GE(Code("BREW", "/"), 400);  // not an HTTP method at all: cpp-httplib answers 400
  const std::string size = std::to_string(maps_bin_.size());
  for (const std::string& range : std::vector<std::string>{
           "bytes=0-99999999999999999999", "bytes=0-" + size, "bytes=" + size + "-",
           "bytes=0-0,1-1,2-2", "bytes=9-3", "bytes=abc", "bytes=-0"}) {
    const std::string answer = Request("GET", "/maps.bin", "Range: " + range + "\r\n");
    EXPECT_EQ(StatusOf(answer), 416) << range;
    EXPECT_EQ(BodyOf(answer).size(), 0u) << range;
  }
  std::string many = "bytes=0-0";
  while (many.size() < 4000) many += ",0-0";
  EXPECT_EQ(Code("GET", "/maps.bin", "Range: " + many + "\r\n"), 416);
  while (many.size() < 12000) many += ",0-0";  // beyond cpp-httplib's 8 KB header line
  EXPECT_EQ(Code("GET", "/maps.bin", "Range: " + many + "\r\n"), 400);
  EXPECT_EQ(StatusOf(Request("GET", "/dataset.json", "", "evil.example")), 403);  // rebinding
  EXPECT_EQ(Code("GET", "/dataset.json"), 200);  // and the server still serves
}

// ---- the browser ----

// Decodes standard base64 (whitespace skipped); empty on a bad character.
std::string Base64Decode(const std::string& text) {
  std::string out;
  int bits = 0, value = 0;
  for (char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '+') v = 62;
    if (c == '/') v = 63;
    if (c == '=' || std::isspace(static_cast<unsigned char>(c))) continue;
    if (v < 0) return "";
    value = (value << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xff));
    }
  }
  return out;
}

// The text of <pre id="ID" ...>text</pre> in a dumped DOM ("" if absent).
std::string PreText(const std::string& dom, const std::string& id) {
  const size_t at = dom.find("<pre id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const size_t open = dom.find('>', at), close = dom.find("</pre>", at);
  return open == std::string::npos || close == std::string::npos
             ? ""
             : dom.substr(open + 1, close - open - 1);
}

// Runs headless Chromium on `url` and returns the dumped DOM (stderr to `log`).
std::string DumpDom(const std::string& url, const fs::path& profile, const fs::path& log) {
  const std::string cmd = "timeout " + std::to_string(kChromiumTimeoutS) + " " + kChromium + " " +
                          kChromiumFlags + " --user-data-dir='" + profile.string() + "' '" + url +
                          "' 2>'" + log.string() + "'";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return "";
  std::string dom;
  char buf[65536];
  for (size_t n; (n = fread(buf, 1, sizeof(buf), pipe)) > 0;) dom.append(buf, n);
  pclose(pipe);
  return dom;
}

// The expected page: RelightLinear, x 2^EV, LinearToSrgb, as 8-bit RGB (row-major, top row first).
std::vector<uint8_t> ExpectedRgb8(const TestDataset& ds, const std::vector<std::string>& specs,
                                  double ev) {
  std::vector<DirectionalLight> lights;
  for (const std::string& spec : specs) {
    DirectionalLight l;
    ThrowIfError(ParseLightSpec(spec, &l));
    lights.push_back(l);
  }
  const PlanarImage lin = RelightLinear(ds.decoded, ds.colour_space, lights, 2);
  std::vector<uint8_t> out;
  const float gain = static_cast<float>(std::exp2(ev));
  for (int y = 0; y < lin.height(); ++y)
    for (int x = 0; x < lin.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = LinearToSrgb(gain * lin.at(x, y, c));
        out.push_back(static_cast<uint8_t>(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f))));
      }
  return out;
}

// PSNR (peak 255) of the RGB of an RGBA read-back against RGB bytes.
double PsnrRgb(const std::string& rgba, const std::vector<uint8_t>& rgb) {
  double se = 0;
  for (size_t p = 0; p < rgb.size() / 3; ++p)
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<uint8_t>(rgba[p * 4 + c]) - static_cast<double>(rgb[p * 3 + c]);
      se += d * d;
    }
  const double mse = se / rgb.size();
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

class ViewBrowserTest : public ViewServerTest {
 protected:
  // Opens the page with `lights` and `ev`, and checks its read-back against RelightLinear.
  void CheckReadBack(const TestDataset& ds, const std::vector<std::string>& lights, double ev,
                     std::string* dom) {
    if (!fs::exists(kChromium))
      GTEST_SKIP() << kChromium << " not installed (apt-get install chromium)";
    Serve(ds);
    std::string url = server_->Url() + "?readback=1&exposure=" + std::to_string(ev);
    for (const std::string& l : lights) url += "&light=" + l;
    const auto t0 = std::chrono::steady_clock::now();
    *dom = DumpDom(url, dir_ / "profile", dir_ / "chromium.log");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string rgba = Base64Decode(PreText(*dom, "readback"));
    const std::vector<uint8_t> want = ExpectedRgb8(ds, lights, ev);
    std::ifstream log(dir_ / "chromium.log");
    std::stringstream log_text;
    log_text << log.rdbuf();
    ASSERT_EQ(rgba.size(), want.size() / 3 * 4)
        << "page error: '" << PreText(*dom, "error") << "'\nchromium stderr:\n"
        << log_text.str().substr(0, 4000);
    const double psnr = PsnrRgb(rgba, want);
    std::cout << "browser read-back PSNR " << psnr << " dB, chromium " << seconds << " s\n";
    EXPECT_GE(psnr, kMinBrowserPsnrDb);
  }
};

TEST_F(ViewBrowserTest, LinearMapsMatchRelightLinear) {
  const TestDataset ds =
      WriteDataset(dir_, "linear.pif", PifColourSpace::kLinearRec709, ShBasisKind::kSh,
                   R"({"light_dirs": [[0, 0, 1], [0.5, 0, 0.866], [0, -0.5, 0.866]]})");
  std::string dom;
  CheckReadBack(ds, {"dir:0.3,0.2,0.9:1,0.8,0.6", "dir:-0.6,0.1,0.5:0.2,0.4,1.2"}, 0.5, &dom);
  EXPECT_EQ(dom.find("no coverage record"), std::string::npos);
  EXPECT_NE(dom.find("3 light directions"), std::string::npos);
}

TEST_F(ViewBrowserTest, SrgbHemisphereMapsMatchRelightLinear) {
  const TestDataset ds = WriteDataset(dir_, "srgb.pif", PifColourSpace::kSrgbRec709,
                                      ShBasisKind::kHemisphereSh, R"({"source": "test"})");
  std::string dom;
  CheckReadBack(ds, {"dir:0.2,-0.3,0.9", "dir:-0.5,0.5,0.6:0.5,1,0.25"}, -0.5, &dom);
  EXPECT_NE(dom.find("no coverage record"), std::string::npos);
}

}  // namespace
}  // namespace pif
