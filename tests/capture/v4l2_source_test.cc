// V4l2Source against a scripted fake device (a V4l2Io answering from a script, buffers in heap
// memory). These tests check our reaction to the kernel's documented behaviour (vidioc-qbuf,
// vidioc-g-ext-ctrls, func-poll), not a kernel. One hardware test runs on /dev/video0 if present.
#include "capture/v4l2_source.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <functional>

namespace pif {
namespace {

constexpr off_t kOffsetStep = 4096;  // fake mmap offset of buffer i: i * kOffsetStep

// A pixel format the fake offers, with its discrete sizes and frame rates.
struct FakeFormat {
  uint32_t fourcc;
  std::vector<std::pair<int, int>> sizes;  // pixels
  std::vector<int> fps;                    // frames per second (intervals 1/fps)
};

// One scripted answer to Poll or DQBUF, served in order.
struct Event {
  enum Kind { kFrame, kPollTimeout, kPollEintr, kDqErrno } kind = kFrame;
  int error = 0;               // kDqErrno: the errno DQBUF returns
  std::vector<uint8_t> bytes;  // kFrame: buffer contents (bytesused = size)
  uint32_t sequence = 0;
  double timestamp_s = 0.0;
  uint32_t flags = 0;
};

// Bytes per packed row of the fake's formats.
size_t PackedRow(uint32_t fourcc, int width) {
  if (fourcc == V4L2_PIX_FMT_GREY || fourcc == V4L2_PIX_FMT_SRGGB8) return width;
  return 2 * static_cast<size_t>(width);
}

// A V4L2 device answering from a script, recording what the source asked.
class FakeDevice : public V4l2Io {
 public:
  // The script.
  bool exists = true;
  uint32_t caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<FakeFormat> formats;
  int pad_bytes = 0;                     // bytesperline = packed row + pad_bytes
  std::map<uint32_t, int32_t> controls;  // present controls -> current value
  std::map<uint32_t, int32_t> clamp_to;  // controls the driver adjusts -> value it keeps
  bool error_idx_unknown = false;        // S_EXT_CTRLS failures report error_idx = count
  std::map<unsigned long, int> eintr;    // request -> EINTR answers before it succeeds
  std::deque<Event> events;

  // What happened.
  std::vector<std::pair<uint32_t, int32_t>> set_log;  // S_EXT_CTRLS writes, in order
  std::vector<size_t> set_call_sizes;                 // controls per successful S_EXT_CTRLS
  std::vector<int> poll_timeouts_ms;
  int open_fds = 0, mapped = 0, unmapped = 0, poll_calls = 0;
  bool streaming = false, unplugged = false;

  int Open(const std::string& path, int flags) override {
    if (!exists) return -ENOENT;
    ++open_fds;
    return 3;
  }
  int Close(int fd) override {
    --open_fds;
    return 0;
  }
  void* Mmap(size_t length, int fd, off_t offset) override {
    const size_t i = offset / kOffsetStep;
    if (i >= buffers_.size() || length > buffers_[i].size()) return nullptr;
    ++mapped;
    return buffers_[i].data();
  }
  int Munmap(void* addr, size_t length) override {
    ++unmapped;
    return 0;
  }
  int Poll(int fd, int timeout_ms) override {
    ++poll_calls;
    poll_timeouts_ms.push_back(timeout_ms);
    if (unplugged) return 1;  // POLLERR | POLLHUP
    if (events.empty()) return 0;
    const Event::Kind k = events.front().kind;
    if (k == Event::kPollTimeout || k == Event::kPollEintr) events.pop_front();
    return k == Event::kPollTimeout ? 0 : k == Event::kPollEintr ? -EINTR : 1;
  }
  int Ioctl(int fd, unsigned long request, void* arg) override {
    if (unplugged) return -ENODEV;
    if (eintr[request] > 0) {
      --eintr[request];
      return -EINTR;
    }
    return Dispatch(request, arg);
  }

 private:
  int Dispatch(unsigned long request, void* arg) {
    switch (request) {
      case VIDIOC_QUERYCAP:
        return QueryCap(static_cast<v4l2_capability*>(arg));
      case VIDIOC_ENUM_FMT:
        return EnumFmt(static_cast<v4l2_fmtdesc*>(arg));
      case VIDIOC_ENUM_FRAMESIZES:
        return EnumSizes(static_cast<v4l2_frmsizeenum*>(arg));
      case VIDIOC_ENUM_FRAMEINTERVALS:
        return EnumIntervals(static_cast<v4l2_frmivalenum*>(arg));
      case VIDIOC_S_FMT:
        return SetFmt(static_cast<v4l2_format*>(arg));
      case VIDIOC_S_PARM:
        return SetParm(static_cast<v4l2_streamparm*>(arg));
      case VIDIOC_S_EXT_CTRLS:
        return SetCtrls(static_cast<v4l2_ext_controls*>(arg));
      case VIDIOC_G_EXT_CTRLS:
        return GetCtrls(static_cast<v4l2_ext_controls*>(arg));
      case VIDIOC_REQBUFS:
        return ReqBufs(static_cast<v4l2_requestbuffers*>(arg));
      case VIDIOC_QUERYBUF:
        return QueryBuf(static_cast<v4l2_buffer*>(arg));
      case VIDIOC_QBUF:
        queued_.push_back(static_cast<v4l2_buffer*>(arg)->index);
        return 0;
      case VIDIOC_DQBUF:
        return DqBuf(static_cast<v4l2_buffer*>(arg));
      case VIDIOC_STREAMON:
        streaming = true;
        return 0;
      case VIDIOC_STREAMOFF:
        streaming = false;
        return 0;
    }
    return -ENOTTY;
  }
  int QueryCap(v4l2_capability* c) {
    std::strcpy(reinterpret_cast<char*>(c->driver), "fakecam");
    std::strcpy(reinterpret_cast<char*>(c->card), "Scripted Camera");
    c->capabilities = caps | V4L2_CAP_DEVICE_CAPS;
    c->device_caps = caps;
    return 0;
  }
  const FakeFormat* Find(uint32_t fourcc) const {
    for (const FakeFormat& f : formats) {
      if (f.fourcc == fourcc) return &f;
    }
    return nullptr;
  }
  int EnumFmt(v4l2_fmtdesc* d) {
    if (d->index >= formats.size()) return -EINVAL;
    d->pixelformat = formats[d->index].fourcc;
    return 0;
  }
  int EnumSizes(v4l2_frmsizeenum* s) {
    const FakeFormat* f = Find(s->pixel_format);
    if (f == nullptr || s->index >= f->sizes.size()) return -EINVAL;
    s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
    s->discrete = {uint32_t(f->sizes[s->index].first), uint32_t(f->sizes[s->index].second)};
    return 0;
  }
  int EnumIntervals(v4l2_frmivalenum* e) {
    const FakeFormat* f = Find(e->pixel_format);
    if (f == nullptr || e->index >= f->fps.size()) return -EINVAL;
    e->type = V4L2_FRMIVAL_TYPE_DISCRETE;
    e->discrete = {1, uint32_t(f->fps[e->index])};
    return 0;
  }
  int SetFmt(v4l2_format* fmt) {
    const FakeFormat* f = Find(fmt->fmt.pix.pixelformat);
    if (f == nullptr) f = &formats[0];
    v4l2_pix_format& p = fmt->fmt.pix;
    p.pixelformat = f->fourcc;
    auto dist = [&](const std::pair<int, int>& s) {
      return std::abs(s.first - int(p.width)) + std::abs(s.second - int(p.height));
    };
    const auto best = *std::min_element(f->sizes.begin(), f->sizes.end(),
                                        [&](auto& a, auto& b) { return dist(a) < dist(b); });
    p.width = best.first;
    p.height = best.second;
    p.bytesperline =
        f->fourcc == V4L2_PIX_FMT_MJPEG ? 0 : PackedRow(f->fourcc, p.width) + pad_bytes;
    p.sizeimage = f->fourcc == V4L2_PIX_FMT_MJPEG ? p.width * p.height : p.bytesperline * p.height;
    format_ = *fmt;
    return 0;
  }
  int SetParm(v4l2_streamparm* p) {
    const FakeFormat* f = Find(format_.fmt.pix.pixelformat);
    if (f == nullptr || f->fps.empty()) return -ENOTTY;
    const double want =
        double(p->parm.capture.timeperframe.denominator) / p->parm.capture.timeperframe.numerator;
    int best = f->fps[0];
    for (int fps : f->fps) best = std::abs(fps - want) < std::abs(best - want) ? fps : best;
    p->parm.capture.timeperframe = {1, uint32_t(best)};
    return 0;
  }
  int SetCtrls(v4l2_ext_controls* cs) {
    for (uint32_t i = 0; i < cs->count; ++i) {
      if (controls.count(cs->controls[i].id) == 0) {
        cs->error_idx = error_idx_unknown ? cs->count : i;
        return -EINVAL;  // validated before any is set
      }
    }
    set_call_sizes.push_back(cs->count);
    for (uint32_t i = 0; i < cs->count; ++i) {
      const uint32_t id = cs->controls[i].id;  // a packed struct: copy, don't bind
      const int32_t value = cs->controls[i].value;
      set_log.push_back({id, value});
      controls[id] = clamp_to.count(id) ? clamp_to[id] : value;
    }
    return 0;
  }
  int GetCtrls(v4l2_ext_controls* cs) {
    for (uint32_t i = 0; i < cs->count; ++i) {
      if (controls.count(cs->controls[i].id) == 0) {
        cs->error_idx = i;
        return -EINVAL;
      }
      cs->controls[i].value = controls[cs->controls[i].id];
    }
    return 0;
  }
  int ReqBufs(v4l2_requestbuffers* rb) {
    buffers_.assign(rb->count, std::vector<uint8_t>(format_.fmt.pix.sizeimage));
    queued_.clear();
    return 0;
  }
  int QueryBuf(v4l2_buffer* b) {
    if (b->index >= buffers_.size()) return -EINVAL;
    b->length = buffers_[b->index].size();
    b->m.offset = b->index * kOffsetStep;
    return 0;
  }
  int DqBuf(v4l2_buffer* b) {
    if (events.empty() || queued_.empty() || events.front().kind == Event::kPollTimeout) {
      return -EAGAIN;
    }
    Event e = std::move(events.front());
    events.pop_front();
    if (e.kind == Event::kDqErrno) {
      unplugged = e.error == ENODEV;
      return -e.error;
    }
    b->index = queued_.front();
    queued_.pop_front();
    std::vector<uint8_t>& buffer = buffers_[b->index];
    std::copy_n(e.bytes.begin(), std::min(e.bytes.size(), buffer.size()), buffer.begin());
    b->bytesused = e.bytes.size();
    b->flags = e.flags | V4L2_BUF_FLAG_DONE;
    b->sequence = e.sequence;
    b->timestamp.tv_sec = static_cast<time_t>(e.timestamp_s);
    b->timestamp.tv_usec = std::lround((e.timestamp_s - b->timestamp.tv_sec) * 1e6);
    return 0;
  }

  v4l2_format format_{};
  std::vector<std::vector<uint8_t>> buffers_;
  std::deque<uint32_t> queued_;
};

// Every control V4l2Source locks, at typical "auto" defaults.
std::map<uint32_t, int32_t> AllControls() {
  return {{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY},
          {V4L2_CID_EXPOSURE_ABSOLUTE, 156},
          {V4L2_CID_EXPOSURE_AUTO_PRIORITY, 1},
          {V4L2_CID_AUTOGAIN, 1},
          {V4L2_CID_GAIN, 64},
          {V4L2_CID_AUTO_WHITE_BALANCE, 1},
          {V4L2_CID_WHITE_BALANCE_TEMPERATURE, 4000},
          {V4L2_CID_FOCUS_AUTO, 1},
          {V4L2_CID_FOCUS_ABSOLUTE, 0},
          {V4L2_CID_BACKLIGHT_COMPENSATION, 1}};
}

// A device offering `fourccs` at 640x480, 30 fps, with every control.
void Offer(FakeDevice* dev, std::vector<uint32_t> fourccs, int width = 640, int height = 480) {
  for (uint32_t f : fourccs) dev->formats.push_back({f, {{width, height}}, {30}});
  dev->controls = AllControls();
}

// Options matching Offer()'s defaults.
V4l2Options Options(int width = 640, int height = 480) {
  V4l2Options o;
  o.device = "/dev/fake0";
  o.width = width;
  o.height = height;
  o.fps = 30.0;
  return o;
}

// A frame event whose rows are `bytes_per_line` apart (the padding filled with 0xEE).
Event FrameEvent(int width, int height, size_t bytes_per_line, size_t bytes_per_px,
                 const std::function<uint32_t(int x, int y)>& value, uint32_t sequence = 0,
                 double timestamp_s = 0.0) {
  Event e;
  e.bytes.assign(bytes_per_line * height, 0xEE);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (size_t k = 0; k < bytes_per_px; ++k) {
        e.bytes[y * bytes_per_line + x * bytes_per_px + k] = (value(x, y) >> (8 * k)) & 0xff;
      }
    }
  }
  e.sequence = sequence;
  e.timestamp_s = timestamp_s;
  return e;
}

// A small GREY frame with sequence number `sequence`.
Event GreyEvent(uint32_t sequence, double timestamp_s = 0.0) {
  return FrameEvent(
      4, 2, 4, 1, [](int x, int y) { return x + 4 * y; }, sequence, timestamp_s);
}

Event ErrnoEvent(int error) {
  Event e;
  e.kind = Event::kDqErrno;
  e.error = error;
  return e;
}

// True if `text` contains `part`.
bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// True if some note contains `part`.
bool NoteHas(const V4l2Configuration& c, const std::string& part) {
  return std::any_of(c.notes.begin(), c.notes.end(), [&](auto& n) { return Has(n, part); });
}

// Index of the first write to control `id` in the log (-1 if none).
int WriteIndex(const FakeDevice& dev, uint32_t id) {
  for (size_t i = 0; i < dev.set_log.size(); ++i) {
    if (dev.set_log[i].first == id) return static_cast<int>(i);
  }
  return -1;
}

using Validity = V4l2Configuration::Validity;

TEST(V4l2Options, CheckNamesTheViolatedRule) {
  V4l2Options o = Options();
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.exposure_s = 0.05;  // longer than 1/30 s
  EXPECT_FALSE(o.Check(&why));
  EXPECT_TRUE(Has(why, "frame interval")) << why;
  o = Options();
  o.pixel_format = "MJPG";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_TRUE(Has(why, "allow_mjpeg")) << why;
  o.pixel_format = "NV12";
  EXPECT_FALSE(o.Check(&why));
}

TEST(V4l2Negotiation, PicksGreyOverYuyv) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY});
  V4l2Source source(Options(), &dev);
  ASSERT_TRUE(source.Open().ok());
  EXPECT_EQ(source.configuration().fourcc, V4L2_PIX_FMT_GREY);
  EXPECT_EQ(source.configuration().status, Validity::kValid);
  EXPECT_TRUE(source.configuration().notes.empty()) << source.configuration().notes[0];
  EXPECT_EQ(source.Describe(), "v4l2 /dev/fake0: fakecam 'Scripted Camera', GREY 640x480 @ 30 fps");
}

TEST(V4l2Negotiation, Y16PreferredOverBayerAndYuyvAndOnRequest) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_SRGGB12, V4L2_PIX_FMT_Y16});
  V4l2Source source(Options(), &dev);
  ASSERT_TRUE(source.Open().ok());
  EXPECT_EQ(source.configuration().fourcc, V4L2_PIX_FMT_Y16);

  FakeDevice both;
  Offer(&both, {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16});
  V4l2Options o = Options();
  o.pixel_format = "Y16";
  V4l2Source preferred(o, &both);
  ASSERT_TRUE(preferred.Open().ok());
  EXPECT_EQ(preferred.configuration().fourcc, V4L2_PIX_FMT_Y16);
  EXPECT_EQ(preferred.configuration().status, Validity::kValid);
}

TEST(V4l2Negotiation, MjpegOnlyIsInvalidUnlessAllowed) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_MJPEG});
  V4l2Source refused(Options(), &dev);
  const Status s = refused.Open();
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "only MJPEG")) << s.message();
  EXPECT_EQ(refused.configuration().status, Validity::kInvalid);
  EXPECT_TRUE(NoteHas(refused.configuration(), "only MJPEG"));
  EXPECT_EQ(dev.open_fds, 0);

  V4l2Options o = Options();
  o.allow_mjpeg = true;
  V4l2Source accepted(o, &dev);
  ASSERT_TRUE(accepted.Open().ok());
  EXPECT_EQ(accepted.configuration().status, Validity::kAdjusted);
  EXPECT_TRUE(NoteHas(accepted.configuration(), "MJPEG accepted"));
  Event jpeg;
  jpeg.bytes.assign(1000, 0xFF);
  dev.events.push_back(jpeg);
  Frame frame;
  bool eos = false;
  const Status n = accepted.Next(&frame, &eos);
  EXPECT_FALSE(n.ok());
  EXPECT_TRUE(Has(n.message(), "MJPEG frames are not decoded")) << n.message();
}

TEST(V4l2Negotiation, AdjustedSizeAndRateAreNoted) {
  FakeDevice dev;
  dev.formats.push_back({V4L2_PIX_FMT_GREY, {{640, 480}, {1280, 800}}, {15, 25}});
  dev.controls = AllControls();
  V4l2Source source(Options(1280, 720), &dev);
  ASSERT_TRUE(source.Open().ok());
  const V4l2Configuration& c = source.configuration();
  EXPECT_EQ(c.status, Validity::kAdjusted);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 800);
  EXPECT_DOUBLE_EQ(c.fps, 25.0);
  EXPECT_TRUE(NoteHas(c, "size 1280x720 not offered in GREY; using 1280x800"));
  EXPECT_TRUE(NoteHas(c, "frame rate 30 fps not offered; using 25 fps"));
}

TEST(V4l2Negotiation, NonCaptureDeviceIsAClearError) {
  FakeDevice out;
  Offer(&out, {V4L2_PIX_FMT_GREY});
  out.caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  V4l2Source source(Options(), &out);
  Status s = source.Open();
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "is not a video capture device")) << s.message();
  EXPECT_EQ(source.configuration().status, Validity::kInvalid);
  EXPECT_EQ(out.open_fds, 0);

  FakeDevice no_streaming;
  Offer(&no_streaming, {V4L2_PIX_FMT_GREY});
  no_streaming.caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
  s = V4l2Source(Options(), &no_streaming).Open();
  EXPECT_TRUE(Has(s.message(), "streaming")) << s.message();

  FakeDevice mplane;
  Offer(&mplane, {V4L2_PIX_FMT_GREY});
  mplane.caps = V4L2_CAP_VIDEO_CAPTURE_MPLANE | V4L2_CAP_STREAMING;
  s = V4l2Source(Options(), &mplane).Open();
  EXPECT_TRUE(Has(s.message(), "libcamera")) << s.message();

  FakeDevice absent;
  absent.exists = false;
  EXPECT_EQ(V4l2Source(Options(), &absent).Open().code(), StatusCode::kNotFound);
}

TEST(V4l2Controls, AMissingControlIsANoteNotAFailure) {
  for (bool error_idx_unknown : {false, true}) {
    FakeDevice dev;
    Offer(&dev, {V4L2_PIX_FMT_GREY});
    dev.controls.erase(V4L2_CID_AUTOGAIN);  // uvcvideo maps no auto gain
    dev.controls.erase(V4L2_CID_FOCUS_AUTO);
    dev.error_idx_unknown = error_idx_unknown;
    V4l2Source source(Options(), &dev);
    ASSERT_TRUE(source.Open().ok()) << error_idx_unknown;
    EXPECT_EQ(source.configuration().status, Validity::kAdjusted);
    EXPECT_TRUE(NoteHas(source.configuration(), "control autogain not locked"));
    EXPECT_TRUE(NoteHas(source.configuration(), "control focus_auto not locked"));
    EXPECT_EQ(source.controls().count("autogain"), 0u);
    EXPECT_EQ(source.controls().at("gain"), "0");
    EXPECT_EQ(source.controls().at("exposure_absolute"), "100");  // 10 ms
    EXPECT_LT(WriteIndex(dev, V4L2_CID_EXPOSURE_AUTO), WriteIndex(dev, V4L2_CID_EXPOSURE_ABSOLUTE));
  }
}

// The next frame of `source`, asserting success.
void Deliver(V4l2Source* source, Frame* frame) {
  bool eos = true;
  const Status s = source->Next(frame, &eos);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_FALSE(eos);
}

TEST(V4l2Controls, AutoSwitchesBeforeValuesInOneCallAndReadBack) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  dev.clamp_to[V4L2_CID_EXPOSURE_ABSOLUTE] = 48;  // the driver rounds 50 to its own step
  V4l2Options o = Options(4, 2);
  o.exposure_s = 0.005;
  o.gain = 7;
  o.white_balance_k = 4500;
  o.focus_absolute = 20;
  V4l2Source source(o, &dev);
  ASSERT_TRUE(source.Open().ok());
  ASSERT_EQ(dev.set_call_sizes.size(), 1u);
  EXPECT_EQ(dev.set_call_sizes[0], AllControls().size());
  const std::pair<uint32_t, uint32_t> master_then_value[] = {
      {V4L2_CID_EXPOSURE_AUTO, V4L2_CID_EXPOSURE_ABSOLUTE},
      {V4L2_CID_AUTOGAIN, V4L2_CID_GAIN},
      {V4L2_CID_AUTO_WHITE_BALANCE, V4L2_CID_WHITE_BALANCE_TEMPERATURE},
      {V4L2_CID_FOCUS_AUTO, V4L2_CID_FOCUS_ABSOLUTE}};
  for (const auto& [master, value] : master_then_value) {
    ASSERT_GE(WriteIndex(dev, master), 0);
    EXPECT_LT(WriteIndex(dev, master), WriteIndex(dev, value)) << master;
  }
  const auto& c = source.controls();
  EXPECT_EQ(c.at("exposure_auto"), std::to_string(V4L2_EXPOSURE_MANUAL));
  EXPECT_EQ(c.at("exposure_absolute"), "48");
  EXPECT_EQ(c.at("autogain"), "0");
  EXPECT_EQ(c.at("gain"), "7");
  EXPECT_EQ(c.at("white_balance_auto"), "0");
  EXPECT_EQ(c.at("white_balance_temperature"), "4500");
  EXPECT_EQ(c.at("focus_auto"), "0");
  EXPECT_EQ(c.at("focus_absolute"), "20");
  EXPECT_EQ(c.at("backlight_compensation"), "0");
  EXPECT_TRUE(NoteHas(source.configuration(), "exposure_absolute: asked 50, device reports 48"));
  dev.events.push_back(GreyEvent(0));
  Frame frame;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &frame));
  EXPECT_DOUBLE_EQ(frame.exposure_s, 48 * 100e-6);  // the read-back, not the request
}

TEST(V4l2Frames, GreyWithRowPaddingIndexAndTimestamps) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 3);
  dev.pad_bytes = 4;
  V4l2Source source(Options(4, 3), &dev);
  auto value = [](int x, int y) { return uint32_t(10 * y + x + 200 * (x == 3 && y == 2)); };
  dev.events.push_back(FrameEvent(4, 3, 8, 1, value, 10, 5.0));
  dev.events.push_back(FrameEvent(4, 3, 8, 1, value, 11, 5.25));
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.channels, 1);
  EXPECT_EQ(f.bit_depth, 8);
  EXPECT_EQ(f.bayer, "");
  ASSERT_EQ(f.pixels.size(), 12u);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) EXPECT_EQ(f.at(x, y, 0), value(x, y)) << x << "," << y;
  }
  EXPECT_EQ(f.index, 0);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 0.0);
  EXPECT_NEAR(f.exposure_s, 0.010, 1e-12);
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.index, 1);
  EXPECT_NEAR(f.timestamp_s, 0.25, 1e-6);
  EXPECT_EQ(source.frames_lost(), 0);
}

TEST(V4l2Frames, Y16KeepsAllSixteenBits) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_Y16}, 3, 2);
  V4l2Source source(Options(3, 2), &dev);
  const uint16_t v[2][3] = {{0, 1, 256}, {4095, 40000, 65535}};
  dev.events.push_back(FrameEvent(3, 2, 6, 2, [&](int x, int y) { return v[y][x]; }));
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.bit_depth, 16);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_EQ(f.at(x, y, 0), v[y][x]);
  }
}

TEST(V4l2Frames, Bayer12IsAMosaicWithItsPattern) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_SGRBG12}, 4, 2);
  dev.pad_bytes = 8;
  V4l2Source source(Options(4, 2), &dev);
  const uint16_t v[2][4] = {{0, 4095, 17, 2048}, {1, 3000, 999, 4094}};
  dev.events.push_back(FrameEvent(4, 2, 16, 2, [&](int x, int y) { return v[y][x]; }));
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.channels, 1);
  EXPECT_EQ(f.bit_depth, 12);
  EXPECT_EQ(f.bayer, "GRBG");
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) EXPECT_EQ(f.at(x, y, 0), v[y][x]);
  }
}

TEST(V4l2Frames, YuyvWithPaddingBecomesBt601FullRangeRgb) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_YUYV}, 4, 2);
  dev.pad_bytes = 6;
  V4l2Source source(Options(4, 2), &dev);
  // Y0 U Y1 V per pixel pair; rows 8 bytes + 6 padding.
  const uint8_t row0[] = {128, 128, 200, 128, 100, 90, 50, 200};
  const uint8_t row1[] = {16, 128, 235, 128, 255, 255, 0, 0};
  Event e;
  e.bytes.assign(2 * 14, 0xEE);
  std::copy(std::begin(row0), std::end(row0), e.bytes.begin());
  std::copy(std::begin(row1), std::end(row1), e.bytes.begin() + 14);
  dev.events.push_back(e);
  // R, G, B by hand from R = Y + 1.402 Cr, G = Y - 0.344136 Cb - 0.714136 Cr, B = Y + 1.772 Cb.
  const int rgb[2][4][3] = {{{128, 128, 128}, {200, 200, 200}, {201, 62, 33}, {151, 12, 0}},
                            {{16, 16, 16}, {235, 235, 235}, {76, 255, 255}, {0, 48, 225}}};
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.channels, 3);
  EXPECT_EQ(f.bit_depth, 8);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(f.at(x, y, c), rgb[y][x][c]) << x << y << c;
    }
  }
}

TEST(V4l2Stream, EintrIsRetried) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  dev.eintr[VIDIOC_S_FMT] = 1;
  dev.eintr[VIDIOC_S_EXT_CTRLS] = 2;
  dev.eintr[VIDIOC_DQBUF] = 3;
  Event interrupted;
  interrupted.kind = Event::kPollEintr;
  dev.events.push_back(interrupted);
  dev.events.push_back(GreyEvent(0));
  V4l2Source source(Options(4, 2), &dev);
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.at(3, 1, 0), 7);
  EXPECT_EQ(dev.eintr[VIDIOC_DQBUF], 0);
}

TEST(V4l2Stream, EagainPollsAgain) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  dev.events = {ErrnoEvent(EAGAIN), ErrnoEvent(EAGAIN), GreyEvent(0)};
  V4l2Source source(Options(4, 2), &dev);
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(dev.poll_calls, 3);
}

TEST(V4l2Stream, ErrorFlaggedBuffersAreSkippedCountedAndBounded) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  Event bad = GreyEvent(1);
  bad.flags = V4L2_BUF_FLAG_ERROR;
  dev.events = {GreyEvent(0), bad, GreyEvent(2), GreyEvent(5)};
  V4l2Options o = Options(4, 2);
  o.max_consecutive_errors = 2;
  V4l2Source source(o, &dev);
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.index, 2);
  EXPECT_EQ(source.error_frames(), 1);
  EXPECT_EQ(source.frames_lost(), 0);  // the corrupt buffer arrived: not lost
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(f.index, 5);
  EXPECT_EQ(source.frames_lost(), 2);  // sequence 3 and 4 never came
  for (uint32_t seq = 6; seq < 9; ++seq) {
    dev.events.push_back(GreyEvent(seq));
    dev.events.back().flags = V4L2_BUF_FLAG_ERROR;
  }
  bool eos = false;
  const Status s = source.Next(&f, &eos);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "3 corrupt frames")) << s.message();
  EXPECT_TRUE(Has(s.message(), "max_consecutive_errors 2")) << s.message();
}

TEST(V4l2Stream, EioIsRetriedABoundedNumberOfTimes) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  dev.events = {ErrnoEvent(EIO), ErrnoEvent(EIO), ErrnoEvent(EIO), GreyEvent(0)};
  V4l2Options o = Options(4, 2);
  o.max_consecutive_errors = 3;
  V4l2Source source(o, &dev);
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  EXPECT_EQ(source.io_errors(), 3);
  dev.events = {ErrnoEvent(EIO), ErrnoEvent(EIO), ErrnoEvent(EIO), ErrnoEvent(EIO), GreyEvent(1)};
  bool eos = false;
  const Status s = source.Next(&f, &eos);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "EIO")) << s.message();
  EXPECT_EQ(source.io_errors(), 7);
}

TEST(V4l2Stream, UnplugIsADeviceErrorThenEndOfStream) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  dev.events = {GreyEvent(0), ErrnoEvent(ENODEV)};
  V4l2Source source(Options(4, 2), &dev);
  Frame f;
  ASSERT_NO_FATAL_FAILURE(Deliver(&source, &f));
  bool eos = false;
  Status s = source.Next(&f, &eos);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "unplugged")) << s.message();
  EXPECT_FALSE(eos);
  EXPECT_EQ(dev.open_fds, 0);  // released at once
  EXPECT_EQ(dev.unmapped, dev.mapped);
  s = source.Next(&f, &eos);
  EXPECT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(eos);
}

TEST(V4l2Stream, AStallNamesTheTimeout) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  V4l2Options o = Options(4, 2);
  o.poll_timeout_ms = 150;
  V4l2Source source(o, &dev);
  Frame f;
  bool eos = false;
  const Status s = source.Next(&f, &eos);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_TRUE(Has(s.message(), "camera stalled: no frame in 150 ms")) << s.message();
  ASSERT_FALSE(dev.poll_timeouts_ms.empty());
  EXPECT_EQ(dev.poll_timeouts_ms[0], 150);
}

TEST(V4l2Stream, StopReleasesEverything) {
  FakeDevice dev;
  Offer(&dev, {V4L2_PIX_FMT_GREY}, 4, 2);
  {
    V4l2Source source(Options(4, 2), &dev);
    ASSERT_TRUE(source.Start().ok());
    EXPECT_TRUE(dev.streaming);
    EXPECT_EQ(dev.mapped, 4);
    EXPECT_EQ(dev.open_fds, 1);
  }  // the destructor stops
  EXPECT_FALSE(dev.streaming);
  EXPECT_EQ(dev.unmapped, 4);
  EXPECT_EQ(dev.open_fds, 0);
}

// Hardware: a real camera on /dev/video0, skipped when there is none (as on CI).
TEST(V4l2Hardware, Video0DeliversAFrame) {
  if (access("/dev/video0", F_OK) != 0) GTEST_SKIP() << "no /dev/video0 on this machine";
  V4l2Options o;
  o.device = "/dev/video0";
  V4l2Source source(o);
  const Status opened = source.Open();
  if (source.configuration().status == Validity::kInvalid) {
    GTEST_SKIP() << "/dev/video0 is not usable: " << opened.message();
  }
  ASSERT_TRUE(opened.ok()) << opened.message();
  Frame f;
  bool eos = false;
  const Status s = source.Next(&f, &eos);
  ASSERT_TRUE(s.ok()) << s.message() << " (" << source.Describe() << ")";
  EXPECT_GT(f.width, 0);
  EXPECT_EQ(f.pixels.size(), f.channels * f.plane_size());
}

}  // namespace
}  // namespace pif
