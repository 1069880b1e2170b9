// V4L2 capture through raw ioctls: negotiation, control locking, mmap streaming, frame decoding.
// Sequence and error handling follow the kernel's capture.c example and the ioctl pages
// (vidioc-qbuf, vidioc-g-ext-ctrls, func-poll); see notes/camera-io.md section 1.
#include "capture/v4l2_source.h"

#include <fcntl.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <utility>

#include "capture/yuyv.h"

namespace pif {
namespace {

constexpr uint32_t kCapture = V4L2_BUF_TYPE_VIDEO_CAPTURE;
constexpr int kMaxEintrRetries = 100;  // a signal storm longer than this is a bug, not a camera
constexpr int kMaxEagainInARow = 100;  // poll "ready" yet nothing done this often: a stall
constexpr double kExposureUnit_s = 100e-6;  // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us
constexpr double kFpsTolerance = 1e-3;      // relative fps difference reported as an adjustment

// How a pixel format's bytes become Frame values.
enum class Packing { k8Bit, k16BitLe, kYuyv, kCompressed };

// A pixel format V4l2Source knows; kFormats lists them in the default preference order.
struct FormatInfo {
  uint32_t fourcc;
  Packing packing;
  int bit_depth;      // bits per value
  const char* bayer;  // "" or the 2x2 pattern
};

constexpr FormatInfo kFormats[] = {
    {V4L2_PIX_FMT_GREY, Packing::k8Bit, 8, ""},
    {V4L2_PIX_FMT_Y16, Packing::k16BitLe, 16, ""},
    {V4L2_PIX_FMT_SRGGB8, Packing::k8Bit, 8, "RGGB"},
    {V4L2_PIX_FMT_SGRBG8, Packing::k8Bit, 8, "GRBG"},
    {V4L2_PIX_FMT_SGBRG8, Packing::k8Bit, 8, "GBRG"},
    {V4L2_PIX_FMT_SBGGR8, Packing::k8Bit, 8, "BGGR"},
    {V4L2_PIX_FMT_SRGGB10, Packing::k16BitLe, 10, "RGGB"},
    {V4L2_PIX_FMT_SGRBG10, Packing::k16BitLe, 10, "GRBG"},
    {V4L2_PIX_FMT_SGBRG10, Packing::k16BitLe, 10, "GBRG"},
    {V4L2_PIX_FMT_SBGGR10, Packing::k16BitLe, 10, "BGGR"},
    {V4L2_PIX_FMT_SRGGB12, Packing::k16BitLe, 12, "RGGB"},
    {V4L2_PIX_FMT_SGRBG12, Packing::k16BitLe, 12, "GRBG"},
    {V4L2_PIX_FMT_SGBRG12, Packing::k16BitLe, 12, "GBRG"},
    {V4L2_PIX_FMT_SBGGR12, Packing::k16BitLe, 12, "BGGR"},
    {V4L2_PIX_FMT_SRGGB16, Packing::k16BitLe, 16, "RGGB"},
    {V4L2_PIX_FMT_SGRBG16, Packing::k16BitLe, 16, "GRBG"},
    {V4L2_PIX_FMT_SGBRG16, Packing::k16BitLe, 16, "GBRG"},
    {V4L2_PIX_FMT_SBGGR16, Packing::k16BitLe, 16, "BGGR"},
    {V4L2_PIX_FMT_YUYV, Packing::kYuyv, 8, ""},
    {V4L2_PIX_FMT_MJPEG, Packing::kCompressed, 8, ""},
    {V4L2_PIX_FMT_JPEG, Packing::kCompressed, 8, ""},
};

// The entry for `fourcc`, or nullptr when V4l2Source cannot use it.
const FormatInfo* FindFormat(uint32_t fourcc) {
  for (const FormatInfo& f : kFormats) {
    if (f.fourcc == fourcc) return &f;
  }
  return nullptr;
}

// "GREY" from " GREY", "Y16" -> "Y16 " (V4L2 pads short names with spaces).
uint32_t ParseFourcc(const std::string& name) {
  std::string s = name + "    ";
  return v4l2_fourcc(s[0], s[1], s[2], s[3]);
}

// strerror of a negative errno.
std::string ErrnoText(int neg_errno) { return std::strerror(-neg_errno); }

// A fixed-size, maybe unterminated driver string.
std::string DriverString(const uint8_t* s, size_t n) {
  const char* c = reinterpret_cast<const char*>(s);
  return std::string(c, strnlen(c, n));
}

// Bytes of one packed row in `packing` (YUYV pairs pixels).
size_t RowBytes(Packing packing, int width) {
  switch (packing) {
    case Packing::k8Bit:
      return width;
    case Packing::k16BitLe:
      return 2 * static_cast<size_t>(width);
    case Packing::kYuyv:
      return 4 * static_cast<size_t>((width + 1) / 2);
    case Packing::kCompressed:
      return 0;
  }
  return 0;
}

// Bytes a frame needs in its buffer: every row at its stride except the last, which may be short.
size_t NeededBytes(Packing packing, int width, int height, int bytes_per_line) {
  if (packing == Packing::kCompressed || height <= 0) return 0;
  return static_cast<size_t>(bytes_per_line) * (height - 1) + RowBytes(packing, width);
}

// Frames per second of a frame interval (0 for an empty one).
double FpsOf(const v4l2_fract& interval_s) {
  if (interval_s.numerator == 0 || interval_s.denominator == 0) return 0.0;
  return static_cast<double>(interval_s.denominator) / interval_s.numerator;
}

// A frame interval of about 1/fps seconds, in milliframes.
v4l2_fract IntervalOf(double fps) {
  return v4l2_fract{1000, static_cast<uint32_t>(std::lround(fps * 1000.0))};
}

// "30" or "29.97".
std::string FpsText(double fps) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", std::round(fps * 100.0) / 100.0);
  return text;
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// One plane of 8-bit values.
void Unpack8(const uint8_t* src, int width, int height, int bytes_per_line, uint16_t* dst) {
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = src + static_cast<size_t>(y) * bytes_per_line;
    std::copy(row, row + width, dst + static_cast<size_t>(y) * width);
  }
}

// One plane of 16-bit little-endian values, the value in the low `bit_depth` bits.
void Unpack16(const uint8_t* src, int width, int height, int bytes_per_line, int bit_depth,
              uint16_t* dst) {
  const uint16_t mask = static_cast<uint16_t>((1u << bit_depth) - 1);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = src + static_cast<size_t>(y) * bytes_per_line;
    uint16_t* out = dst + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x) out[x] = (row[2 * x] | (row[2 * x + 1] << 8)) & mask;
  }
}

// YUYV to R, G, B planes (capture/yuyv.h).
void UnpackYuyv(const uint8_t* src, int width, int height, int bytes_per_line, uint16_t* rgb) {
  const size_t plane = static_cast<size_t>(width) * height;
  for (int y = 0; y < height; ++y)
    YuyvRowToRgb(src + static_cast<size_t>(y) * bytes_per_line, width, plane,
                 rgb + static_cast<size_t>(y) * width);
}

// One control to lock and its name in controls().
struct ControlRequest {
  uint32_t id;
  const char* name;
  int32_t value;
};

// The locking list: each auto switch right before the value it masters.
std::vector<ControlRequest> ControlsToLock(const V4l2Options& o) {
  const auto exposure =
      static_cast<int32_t>(std::max(1L, std::lround(o.exposure_s / kExposureUnit_s)));
  std::vector<ControlRequest> c = {
      {V4L2_CID_EXPOSURE_AUTO, "exposure_auto", V4L2_EXPOSURE_MANUAL},
      {V4L2_CID_EXPOSURE_ABSOLUTE, "exposure_absolute", exposure},
      {V4L2_CID_EXPOSURE_AUTO_PRIORITY, "exposure_auto_priority", 0},  // fps may not drop
      {V4L2_CID_AUTOGAIN, "autogain", 0},
      {V4L2_CID_GAIN, "gain", o.gain},
      {V4L2_CID_AUTO_WHITE_BALANCE, "white_balance_auto", 0}};
  if (o.white_balance_k) {
    c.push_back(
        {V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white_balance_temperature", *o.white_balance_k});
  }
  c.push_back({V4L2_CID_FOCUS_AUTO, "focus_auto", 0});
  if (o.focus_absolute) c.push_back({V4L2_CID_FOCUS_ABSOLUTE, "focus_absolute", *o.focus_absolute});
  c.push_back({V4L2_CID_BACKLIGHT_COMPENSATION, "backlight_compensation", 0});
  return c;
}

// The v4l2_ext_control array for `requests`.
std::vector<v4l2_ext_control> ExtControls(const std::vector<ControlRequest>& requests) {
  std::vector<v4l2_ext_control> c(requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    std::memset(&c[i], 0, sizeof(c[i]));
    c[i].id = requests[i].id;
    c[i].value = requests[i].value;
  }
  return c;
}

// Records `note` and downgrades kValid to kAdjusted.
void Adjust(V4l2Configuration* config, std::string note) {
  config->notes.push_back(std::move(note));
  if (config->status == V4l2Configuration::Validity::kValid) {
    config->status = V4l2Configuration::Validity::kAdjusted;
  }
}

// Marks `config` invalid with `note`; returns the note (the refusal).
std::string Refuse(V4l2Configuration* config, std::string note) {
  config->status = V4l2Configuration::Validity::kInvalid;
  config->notes.push_back(note);
  return note;
}

// An ioctl on the open device, retried on EINTR: 0 or -errno.
using IoctlFn = std::function<int(unsigned long request, void* arg)>;

// The fourccs VIDIOC_ENUM_FMT lists for single-planar capture.
std::vector<uint32_t> OfferedFormats(const IoctlFn& ioctl) {
  std::vector<uint32_t> offered;
  for (uint32_t i = 0;; ++i) {
    v4l2_fmtdesc d;
    std::memset(&d, 0, sizeof(d));
    d.index = i;
    d.type = kCapture;
    if (ioctl(VIDIOC_ENUM_FMT, &d) < 0) return offered;
    offered.push_back(d.pixelformat);
  }
}

// Why no offered format fits: only MJPEG, or nothing V4l2Source reads.
std::string NoFormatReason(const std::vector<uint32_t>& offered) {
  std::string names;
  bool only_mjpeg = !offered.empty();
  for (uint32_t f : offered) {
    names += (names.empty() ? "" : ", ") + FourccName(f);
    const FormatInfo* info = FindFormat(f);
    only_mjpeg = only_mjpeg && info != nullptr && info->packing == Packing::kCompressed;
  }
  if (only_mjpeg) {
    return "device offers only MJPEG (lossy, not radiometric); set allow_mjpeg to accept it";
  }
  return "no usable pixel format (device offers: " + (names.empty() ? "none" : names) +
         "; usable: GREY, Y16, Bayer 8-16 bit, YUYV)";
}

// The preferred format, else the first of kFormats offered; 0 when none fits.
uint32_t ChooseFormat(const std::vector<uint32_t>& offered, const V4l2Options& o,
                      V4l2Configuration* config) {
  auto is_offered = [&](uint32_t f) {
    return std::find(offered.begin(), offered.end(), f) != offered.end();
  };
  if (!o.pixel_format.empty()) {
    const uint32_t preferred = ParseFourcc(o.pixel_format);
    if (is_offered(preferred)) return preferred;
    Adjust(config, "pixel format " + FourccName(preferred) + " not offered");
  }
  for (const FormatInfo& f : kFormats) {
    if (f.packing == Packing::kCompressed && !o.allow_mjpeg) continue;
    if (is_offered(f.fourcc)) return f.fourcc;
  }
  return 0;
}

// Snaps v into [lo, hi] on the grid lo + k * step.
int Snap(int v, uint32_t lo, uint32_t hi, uint32_t step) {
  const long c = std::clamp<long>(v, lo, std::max(lo, hi));
  return static_cast<int>(step > 1 ? lo + (c - lo) / step * step : c);
}

// The offered size nearest the requested one (ENUM_FRAMESIZES); the request when not enumerated.
void ChooseSize(const IoctlFn& ioctl, const V4l2Options& o, uint32_t fourcc, int* width,
                int* height) {
  *width = o.width;
  *height = o.height;
  v4l2_frmsizeenum s;
  std::memset(&s, 0, sizeof(s));
  s.pixel_format = fourcc;
  if (ioctl(VIDIOC_ENUM_FRAMESIZES, &s) < 0) return;  // not enumerated: S_FMT adjusts
  if (s.type != V4L2_FRMSIZE_TYPE_DISCRETE) {
    *width = Snap(o.width, s.stepwise.min_width, s.stepwise.max_width, s.stepwise.step_width);
    *height = Snap(o.height, s.stepwise.min_height, s.stepwise.max_height, s.stepwise.step_height);
    return;
  }
  long best = -1;
  auto consider = [&]() {
    const long d =
        std::labs(long(s.discrete.width) - o.width) + std::labs(long(s.discrete.height) - o.height);
    if (best >= 0 && d >= best) return;
    best = d;
    *width = static_cast<int>(s.discrete.width);
    *height = static_cast<int>(s.discrete.height);
  };
  consider();
  for (s.index = 1; ioctl(VIDIOC_ENUM_FRAMESIZES, &s) == 0; ++s.index) consider();
}

// The offered frame interval nearest 1/fps (ENUM_FRAMEINTERVALS); about 1/fps when not listed.
v4l2_fract ChooseInterval(const IoctlFn& ioctl, const V4l2Options& o, uint32_t fourcc, int width,
                          int height) {
  v4l2_frmivalenum e;
  std::memset(&e, 0, sizeof(e));
  e.pixel_format = fourcc;
  e.width = width;
  e.height = height;
  if (ioctl(VIDIOC_ENUM_FRAMEINTERVALS, &e) < 0) return IntervalOf(o.fps);
  if (e.type != V4L2_FRMIVAL_TYPE_DISCRETE) {
    const double a = FpsOf(e.stepwise.max), b = FpsOf(e.stepwise.min);
    return IntervalOf(std::clamp(o.fps, std::min(a, b), std::max(a, b)));
  }
  v4l2_fract best = e.discrete;
  for (e.index = 1; ioctl(VIDIOC_ENUM_FRAMEINTERVALS, &e) == 0; ++e.index) {
    if (std::fabs(FpsOf(e.discrete) - o.fps) < std::fabs(FpsOf(best) - o.fps)) best = e.discrete;
  }
  return best;
}

// VIDIOC_S_FMT and what the driver made of it; a refusal line, or "" when usable.
std::string SetFormat(const IoctlFn& ioctl, const V4l2Options& o, uint32_t fourcc, int width,
                      int height, V4l2Configuration* config) {
  v4l2_format f;
  std::memset(&f, 0, sizeof(f));
  f.type = kCapture;
  f.fmt.pix.width = width;
  f.fmt.pix.height = height;
  f.fmt.pix.pixelformat = fourcc;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  const int r = ioctl(VIDIOC_S_FMT, &f);
  if (r < 0) return Refuse(config, "VIDIOC_S_FMT " + FourccName(fourcc) + ": " + ErrnoText(r));
  const FormatInfo* got = FindFormat(f.fmt.pix.pixelformat);
  if (got == nullptr || (got->packing == Packing::kCompressed && !o.allow_mjpeg)) {
    return Refuse(config, "driver replaced " + FourccName(fourcc) + " by unusable " +
                              FourccName(f.fmt.pix.pixelformat));
  }
  if (got->fourcc != fourcc) {
    Adjust(config, "driver replaced " + FourccName(fourcc) + " by " + FourccName(got->fourcc));
  }
  config->fourcc = got->fourcc;
  config->width = static_cast<int>(f.fmt.pix.width);
  config->height = static_cast<int>(f.fmt.pix.height);
  if (config->width != width || config->height != height) {
    Adjust(config, "driver set size " + SizeText(config->width, config->height) + " (asked " +
                       SizeText(width, height) + ")");
  }
  // Buggy-driver paranoia (capture.c): stride and size at least their packed minimums.
  const size_t row = RowBytes(got->packing, config->width);
  config->bytes_per_line = static_cast<int>(std::max<size_t>(f.fmt.pix.bytesperline, row));
  config->size_image = static_cast<int>(
      std::max<size_t>(f.fmt.pix.sizeimage, size_t(config->bytes_per_line) * config->height));
  return "";
}

// VIDIOC_S_PARM with `interval_s`; the granted rate in config->fps (0 when not settable).
void SetFrameRate(const IoctlFn& ioctl, const V4l2Options& o, v4l2_fract interval_s,
                  V4l2Configuration* config) {
  v4l2_streamparm p;
  std::memset(&p, 0, sizeof(p));
  p.type = kCapture;
  p.parm.capture.timeperframe = interval_s;
  const int r = ioctl(VIDIOC_S_PARM, &p);
  if (r < 0) {
    Adjust(config, "frame rate not settable (VIDIOC_S_PARM: " + ErrnoText(r) + ")");
    return;
  }
  config->fps = FpsOf(p.parm.capture.timeperframe);
  if (config->fps == 0.0) config->fps = FpsOf(interval_s);
  if (std::fabs(config->fps - o.fps) > kFpsTolerance * o.fps) {
    Adjust(config, "frame rate " + FpsText(o.fps) + " fps not offered; using " +
                       FpsText(config->fps) + " fps");
  }
}

// Notes a control the device rejected with EINVAL (absent, or the value not in its menu).
void NoteMissing(V4l2Configuration* config, const ControlRequest& c) {
  Adjust(config, std::string("control ") + c.name + " not locked (absent or value refused)");
}

// One VIDIOC_S_EXT_CTRLS or G_EXT_CTRLS of `c`: 0 or -errno, the failing index in *error_idx.
int ExtCtrls(const IoctlFn& ioctl, unsigned long request, std::vector<v4l2_ext_control>* c,
             uint32_t* error_idx) {
  v4l2_ext_controls cs;
  std::memset(&cs, 0, sizeof(cs));
  cs.which = V4L2_CTRL_WHICH_CUR_VAL;
  cs.count = static_cast<uint32_t>(c->size());
  cs.controls = c->data();
  const int r = ioctl(request, &cs);
  *error_idx = cs.error_idx;
  return r;
}

// A failed lock: -errno and the control's name (error 0: all set).
struct LockFailure {
  int error = 0;
  std::string control;
};

// Sets each control alone, in order (when the driver cannot say which one failed).
LockFailure SetOneByOne(const IoctlFn& ioctl, std::vector<ControlRequest>* requests,
                        V4l2Configuration* config) {
  for (size_t i = 0; i < requests->size();) {
    std::vector<v4l2_ext_control> one = ExtControls({(*requests)[i]});
    uint32_t idx = 0;
    const int r = ExtCtrls(ioctl, VIDIOC_S_EXT_CTRLS, &one, &idx);
    if (r == 0) {
      ++i;
    } else if (r == -EINVAL) {
      NoteMissing(config, (*requests)[i]);
      requests->erase(requests->begin() + i);
    } else {
      return {r, (*requests)[i].name};
    }
  }
  return {};
}

// Sets `requests` in one VIDIOC_S_EXT_CTRLS (masters before their values), dropping and noting
// each control the driver rejects with EINVAL; *requests keeps the controls that were set.
LockFailure SetControls(const IoctlFn& ioctl, std::vector<ControlRequest>* requests,
                        V4l2Configuration* config) {
  while (!requests->empty()) {
    std::vector<v4l2_ext_control> c = ExtControls(*requests);
    uint32_t idx = 0;
    const int r = ExtCtrls(ioctl, VIDIOC_S_EXT_CTRLS, &c, &idx);
    if (r == 0) return {};
    if (r == -EINVAL && idx < c.size()) {
      NoteMissing(config, (*requests)[idx]);
      requests->erase(requests->begin() + idx);
    } else if (r == -EINVAL) {
      return SetOneByOne(ioctl, requests, config);
    } else {
      return {r, idx < c.size() ? (*requests)[idx].name : "a control"};
    }
  }
  return {};
}

// Reads `requests` back (VIDIOC_G_EXT_CTRLS) into *values, noting values the driver changed.
void ReadBack(const IoctlFn& ioctl, const std::vector<ControlRequest>& requests,
              V4l2Configuration* config, std::map<std::string, std::string>* values) {
  for (const ControlRequest& want : requests) {
    std::vector<v4l2_ext_control> c = ExtControls({want});
    uint32_t idx = 0;
    const int r = ExtCtrls(ioctl, VIDIOC_G_EXT_CTRLS, &c, &idx);
    if (r < 0) {
      Adjust(config, std::string("control ") + want.name + " not read back: " + ErrnoText(r));
      continue;
    }
    (*values)[want.name] = std::to_string(c[0].value);
    if (c[0].value != want.value) {
      Adjust(config, std::string("control ") + want.name + ": asked " + std::to_string(want.value) +
                         ", device reports " + std::to_string(c[0].value));
    }
  }
}

}  // namespace

std::string FourccName(uint32_t fourcc) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((fourcc >> (8 * i)) & 0xff);
  return s;
}

bool V4l2Options::Check(std::string* why) const {
  auto fail = [why](const char* rule) {
    if (why != nullptr) *why = rule;
    return false;
  };
  if (device.empty()) return fail("device must name a device node, e.g. /dev/video0");
  if (width <= 0 || height <= 0) return fail("width and height must be positive (pixels)");
  if (!(fps > 0.0) || !std::isfinite(fps)) return fail("fps must be positive");
  if (!(exposure_s >= kExposureUnit_s)) return fail("exposure_s must be at least 0.0001 (100 us)");
  if (exposure_s > 1.0 / fps) return fail("exposure_s must not exceed the frame interval 1/fps");
  if (gain < 0) return fail("gain must be >= 0");
  if (white_balance_k && *white_balance_k <= 0) return fail("white_balance_k must be positive");
  if (focus_absolute && *focus_absolute < 0) return fail("focus_absolute must be >= 0");
  if (buffer_count < 2 || buffer_count > 32) return fail("buffer_count must be in [2, 32]");
  if (poll_timeout_ms <= 0) return fail("poll_timeout_ms must be positive");
  if (max_consecutive_errors < 0) return fail("max_consecutive_errors must be >= 0");
  if (pixel_format.size() > 4) return fail("pixel_format must be a fourcc of at most 4 characters");
  if (!pixel_format.empty()) {
    const FormatInfo* f = FindFormat(ParseFourcc(pixel_format));
    if (f == nullptr) return fail("pixel_format must be GREY, Y16, a Bayer fourcc or YUYV");
    if (f->packing == Packing::kCompressed && !allow_mjpeg) {
      return fail("pixel_format MJPG needs allow_mjpeg (lossy, not radiometric)");
    }
  }
  return true;
}

V4l2Source::V4l2Source(V4l2Options options, V4l2Io* io) : options_(std::move(options)), io_(io) {}

V4l2Source::~V4l2Source() { Stop(); }

int V4l2Source::Xioctl(unsigned long request, void* arg) {
  int r = -EINTR;
  for (int i = 0; i < kMaxEintrRetries && r == -EINTR; ++i) r = io_->Ioctl(fd_.get(), request, arg);
  return r;
}

int V4l2Source::PollOnce() {
  int r = -EINTR;
  for (int i = 0; i < kMaxEintrRetries && r == -EINTR; ++i) {
    r = io_->Poll(fd_.get(), options_.poll_timeout_ms);
  }
  return r;
}

Status V4l2Source::Fail(const std::string& what) const {
  return Status::DeviceError("v4l2 " + options_.device + ": " + what);
}

Status V4l2Source::Open() {
  if (fd_.valid()) return Status::Ok();
  std::string why;
  if (!options_.Check(&why)) return Status::InvalidInput("v4l2 options: " + why);
  const int fd = io_->Open(options_.device, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd == -ENOENT) return Status::NotFound("no camera at " + options_.device);
  if (fd == -EACCES) return Fail("permission denied (add the user to the 'video' group)");
  if (fd < 0) return Fail("cannot open: " + ErrnoText(fd));
  fd_ = V4l2Fd(io_, fd);
  config_ = V4l2Configuration();
  config_.status = V4l2Configuration::Validity::kValid;
  controls_.clear();
  Status s = QueryCapabilities();
  if (s.ok()) s = Negotiate();
  if (s.ok()) s = LockControls();
  if (!s.ok()) fd_.Reset();
  return s;
}

Status V4l2Source::QueryCapabilities() {
  v4l2_capability cap;
  std::memset(&cap, 0, sizeof(cap));
  const int r = Xioctl(VIDIOC_QUERYCAP, &cap);
  if (r < 0) {
    return Fail(Refuse(&config_, "not a V4L2 device (VIDIOC_QUERYCAP: " + ErrnoText(r) + ")"));
  }
  config_.driver = DriverString(cap.driver, sizeof(cap.driver));
  config_.card = DriverString(cap.card, sizeof(cap.card));
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  const std::string who = config_.driver + " '" + config_.card + "'";
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)) {
    return Fail(Refuse(&config_, who + " is a multi-planar capture node (CSI/ISP): use libcamera"));
  }
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%08x", caps);
    return Fail(Refuse(&config_, who + " is not a video capture device (device caps " + hex + ")"));
  }
  if (!(caps & V4L2_CAP_STREAMING)) {
    return Fail(Refuse(&config_, who + " does not support streaming I/O (V4L2_CAP_STREAMING)"));
  }
  return Status::Ok();
}

Status V4l2Source::Negotiate() {
  const IoctlFn ioctl = [this](unsigned long request, void* arg) { return Xioctl(request, arg); };
  const std::vector<uint32_t> offered = OfferedFormats(ioctl);
  const uint32_t fourcc = ChooseFormat(offered, options_, &config_);
  if (fourcc == 0) return Fail(Refuse(&config_, NoFormatReason(offered)));
  if (FindFormat(fourcc)->packing == Packing::kCompressed) {
    Adjust(&config_, "MJPEG accepted (allow_mjpeg): lossy, not radiometric, frames not decoded");
  }
  int width = 0, height = 0;
  ChooseSize(ioctl, options_, fourcc, &width, &height);
  if (width != options_.width || height != options_.height) {
    Adjust(&config_, "size " + SizeText(options_.width, options_.height) + " not offered in " +
                         FourccName(fourcc) + "; using " + SizeText(width, height));
  }
  const v4l2_fract interval_s = ChooseInterval(ioctl, options_, fourcc, width, height);
  const std::string refusal = SetFormat(ioctl, options_, fourcc, width, height, &config_);
  if (!refusal.empty()) return Fail(refusal);
  SetFrameRate(ioctl, options_, interval_s, &config_);
  return Status::Ok();
}

Status V4l2Source::LockControls() {
  const IoctlFn ioctl = [this](unsigned long request, void* arg) { return Xioctl(request, arg); };
  std::vector<ControlRequest> requests = ControlsToLock(options_);
  const LockFailure failure = SetControls(ioctl, &requests, &config_);
  if (failure.error == -ENODEV) return Fail("camera unplugged while locking controls");
  if (failure.error != 0) {
    return Fail("locking control " + failure.control + " failed: " + ErrnoText(failure.error));
  }
  ReadBack(ioctl, requests, &config_, &controls_);
  const auto it = controls_.find("exposure_absolute");
  exposure_s_ = it == controls_.end() ? 0.0 : std::atoi(it->second.c_str()) * kExposureUnit_s;
  if (it == controls_.end()) Adjust(&config_, "exposure unknown: frames carry exposure_s = 0");
  return Status::Ok();
}

Status V4l2Source::Start() {
  if (streaming_) return Status::Ok();
  if (ended_) return Fail("camera unplugged; reopen it with a new source");
  Status s = Open();
  if (s.ok()) s = MapBuffers();
  for (uint32_t i = 0; s.ok() && i < buffers_.size(); ++i) s = QueueBuffer(i);
  if (s.ok()) {
    uint32_t type = kCapture;
    const int r = Xioctl(VIDIOC_STREAMON, &type);
    if (r < 0) s = Fail("VIDIOC_STREAMON failed: " + ErrnoText(r));
  }
  if (!s.ok()) {
    Stop();
    return s;
  }
  streaming_ = true;
  return Status::Ok();
}

Status V4l2Source::MapBuffers() {
  v4l2_requestbuffers rb;
  std::memset(&rb, 0, sizeof(rb));
  rb.count = static_cast<uint32_t>(options_.buffer_count);
  rb.type = kCapture;
  rb.memory = V4L2_MEMORY_MMAP;
  int r = Xioctl(VIDIOC_REQBUFS, &rb);
  if (r < 0) return Fail("VIDIOC_REQBUFS failed: " + ErrnoText(r));
  if (rb.count < 2) return Fail("driver granted " + std::to_string(rb.count) + " buffers (need 2)");
  const Packing packing = FindFormat(config_.fourcc)->packing;
  const size_t needed = NeededBytes(packing, config_.width, config_.height, config_.bytes_per_line);
  for (uint32_t i = 0; i < rb.count; ++i) {
    v4l2_buffer b;
    std::memset(&b, 0, sizeof(b));
    b.type = kCapture;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    r = Xioctl(VIDIOC_QUERYBUF, &b);
    if (r < 0) return Fail("VIDIOC_QUERYBUF failed: " + ErrnoText(r));
    if (b.length < needed)
      return Fail("buffer of " + std::to_string(b.length) + " bytes too small");
    void* data = io_->Mmap(b.length, fd_.get(), static_cast<off_t>(b.m.offset));
    if (data == nullptr)
      return Fail("mmap of buffer " + std::to_string(i) + ": " + ErrnoText(-errno));
    buffers_.push_back({data, b.length});
  }
  return Status::Ok();
}

Status V4l2Source::QueueBuffer(uint32_t index) {
  v4l2_buffer b;
  std::memset(&b, 0, sizeof(b));
  b.type = kCapture;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  const int r = Xioctl(VIDIOC_QBUF, &b);
  if (r == -ENODEV) return Unplugged();
  if (r < 0) return Fail("VIDIOC_QBUF failed: " + ErrnoText(r));
  return Status::Ok();
}

void V4l2Source::Stop() {
  if (streaming_) {
    uint32_t type = kCapture;
    Xioctl(VIDIOC_STREAMOFF, &type);  // errors (ENODEV after an unplug) change nothing here
    streaming_ = false;
  }
  for (const Buffer& b : buffers_) io_->Munmap(b.data, b.length);
  if (!buffers_.empty() && fd_.valid()) {
    v4l2_requestbuffers rb;
    std::memset(&rb, 0, sizeof(rb));
    rb.type = kCapture;
    rb.memory = V4L2_MEMORY_MMAP;
    Xioctl(VIDIOC_REQBUFS, &rb);  // count 0 frees the driver's buffers
  }
  buffers_.clear();
  fd_.Reset();
}

Status V4l2Source::Unplugged() {
  ended_ = true;
  Stop();
  return Fail("camera unplugged (ENODEV); the stream has ended");
}

Status V4l2Source::CountError(const std::string& what) {
  if (++consecutive_errors_ <= options_.max_consecutive_errors) return Status::Ok();
  return Fail(std::to_string(consecutive_errors_) + " " + what + " in a row (more than " +
              "max_consecutive_errors " + std::to_string(options_.max_consecutive_errors) + ")");
}

Status V4l2Source::Next(Frame* frame, bool* end_of_stream) {
  *end_of_stream = false;
  if (ended_) {
    *end_of_stream = true;
    return Status::Ok();
  }
  Status s = Start();
  if (!s.ok()) return s;
  for (int eagain = 0;;) {
    const int r = PollOnce();
    if (r == 0) {
      return Fail("camera stalled: no frame in " + std::to_string(options_.poll_timeout_ms) +
                  " ms");
    }
    if (r == -ENODEV) return Unplugged();
    if (r < 0) return Fail("poll failed: " + ErrnoText(r));
    switch (DequeueOnce(frame, &s)) {
      case Dequeued::kFrame:
        return Status::Ok();
      case Dequeued::kFailed:
        return s;
      case Dequeued::kAgain:
        if (++eagain > kMaxEagainInARow) return Fail("camera stalled: poll ready, no buffer done");
        break;
      case Dequeued::kRetry:
        eagain = 0;
        break;
    }
  }
}

V4l2Source::Dequeued V4l2Source::DequeueOnce(Frame* frame, Status* status) {
  v4l2_buffer b;
  std::memset(&b, 0, sizeof(b));
  b.type = kCapture;
  b.memory = V4L2_MEMORY_MMAP;
  const int r = Xioctl(VIDIOC_DQBUF, &b);
  if (r == -EAGAIN) return Dequeued::kAgain;
  if (r == -ENODEV) {
    *status = Unplugged();
    return Dequeued::kFailed;
  }
  if (r == -EIO) {  // videobuf2 dequeues nothing with EIO: poll again, a bounded number of times
    ++io_errors_;
    *status = CountError("EIO errors from VIDIOC_DQBUF");
    return status->ok() ? Dequeued::kRetry : Dequeued::kFailed;
  }
  if (r < 0 || b.index >= buffers_.size()) {
    *status = Fail("VIDIOC_DQBUF failed: " + (r < 0 ? ErrnoText(r) : "bad buffer index"));
    return Dequeued::kFailed;
  }
  TrackSequence(b.sequence);
  const Packing packing = FindFormat(config_.fourcc)->packing;
  if ((b.flags & V4L2_BUF_FLAG_ERROR) ||
      b.bytesused < NeededBytes(packing, config_.width, config_.height, config_.bytes_per_line)) {
    ++error_frames_;  // corrupt or short: re-queue and skip ("recoverable" per vidioc-qbuf)
    *status = QueueBuffer(b.index);
    if (status->ok()) *status = CountError("corrupt frames (V4L2_BUF_FLAG_ERROR or short)");
    return status->ok() ? Dequeued::kRetry : Dequeued::kFailed;
  }
  *status = Convert(b, frame);
  const Status requeued = QueueBuffer(b.index);
  if (status->ok()) *status = requeued;
  if (!status->ok()) return Dequeued::kFailed;
  consecutive_errors_ = 0;
  return Dequeued::kFrame;
}

void V4l2Source::TrackSequence(uint32_t sequence) {
  if (!have_sequence_) {
    have_sequence_ = true;
    last_sequence_ = sequence;
    return;
  }
  uint32_t step = sequence - last_sequence_;     // unsigned: survives the 32-bit wrap
  if (step == 0 || step > (1u << 31)) step = 1;  // a driver without sequence numbers, or a reset
  frames_lost_ += step - 1;
  index_ += step;
  last_sequence_ = sequence;
}

Status V4l2Source::Convert(const v4l2_buffer& b, Frame* frame) {
  const FormatInfo& f = *FindFormat(config_.fourcc);
  if (f.packing == Packing::kCompressed) {
    return Status::InvalidInput("v4l2 " + options_.device +
                                ": MJPEG frames are not decoded; choose GREY, Y16, Bayer or YUYV");
  }
  const double t_s = b.timestamp.tv_sec + b.timestamp.tv_usec * 1e-6;
  if (!have_first_frame_) first_timestamp_s_ = t_s;
  have_first_frame_ = true;
  frame->width = config_.width;
  frame->height = config_.height;
  frame->channels = f.packing == Packing::kYuyv ? 3 : 1;
  frame->bit_depth = f.bit_depth;
  frame->bayer = f.bayer;
  frame->pixels.resize(frame->channels * frame->plane_size());
  const auto* src = static_cast<const uint8_t*>(buffers_[b.index].data);
  const int w = config_.width, h = config_.height, stride = config_.bytes_per_line;
  uint16_t* dst = frame->pixels.data();
  if (f.packing == Packing::k8Bit) Unpack8(src, w, h, stride, dst);
  if (f.packing == Packing::k16BitLe) Unpack16(src, w, h, stride, f.bit_depth, dst);
  if (f.packing == Packing::kYuyv) UnpackYuyv(src, w, h, stride, dst);
  frame->index = index_;
  frame->timestamp_s = t_s - first_timestamp_s_;
  frame->exposure_s = exposure_s_;
  frame->metadata = {{"v4l2.sequence", std::to_string(b.sequence)},
                     {"v4l2.fourcc", FourccName(f.fourcc)}};
  return Status::Ok();
}

std::string V4l2Source::Describe() const {
  std::string s = "v4l2 " + options_.device;
  if (config_.width == 0) return s + " (not opened)";
  s += ": " + config_.driver + " '" + config_.card + "', " + FourccName(config_.fourcc) + " " +
       SizeText(config_.width, config_.height);
  return s + (config_.fps > 0.0 ? " @ " + FpsText(config_.fps) + " fps" : " @ unknown fps");
}

}  // namespace pif
