#pragma once
// A V4L2 camera as a FrameSource: raw ioctls (no libv4l2, so no software "auto" processing),
// a negotiated format (libcamera's validate() model: valid, adjusted or invalid, with one line per
// adjustment), every automatic control locked and read back, mmap streaming, and the kernel's
// documented failures (EINTR, EAGAIN, V4L2_BUF_FLAG_ERROR, EIO, ENODEV, stalls) turned into
// counts or one-line statuses. All device calls go through V4l2Io, so tests script a device.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "capture/v4l2_io.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"

struct v4l2_buffer;

namespace pif {

// What to ask of the camera. Values the device cannot meet are adjusted (and noted) or refused.
struct V4l2Options {
  std::string device = "/dev/video0";  // device node
  int width = 1280;                    // requested width, pixels
  int height = 720;                    // requested height, pixels
  double fps = 30.0;                   // requested frame rate, frames per second
  // Preferred fourcc ("GREY", "Y16", "RG12", "YUYV", ...), tried before the default order
  // GREY, Y16, Bayer 8/10/12/16-bit, YUYV; "" for the default order alone.
  std::string pixel_format;
  bool allow_mjpeg = false;   // accept MJPEG (lossy, not radiometric; frames cannot be decoded)
  double exposure_s = 0.010;  // locked exposure, seconds (set in the device's 100 us units)
  int gain = 0;               // locked V4L2_CID_GAIN, device units (not dB)
  // Locked white balance, kelvin; none: auto white balance off at the device's current value.
  std::optional<int> white_balance_k;
  // Locked V4L2_CID_FOCUS_ABSOLUTE, device units; none: autofocus off at the current focus.
  std::optional<int> focus_absolute;
  int buffer_count = 4;            // mmap buffers requested (the driver may grant fewer, >= 2)
  int poll_timeout_ms = 2000;      // no frame for this long is a stall (a DeviceError)
  int max_consecutive_errors = 5;  // more corrupt frames or EIO in a row than this is an error

  // False (and the violated rule in *why) when an option is out of range.
  bool Check(std::string* why) const;
};

// The outcome of negotiation (libcamera's CameraConfiguration::validate()).
struct V4l2Configuration {
  // kValid: exactly as asked; kAdjusted: usable, with changes listed in notes; kInvalid: unusable.
  enum class Validity { kValid, kAdjusted, kInvalid };
  Validity status = Validity::kInvalid;
  std::vector<std::string> notes;  // one line per adjustment, missing control or refusal
  std::string driver;              // VIDIOC_QUERYCAP driver, e.g. "uvcvideo"
  std::string card;                // VIDIOC_QUERYCAP card, e.g. "HD Webcam C615"
  uint32_t fourcc = 0;             // negotiated pixel format
  int width = 0;                   // pixels
  int height = 0;                  // pixels
  int bytes_per_line = 0;          // row stride of a buffer, bytes (>= the packed row)
  int size_image = 0;              // bytes of one buffer
  double fps = 0.0;                // negotiated frame rate, frames per second (0: unknown)

  // True unless kInvalid.
  bool usable() const { return status != Validity::kInvalid; }
};

// "GREY", "Y16 ", "RG12", ... for a V4L2 fourcc.
std::string FourccName(uint32_t fourcc);

// A V4L2 capture node (single-planar VIDEO_CAPTURE with STREAMING) streaming through mmap.
// Frames: GREY -> 1 plane 8-bit; Y16 -> 1 plane 16-bit; Bayer -> 1 plane mosaic with
// frame.bayer set and bit_depth 8/10/12/16; YUYV -> 3 planes R, G, B 8-bit by BT.601 full range
// (R = Y + 1.402 (V-128), G = Y - 0.344136 (U-128) - 0.714136 (V-128), B = Y + 1.772 (U-128)),
// still gamma-encoded (the radiometry stage linearises). MJPEG is reported as not decodable.
class V4l2Source : public FrameSource {
 public:
  // Nothing is opened yet (bad options are reported by Open()); `io` must outlive the source.
  explicit V4l2Source(V4l2Options options, V4l2Io* io = &SystemV4l2Io());
  ~V4l2Source() override;
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;

  // Opens the device, negotiates the format (configuration() says how) and locks the controls.
  // Bad options are InvalidInput, a missing node NotFound; a device that is not a streaming
  // capture node, or offers no usable format, is a DeviceError (the fd is closed again).
  Status Open();
  // Opens if needed, maps the buffers and starts streaming.
  Status Start();
  // STREAMOFF, unmap, release the buffers, close. Safe to call twice; the destructor calls it.
  void Stop();
  // The next good frame (Start()s on the first call). A stall or unplug is a DeviceError; after
  // an unplug the next call sets *end_of_stream.
  Status Next(Frame* frame, bool* end_of_stream) override;
  // "v4l2 /dev/video0: uvcvideo 'HD Webcam', YUYV 1280x720 @ 30 fps".
  std::string Describe() const override;

  // The negotiated configuration (after Open()).
  const V4l2Configuration& configuration() const { return config_; }
  // Control read-backs after locking: name (e.g. "exposure_absolute") -> value as the device
  // reports it. A control the device lacks is absent (and noted in configuration().notes).
  const std::map<std::string, std::string>& controls() const { return controls_; }
  // Sequence numbers skipped by the driver (frames dropped before they reached us).
  int64_t frames_lost() const { return frames_lost_; }
  // Buffers skipped because the driver flagged them corrupt (V4L2_BUF_FLAG_ERROR) or short.
  int64_t error_frames() const { return error_frames_; }
  // DQBUF calls that failed with EIO.
  int64_t io_errors() const { return io_errors_; }

 private:
  // One mmap'ed driver buffer.
  struct Buffer {
    void* data = nullptr;  // mapped address
    size_t length = 0;     // mapped bytes
  };
  // Outcome of one DQBUF: a frame, nothing yet (EAGAIN), a skipped buffer, or a failure.
  enum class Dequeued { kFrame, kAgain, kRetry, kFailed };

  // The ioctl on the open device, retried on EINTR (a bounded number of times): 0 or -errno.
  int Xioctl(unsigned long request, void* arg);
  // Poll for the next buffer, retried on EINTR: > 0 ready, 0 timeout, -errno.
  int PollOnce();
  // DeviceError "v4l2 <device>: <what>".
  Status Fail(const std::string& what) const;
  // QUERYCAP: a single-planar capture node with streaming I/O.
  Status QueryCapabilities();
  // ENUM_FMT, ENUM_FRAMESIZES, ENUM_FRAMEINTERVALS, S_FMT, S_PARM into config_.
  Status Negotiate();
  // Auto controls off, values set in one S_EXT_CTRLS, read back into controls_.
  Status LockControls();
  // REQBUFS + QUERYBUF + mmap.
  Status MapBuffers();
  // QBUF of buffer `index`.
  Status QueueBuffer(uint32_t index);
  // One DQBUF: a converted frame, a retry or a failure (in *status).
  Dequeued DequeueOnce(Frame* frame, Status* status);
  // Updates index_ and frames_lost_ from a dequeued buffer's sequence number.
  void TrackSequence(uint32_t sequence);
  // The frame in buffer b.index.
  Status Convert(const v4l2_buffer& b, Frame* frame);
  // Counts one corrupt frame or EIO; an error past max_consecutive_errors in a row.
  Status CountError(const std::string& what);
  // Marks the stream ended, releases the device, returns "camera unplugged".
  Status Unplugged();

  V4l2Options options_;
  V4l2Io* io_;
  V4l2Fd fd_;
  V4l2Configuration config_;
  std::map<std::string, std::string> controls_;
  double exposure_s_ = 0.0;  // from the exposure read-back, seconds (0: unknown)
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  bool ended_ = false;             // unplugged: Next() reports end of stream
  bool have_sequence_ = false;     // a buffer has been dequeued
  bool have_first_frame_ = false;  // a frame has been delivered
  uint32_t last_sequence_ = 0;
  int64_t index_ = 0;
  double first_timestamp_s_ = 0.0;
  int consecutive_errors_ = 0;
  int64_t frames_lost_ = 0;
  int64_t error_frames_ = 0;
  int64_t io_errors_ = 0;
};

}  // namespace pif
