// The libcamera FrameSource, built only when CMake finds libcamera (Debian 12: 0.0.3). The flow is
// kbingham/simple-cam's: CameraManager, acquire, generateConfiguration + validate, configure,
// FrameBufferAllocator, one Request per buffer, start, queue; completed requests come back on
// libcamera's thread and are handed to Next() through a queue and a condition variable.
#include "capture/libcamera_source.h"

#include <sys/mman.h>

#include <libcamera/libcamera.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>

namespace pif {
namespace {

namespace lc = libcamera;

constexpr int kMaxFailedInARow = 16;     // failed requests in a row: a broken pipeline, not noise
std::atomic<bool> g_source_open{false};  // libcamera aborts on a second CameraManager

std::string ErrnoText(int neg_errno) { return std::strerror(-neg_errno); }

// One dmabuf region mapped into our address space.
struct Mapping {
  void* data = nullptr;  // mapped address
  size_t length = 0;     // mapped bytes
};

// Where a buffer's first plane lies in our address space.
struct MappedPlane {
  const uint8_t* data = nullptr;  // first byte of the plane
  size_t length = 0;              // bytes of the plane
};

// A libcamera camera streaming into mapped buffers; see OpenLibcameraSource().
class LibcameraSource : public FrameSource {
 public:
  explicit LibcameraSource(LibcameraOptions options) : options_(std::move(options)) {}
  ~LibcameraSource() override { Shutdown(); }
  LibcameraSource(const LibcameraSource&) = delete;
  LibcameraSource& operator=(const LibcameraSource&) = delete;

  // Starts the manager, acquires, configures, maps and starts streaming.
  Status Open();
  Status Next(Frame* frame, bool* end_of_stream) override;
  std::string Describe() const override;

 private:
  Status StartManager();
  Status PickCamera();
  Status Configure();
  void ChooseFormat(lc::StreamConfiguration* stream_config) const;
  Status Negotiate();
  Status AllocateRequests();
  Status MapBuffer(const lc::FrameBuffer& buffer);
  void NoteMissingControls();
  void SetControls(lc::ControlList* controls) const;
  Status StartStreaming();
  void OnRequestCompleted(lc::Request* request);
  lc::Request* WaitForRequest();
  bool Succeeded(const lc::Request& request) const;
  Status Deliver(lc::Request* request, Frame* frame);
  Status Requeue(lc::Request* request);
  Status Fail(const std::string& what) const;
  void Shutdown();

  LibcameraOptions options_;
  std::unique_ptr<lc::CameraManager> manager_;
  bool manager_started_ = false;
  std::shared_ptr<lc::Camera> camera_;
  bool acquired_ = false;
  std::unique_ptr<lc::CameraConfiguration> config_;
  lc::Stream* stream_ = nullptr;
  std::unique_ptr<lc::FrameBufferAllocator> allocator_;
  std::vector<std::unique_ptr<lc::Request>> requests_;
  std::vector<Mapping> mappings_;
  std::map<const lc::FrameBuffer*, MappedPlane> planes_;
  bool connected_ = false;
  bool started_ = false;

  std::string role_;      // "raw", "still" or "viewfinder"
  std::string format_;    // negotiated libcamera PixelFormat name
  int width_ = 0;         // pixels
  int height_ = 0;        // pixels
  int stride_bytes_ = 0;  // row stride of a buffer
  std::string adjusted_;  // "asked -> granted" when validate() adjusted the configuration
  std::vector<std::string> missing_controls_;  // manual controls the camera does not offer

  std::mutex mutex_;
  std::condition_variable completed_cv_;
  std::deque<lc::Request*> completed_;  // guarded by mutex_

  int64_t index_ = 0;
  bool have_first_ = false;
  int64_t first_timestamp_ns_ = 0;
  int64_t failed_requests_ = 0;
  int failed_in_a_row_ = 0;
};

Status LibcameraSource::Open() {
  Status s = StartManager();
  if (s.ok()) s = PickCamera();
  if (s.ok()) s = Configure();
  if (s.ok()) s = AllocateRequests();
  if (s.ok()) s = StartStreaming();
  return s;
}

Status LibcameraSource::Fail(const std::string& what) const {
  return Status::DeviceError("libcamera camera " + (camera_ ? camera_->id() : std::string("?")) +
                             ": " + what);
}

Status LibcameraSource::StartManager() {
  setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", /*overwrite=*/0);  // no INFO chatter; user's wins
  manager_ = std::make_unique<lc::CameraManager>();
  const int ret = manager_->start();
  if (ret < 0) return Status::DeviceError("libcamera does not start: " + ErrnoText(ret));
  manager_started_ = true;
  return Status::Ok();
}

Status LibcameraSource::PickCamera() {
  const std::vector<std::shared_ptr<lc::Camera>> cameras = manager_->cameras();
  const std::string seen = "(libcamera sees " + std::to_string(cameras.size()) + " cameras)";
  if (cameras.empty()) {
    return Status::DeviceError("no libcamera camera found " + seen +
                               ": connect one or use another --source");
  }
  camera_ = options_.camera_id.empty() ? cameras.front() : manager_->get(options_.camera_id);
  if (!camera_) {
    return Status::DeviceError("no libcamera camera '" + options_.camera_id + "' " + seen +
                               ": the first is '" + cameras.front()->id() + "'");
  }
  const int ret = camera_->acquire();
  if (ret < 0) return Fail("cannot be acquired (in use by another process?): " + ErrnoText(ret));
  acquired_ = true;
  return Status::Ok();
}

// Picks the best format we read among those the stream offers (keeps the default if none).
void LibcameraSource::ChooseFormat(lc::StreamConfiguration* stream_config) const {
  const std::vector<lc::PixelFormat> offered = stream_config->formats().pixelformats();
  for (const std::string& name : LibcameraFormatsBestFirst()) {
    for (const lc::PixelFormat& f : offered) {
      if (f.toString() == name) {
        stream_config->pixelFormat = f;
        return;
      }
    }
  }
}

Status LibcameraSource::Configure() {
  const std::pair<lc::StreamRole, const char*> roles[] = {
      {lc::StreamRole::Raw, "raw"},
      {lc::StreamRole::StillCapture, "still"},
      {lc::StreamRole::Viewfinder, "viewfinder"}};
  for (const auto& [role, name] : roles) {
    std::unique_ptr<lc::CameraConfiguration> config = camera_->generateConfiguration({role});
    if (!config || config->empty()) continue;
    ChooseFormat(&config->at(0));
    const bool readable = LibcameraFormatSupported(config->at(0).pixelFormat.toString());
    if (!config_ || readable) {  // the first stream offered, replaced by the first we can read
      config_ = std::move(config);
      role_ = name;
    }
    if (readable) break;
  }
  if (!config_) return Fail("offers no raw, still or viewfinder stream");
  return Negotiate();
}

Status LibcameraSource::Negotiate() {
  lc::StreamConfiguration& sc = config_->at(0);
  if (options_.width > 0) sc.size = lc::Size(options_.width, options_.height);
  sc.bufferCount = options_.buffer_count;
  const std::string asked = sc.toString();
  const lc::CameraConfiguration::Status validity = config_->validate();
  if (validity == lc::CameraConfiguration::Invalid) return Fail("rejects " + asked);
  if (validity == lc::CameraConfiguration::Adjusted) adjusted_ = asked + " -> " + sc.toString();
  format_ = sc.pixelFormat.toString();
  if (!LibcameraFormatSupported(format_)) {
    return Fail("pixel format " + format_ +
                " is not supported (use raw Bayer, R8-R12, RGB888/XRGB8888 or YUYV)");
  }
  const int ret = camera_->configure(config_.get());
  if (ret < 0) return Fail("configure(" + sc.toString() + ") failed: " + ErrnoText(ret));
  stream_ = sc.stream();
  width_ = static_cast<int>(sc.size.width), height_ = static_cast<int>(sc.size.height);
  stride_bytes_ = static_cast<int>(sc.stride);
  NoteMissingControls();
  return Status::Ok();
}

// Maps every fd of `buffer` once, from 0 to its last plane's end (mmap offsets must be
// page-aligned, plane offsets need not be), as libcamera's src/apps/common/image.cpp does.
Status LibcameraSource::MapBuffer(const lc::FrameBuffer& buffer) {
  const auto& planes = buffer.planes();
  if (planes.empty()) return Fail("allocated a buffer without planes");
  std::map<int, size_t> extent_bytes;  // fd -> bytes to map
  for (const auto& p : planes) {
    const size_t offset = p.offset == lc::FrameBuffer::Plane::kInvalidOffset ? 0 : p.offset;
    size_t& e = extent_bytes[p.fd.get()];
    e = std::max(e, offset + p.length);
  }
  std::map<int, const uint8_t*> base;
  for (const auto& [fd, length] : extent_bytes) {
    void* data = mmap(nullptr, length, PROT_READ, MAP_SHARED, fd, 0);
    if (data == MAP_FAILED) return Fail("cannot map a buffer: " + ErrnoText(-errno));
    mappings_.push_back({data, length});
    base[fd] = static_cast<const uint8_t*>(data);
  }
  const auto& p0 = planes[0];
  const size_t offset = p0.offset == lc::FrameBuffer::Plane::kInvalidOffset ? 0 : p0.offset;
  planes_[&buffer] = {base[p0.fd.get()] + offset, p0.length};
  return Status::Ok();
}

Status LibcameraSource::AllocateRequests() {
  allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
  const int ret = allocator_->allocate(stream_);
  if (ret <= 0) return Fail("cannot allocate buffers: " + ErrnoText(ret < 0 ? ret : -ENOMEM));
  for (const std::unique_ptr<lc::FrameBuffer>& buffer : allocator_->buffers(stream_)) {
    Status s = MapBuffer(*buffer);
    if (!s.ok()) return s;
    std::unique_ptr<lc::Request> request = camera_->createRequest();
    if (!request) return Fail("cannot create a request");
    if (request->addBuffer(stream_, buffer.get()) < 0) return Fail("cannot add a buffer");
    SetControls(&request->controls());  // UVC ignores start()'s list: the first requests carry it
    requests_.push_back(std::move(request));
  }
  return Status::Ok();
}

void LibcameraSource::NoteMissingControls() {
  const lc::ControlInfoMap& info = camera_->controls();
  const std::pair<const lc::ControlId*, bool> wanted[] = {
      {&lc::controls::AeEnable, true},
      {&lc::controls::ExposureTime, true},
      {&lc::controls::AnalogueGain, true},
      {&lc::controls::AwbEnable, true},
      {&lc::controls::ColourGains, options_.colour_gains.has_value()}};
  for (const auto& [id, needed] : wanted) {
    if (needed && info.count(id->id()) == 0) missing_controls_.push_back(id->name());
  }
}

// The locked manual controls, each only when the camera offers it (others are noted).
void LibcameraSource::SetControls(lc::ControlList* controls) const {
  const lc::ControlInfoMap& info = camera_->controls();
  auto has = [&info](const lc::ControlId& id) { return info.count(id.id()) > 0; };
  if (has(lc::controls::AeEnable)) controls->set(lc::controls::AeEnable, false);
  if (has(lc::controls::ExposureTime)) {
    const auto exposure_us = static_cast<int32_t>(std::lround(options_.exposure_s * 1e6));
    controls->set(lc::controls::ExposureTime, exposure_us);
  }
  if (has(lc::controls::AnalogueGain)) {
    controls->set(lc::controls::AnalogueGain, static_cast<float>(options_.analogue_gain));
  }
  if (has(lc::controls::AwbEnable)) controls->set(lc::controls::AwbEnable, false);
  if (options_.colour_gains && has(lc::controls::ColourGains)) {
    const auto& g = *options_.colour_gains;
    controls->set(lc::controls::ColourGains, {static_cast<float>(g[0]), static_cast<float>(g[1])});
  }
}

Status LibcameraSource::StartStreaming() {
  camera_->requestCompleted.connect(this, &LibcameraSource::OnRequestCompleted);
  connected_ = true;
  lc::ControlList controls(camera_->controls());
  SetControls(&controls);
  const int ret = camera_->start(&controls);
  if (ret < 0) return Fail("cannot start: " + ErrnoText(ret));
  started_ = true;
  for (const std::unique_ptr<lc::Request>& request : requests_) {
    const int q = camera_->queueRequest(request.get());
    if (q < 0) return Fail("cannot queue a request: " + ErrnoText(q));
  }
  return Status::Ok();
}

// On libcamera's thread: hand the request over, never block.
void LibcameraSource::OnRequestCompleted(lc::Request* request) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    completed_.push_back(request);
  }
  completed_cv_.notify_one();
}

// The oldest completed request, or nullptr after timeout_ms without one.
lc::Request* LibcameraSource::WaitForRequest() {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool any = completed_cv_.wait_for(lock, std::chrono::milliseconds(options_.timeout_ms),
                                          [this] { return !completed_.empty(); });
  if (!any) return nullptr;
  lc::Request* request = completed_.front();
  completed_.pop_front();
  return request;
}

bool LibcameraSource::Succeeded(const lc::Request& request) const {
  const lc::FrameBuffer* buffer = request.findBuffer(stream_);
  return request.status() == lc::Request::RequestComplete && buffer != nullptr &&
         buffer->metadata().status == lc::FrameMetadata::FrameSuccess;
}

Status LibcameraSource::Deliver(lc::Request* request, Frame* frame) {
  const lc::FrameBuffer* buffer = request->findBuffer(stream_);
  const auto it = planes_.find(buffer);
  if (it == planes_.end()) return Fail("completed a request with an unknown buffer");
  size_t bytes = it->second.length;
  const auto& used = buffer->metadata().planes();
  if (!used.empty() && used[0].bytesused > 0) bytes = std::min<size_t>(bytes, used[0].bytesused);
  Status s =
      UnpackLibcameraPixels(format_, it->second.data, bytes, width_, height_, stride_bytes_, frame);
  if (!s.ok()) return s;
  const auto& meta = request->metadata();
  const std::optional<int32_t> exposure_us = meta.get(lc::controls::ExposureTime);
  frame->exposure_s = exposure_us ? *exposure_us * 1e-6 : options_.exposure_s;
  const std::optional<int64_t> sensor_ns = meta.get(lc::controls::SensorTimestamp);
  const int64_t t_ns = sensor_ns ? *sensor_ns : static_cast<int64_t>(buffer->metadata().timestamp);
  if (!have_first_) {
    have_first_ = true;
    first_timestamp_ns_ = t_ns;
  }
  frame->index = index_++;
  frame->timestamp_s = static_cast<double>(t_ns - first_timestamp_ns_) * 1e-9;
  frame->metadata = {{"libcamera.sequence", std::to_string(buffer->metadata().sequence)},
                     {"libcamera.format", format_},
                     {"libcamera.exposure_reported", exposure_us ? "yes" : "no"}};
  const std::optional<float> gain = meta.get(lc::controls::AnalogueGain);
  if (gain) frame->metadata["libcamera.analogue_gain"] = std::to_string(*gain);
  return Status::Ok();
}

Status LibcameraSource::Requeue(lc::Request* request) {
  request->reuse(lc::Request::ReuseBuffers);  // controls stay as the first requests set them
  const int ret = camera_->queueRequest(request);
  return ret < 0 ? Fail("cannot requeue a request: " + ErrnoText(ret)) : Status::Ok();
}

Status LibcameraSource::Next(Frame* frame, bool* end_of_stream) {
  *end_of_stream = false;
  for (;;) {
    lc::Request* request = WaitForRequest();
    if (request == nullptr) {
      return Fail("no frame within " + std::to_string(options_.timeout_ms) +
                  " ms (stalled or disconnected)");
    }
    const bool good = Succeeded(*request);
    const Status delivered = good ? Deliver(request, frame) : Status::Ok();
    const Status requeued = Requeue(request);
    if (!delivered.ok()) return delivered;
    if (!requeued.ok()) return requeued;
    if (good) {
      failed_in_a_row_ = 0;
      return Status::Ok();
    }
    ++failed_requests_;
    if (++failed_in_a_row_ > kMaxFailedInARow) {
      return Fail(std::to_string(failed_in_a_row_) + " failed requests in a row (" +
                  std::to_string(failed_requests_) + " in all)");
    }
  }
}

std::string LibcameraSource::Describe() const {
  std::string s = "libcamera " + (camera_ ? camera_->id() : std::string("(no camera)"));
  if (format_.empty()) return s + " (not configured)";
  s += ": " + format_ + " " + std::to_string(width_) + "x" + std::to_string(height_) + " (" +
       role_ + " stream)";
  if (!adjusted_.empty()) s += ", adjusted " + adjusted_;
  if (!missing_controls_.empty()) {
    s += ", not locked (camera lacks):";
    for (const std::string& name : missing_controls_) s += " " + name;
  }
  if (failed_requests_ > 0) s += ", " + std::to_string(failed_requests_) + " failed requests";
  return s;
}

// Undoes whatever Open() reached, in reverse order.
void LibcameraSource::Shutdown() {
  if (started_) camera_->stop();
  started_ = false;
  if (connected_) camera_->requestCompleted.disconnect(this, &LibcameraSource::OnRequestCompleted);
  connected_ = false;
  completed_.clear();
  requests_.clear();
  for (const Mapping& m : mappings_) munmap(m.data, m.length);
  mappings_.clear();
  planes_.clear();
  if (allocator_ && stream_ != nullptr) allocator_->free(stream_);
  allocator_.reset();
  config_.reset();
  if (acquired_) camera_->release();
  acquired_ = false;
  camera_.reset();
  if (manager_started_) manager_->stop();
  manager_started_ = false;
  manager_.reset();
  g_source_open = false;
}

}  // namespace

bool LibcameraAvailable() { return true; }

Status OpenLibcameraSource(const LibcameraOptions& options, std::unique_ptr<FrameSource>* out) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("libcamera options: " + why);
  if (g_source_open.exchange(true)) {
    return Status::DeviceError("a libcamera source is already open in this process (one allowed)");
  }
  auto source = std::make_unique<LibcameraSource>(options);
  Status s = source->Open();
  if (!s.ok()) return s;  // the source's destructor undoes the partial open
  *out = std::move(source);
  return Status::Ok();
}

}  // namespace pif
