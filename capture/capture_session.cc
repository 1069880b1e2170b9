#include "capture/capture_session.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <stdexcept>
#include <thread>
#include <vector>

#include "capture/frame_radiometry.h"
#include "pif/util/angle.h"
#include "tracker/track_report.h"

namespace pif {
namespace {

using Clock = std::chrono::steady_clock;

// A queue of at most `capacity` items of weight 1 (items of weight 0 always fit): Push blocks
// while full, TryPush refuses; Pop blocks until an item or Close().
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(int capacity) : capacity_(capacity) {}
  bool TryPush(T&& item, int weight) { return Push(std::move(item), weight, false); }
  bool Push(T&& item, int weight, bool wait = true) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wait) not_full_.wait(lock, [&] { return closed_ || weight_ + weight <= capacity_; });
    if (closed_ || weight_ + weight > capacity_) return false;
    weight_ += weight;
    items_.push_back({std::move(item), weight});
    not_empty_.notify_one();
    return true;
  }
  bool Pop(T* item) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return false;
    *item = std::move(items_.front().first);
    weight_ -= items_.front().second;
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }
  // No more pushes; Pop drains what is left, then returns false.
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<std::pair<T, int>> items_;
  int capacity_;
  int weight_ = 0;
  bool closed_ = false;
};

// A frame from the source, stamped when it arrived.
struct Grabbed {
  Frame frame;
  Clock::time_point at;
};

// A frame's outcome for the journal (rejected ones carry no pixels).
struct Outcome {
  Frame frame;
  FrameTrack track;
  JournalEntry entry;
  Clock::time_point grabbed_at;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(
      std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

}  // namespace

bool CaptureOptions::Check(std::string* why) const {
  if (!(target_gap_deg >= 0 && target_gap_deg < 90))
    return *why = "target gap must be in [0, 90) degrees", false;
  if (max_frames < 0) return *why = "max frames must be >= 0", false;
  if (!(min_separation_deg >= 0 && min_separation_deg < 45))
    return *why = "min separation must be in [0, 45) degrees", false;
  if (!(max_dir_std_deg > 0)) return *why = "max direction sigma must be > 0 degrees", false;
  if (queue_frames < 1 || queue_frames > 256)
    return *why = "queue frames must be in [1, 256]", false;
  return coverage.Check(why);
}

Eigen::Vector3d HemisphereDirOf(const Rig& rig, const Eigen::Vector3d& dir_in_cam) {
  if (rig.table) return rig.table->cam_from_table.linear().transpose() * dir_in_cam.normalized();
  return LpDirFromCamDir(dir_in_cam.normalized());
}

Eigen::Vector3d CamDirOfHemisphere(const Rig& rig, const Eigen::Vector3d& d) {
  if (rig.table) return rig.table->cam_from_table.linear() * d.normalized();
  return Eigen::Vector3d(d.x(), -d.y(), -d.z()).normalized();
}

// The threads' shared state for one Run().
struct CaptureSession::Impl {
  explicit Impl(int capacity) : grabbed(capacity), outcomes(capacity) {}
  BoundedQueue<Grabbed> grabbed;
  BoundedQueue<Outcome> outcomes;
  std::mutex status_mutex;
  Status failure;  // the first failure of the track or write thread
  std::vector<double> latency_ms, write_ms;
  Clock::time_point start;
  void Fail(Status s) {
    std::lock_guard<std::mutex> lock(status_mutex);
    if (failure.ok()) failure = std::move(s);
  }
};

CaptureSession::CaptureSession(const Rig& rig, const CaptureOptions& options, SessionWriter* writer)
    : rig_(rig), options_(options), writer_(writer), coverage_(options.coverage) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  progress_.max_gap_deg = coverage_.max_gap_deg();
  progress_.largest_gap_dir = coverage_.largest_gap_dir();
  progress_.hint_dir =
      held_.empty() ? progress_.largest_gap_dir : coverage_.NearestLargeGapDir(held_.back());
}

CaptureSession::~CaptureSession() = default;

void CaptureSession::Seed(const LightLog& held) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const LightLogEntry& e : held.frames) {
    if (!e.accepted) continue;
    held_.push_back(HemisphereDirOf(rig_, e.dir_in_cam));
    coverage_.Add(held_.back());
    ++progress_.accepted;
  }
  progress_.samples = static_cast<int>(coverage_.samples().size());
  progress_.max_gap_deg = coverage_.max_gap_deg();
  progress_.largest_gap_dir = coverage_.largest_gap_dir();
  progress_.hint_dir =
      held_.empty() ? progress_.largest_gap_dir : coverage_.NearestLargeGapDir(held_.back());
}

CaptureProgress CaptureSession::Progress() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return progress_;
}

CaptureProgress CaptureSession::ProgressWhenCaughtUp(double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto caught_up = [this] {
    const int64_t dropped_at_grab = progress_.dropped - progress_.dropped_at_write;
    return stop_ || progress_.tracked + dropped_at_grab >= progress_.grabbed;
  };
  tracked_.wait_for(lock, std::chrono::duration<double>(timeout_s), caught_up);
  return progress_;
}

std::vector<Eigen::Vector3d> CaptureSession::HeldDirections() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return coverage_.samples();
}

Status CaptureSession::Run(FrameSource* source, CaptureReport* report) {
  Impl impl(options_.queue_frames);
  impl.start = Clock::now();
  std::unique_ptr<ChainFrameTracker> chain;
  SessionFrameTracker track = tracker_;
  if (!track) {
    if (Status s = ChainFrameTracker::Make(rig_, options_.track, &chain); !s.ok()) return s;
    track = [&chain](const Frame& f, FrameTrack* t, LightLogEntry* e) {
      return chain->Track(f, "frame " + std::to_string(f.index), t, e);
    };
  }
  // A failure stops the session and wakes whoever waits for the tracker to catch up.
  const auto fail = [&](const Status& s) {
    impl.Fail(s);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    tracked_.notify_all();
  };
  // The track thread: tracks in order, decides, hands the outcome to the writer.
  std::thread track_thread([&] {
    Grabbed g;
    while (impl.grabbed.Pop(&g)) {
      Outcome o;
      o.grabbed_at = g.at;
      // A mosaic is demosaiced once: the tracker, the journal and the build see three planes.
      if (!g.frame.bayer.empty())
        if (Status s = DemosaicFrame(g.frame, &g.frame); !s.ok()) {
          fail(s);
          continue;
        }
      if (Status s = track(g.frame, &o.track, &o.entry.light); !s.ok()) {
        fail(s);
        continue;
      }
      o.entry.timestamp_s = g.frame.timestamp_s;
      LightLogEntry& e = o.entry.light;
      std::optional<Eigen::Vector3d> dir;
      if (o.track.light.ok) dir = HemisphereDirOf(rig_, e.dir_in_cam);
      double nearest_deg = 180;
      if (dir)
        for (const Eigen::Vector3d& h : held_)
          nearest_deg = std::min(nearest_deg, AngleDeg(h, *dir));
      char why[96] = "";
      if (!e.accepted) {
        std::snprintf(why, sizeof why, "%s", e.why.empty() ? "not tracked" : e.why.c_str());
      } else if (e.dir_std_deg > options_.max_dir_std_deg) {
        std::snprintf(why, sizeof why, "direction sigma above %g deg", options_.max_dir_std_deg);
      } else if (options_.reject_motion_blur && o.track.motion_blur) {
        std::snprintf(why, sizeof why, "motion blur");
      } else if (nearest_deg < options_.min_separation_deg) {
        std::snprintf(why, sizeof why, "within %g deg of a held light",
                      options_.min_separation_deg);
      }
      e.why = why;
      e.accepted = e.why.empty();
      if (on_frame) on_frame(g.frame, Progress());
      const bool accepted = e.accepted;
      const std::string reason = e.why;  // `o` moves into a queue below
      bool dropped = false;
      if (e.accepted) {
        o.frame = std::move(g.frame);
        dropped = options_.drop_when_full ? !impl.outcomes.TryPush(std::move(o), 1)
                                          : !impl.outcomes.Push(std::move(o), 1);
        if (!dropped) held_.push_back(*dir);
      } else {
        impl.outcomes.Push(std::move(o), 0);
      }
      std::lock_guard<std::mutex> lock(mutex_);
      ++progress_.tracked;
      if (dir) progress_.last_dir = dir;
      if (dropped) ++progress_.dropped, ++progress_.dropped_at_write;
      if (!dropped && accepted) {
        coverage_.Add(*dir);
        progress_.samples = static_cast<int>(coverage_.samples().size());
        progress_.max_gap_deg = coverage_.max_gap_deg();
        progress_.largest_gap_dir = coverage_.largest_gap_dir();
        progress_.hint_dir = coverage_.NearestLargeGapDir(*dir);
        if (options_.target_gap_deg > 0 && progress_.max_gap_deg < options_.target_gap_deg)
          stop_ = true;
      }
      if (!accepted) ++progress_.rejected[reason];
      progress_.elapsed_s = std::chrono::duration<double>(Clock::now() - impl.start).count();
      progress_.fps = progress_.tracked / std::max(1e-9, progress_.elapsed_s);
      tracked_.notify_all();  // under the lock: no waiter misses it
    }
    impl.outcomes.Close();
  });
  // The write thread: the journal, in the order decided.
  std::thread write_thread([&] {
    Outcome o;
    bool failed = false;
    while (impl.outcomes.Pop(&o)) {
      if (failed) continue;  // drain: the track thread must not block on a full queue
      const bool accept = o.entry.light.accepted;
      const Clock::time_point t0 = Clock::now();
      const Status s =
          accept ? writer_->Accept(o.frame, o.track, &o.entry) : writer_->Reject(o.track, &o.entry);
      if (!s.ok()) {
        impl.Fail(s);
        failed = stop_ = true;
        continue;
      }
      if (!accept) continue;
      const Clock::time_point t1 = Clock::now();
      impl.write_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      impl.latency_ms.push_back(
          std::chrono::duration<double, std::milli>(t1 - o.grabbed_at).count());
      std::lock_guard<std::mutex> lock(mutex_);
      ++progress_.accepted;
    }
  });
  // The grab loop, on the caller's thread.
  std::string stopped_by = "stopped";
  Status source_status;
  for (int64_t n = 0;; ++n) {
    if (stop_) break;
    if (options_.max_frames > 0 && n >= options_.max_frames) {
      stopped_by = "max frames";
      break;
    }
    Grabbed g;
    bool end = false;
    source_status = source->Next(&g.frame, &end);
    if (!source_status.ok()) {
      stopped_by = "camera failed";
      break;
    }
    if (end) {
      stopped_by = "end of stream";
      break;
    }
    g.at = Clock::now();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++progress_.grabbed;
    }
    const bool queued = options_.drop_when_full ? impl.grabbed.TryPush(std::move(g), 1)
                                                : impl.grabbed.Push(std::move(g), 1);
    if (!queued && !stop_) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++progress_.dropped;
    }
  }
  impl.grabbed.Close();
  track_thread.join();
  write_thread.join();
  const bool reached = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    return options_.target_gap_deg > 0 && progress_.max_gap_deg < options_.target_gap_deg;
  }();
  if (reached) stopped_by = "target gap";
  if (!impl.failure.ok()) stopped_by = "error";
  const Status finished = writer_->Finish();
  report->progress = Progress();
  report->progress.elapsed_s = std::chrono::duration<double>(Clock::now() - impl.start).count();
  report->stopped_by = stopped_by;
  report->latency_ms_p50 = Percentile(impl.latency_ms, 0.5);
  report->latency_ms_p95 = Percentile(impl.latency_ms, 0.95);
  report->write_ms_median = Percentile(impl.write_ms, 0.5);
  if (!impl.failure.ok()) return impl.failure;
  if (!finished.ok()) return finished;
  return source_status;
}

}  // namespace pif
