#include "capture/session_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "capture/frame_radiometry.h"
#include "pif/io/atomic_file.h"
#include "pif/io/crc32.h"
#include "pif/io/frame_file.h"
#include "tracker/track_report.h"

namespace pif {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr const char* kFormat = "pif-capture-session";
constexpr int kVersion = 1;

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

Json InfoJson(const SessionInfo& info) {
  Json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["source"] = info.source;
  j["source_line"] = info.source_line;
  const SessionCamera& c = info.camera;
  j["camera"] = {{"width", c.width},
                 {"height", c.height},
                 {"channels", c.channels},
                 {"bit_depth", c.bit_depth},
                 {"bayer", c.bayer}};
  j["rig_crc32"] = info.rig_crc32;
  j["controls"] = info.controls;
  j["settings"] = info.settings;
  j["frame_format"] = info.frame_format;
  return j;
}

Status InfoFromJson(const nlohmann::json& j, const std::string& source, SessionInfo* info) {
  const auto bad = [&](const std::string& what) {
    return Status::InvalidInput(source + ": " + what + " (not a pif capture session?)");
  };
  // value() throws for a key of another type: the format is checked as a string first.
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != kFormat)
    return bad("no \"format\": \"" + std::string(kFormat) + "\"");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != kVersion)
    return bad("version must be 1");
  try {
    info->source = j.at("source").get<std::string>();
    info->source_line = j.value("source_line", "");
    const nlohmann::json& c = j.at("camera");
    info->camera.width = c.at("width").get<int>();
    info->camera.height = c.at("height").get<int>();
    info->camera.channels = c.at("channels").get<int>();
    info->camera.bit_depth = c.at("bit_depth").get<int>();
    info->camera.bayer = c.value("bayer", "");
    info->rig_crc32 = j.at("rig_crc32").get<std::string>();
    info->controls = j.value("controls", std::map<std::string, std::string>{});
    info->settings = j.value("settings", std::map<std::string, double>{});
    info->frame_format = j.value("frame_format", "png");
  } catch (const nlohmann::json::exception&) {
    return bad("missing or mistyped source, camera or rig_crc32");
  }
  if (info->frame_format != "tiff" && info->frame_format != "png")
    return bad("frame_format must be tiff or png");
  return Status::Ok();
}

// The journal line of a frame: the tracker's report plus the session's fields. A rejected frame's
// line is short (most frames of a video are rejected: an hour at 30 fps is 108,000 lines).
std::string LineOf(const FrameTrack& track, const JournalEntry& e) {
  Json j;
  if (e.light.accepted) {
    j = TrackFrameJson(e.light.frame, track);
    j["status"] = "accepted";
  } else {
    j["file"] = e.light.frame;
    j["status"] = "rejected";
    j["reason"] = e.light.why;
    if (track.light.ok) {
      const Eigen::Vector3d lp = LpDirFromCamDir(track.light.dir_in_cam);
      j["dir_lp"] = {lp.x(), lp.y(), lp.z()};
      j["dir_std_deg"] = track.light.dir_std_deg;
    }
  }
  j["sequence"] = e.sequence;
  j["timestamp_s"] = e.timestamp_s;
  if (e.light.exposure_s > 0) j["exposure_s"] = e.light.exposure_s;
  return j.dump() + "\n";
}

}  // namespace

std::string SessionFile(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

std::string RigChecksum(const Rig& rig) {
  const std::string text = RigToJson(rig);
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", Crc32(text.data(), text.size()));
  return hex;
}

Status ReadSessionInfo(const std::string& dir, SessionInfo* info) {
  const std::string path = SessionFile(dir, "session.json");
  if (!fs::exists(path))
    return Status::NotFound(dir + " holds no capture session (no session.json)");
  std::string text;
  if (Status s = ReadFile(path, &text); !s.ok()) return s;
  return ParseSessionInfo(text, path, info);
}

Status ParseSessionInfo(const std::string& text, const std::string& source, SessionInfo* info) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::InvalidInput(source + ": not JSON");
  return InfoFromJson(j, source, info);
}

Status ParseJournal(const std::string& text, const std::string& source, LightLog* log,
                    JournalReadReport* report, std::vector<JournalEntry>* entries) {
  *report = JournalReadReport{};
  std::string frames = "{\"frames\":[";
  std::vector<JournalEntry> parsed;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    if (end == std::string::npos) {  // no newline: the write was cut
      report->torn_tail = true;
      break;
    }
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    const std::string at = source + ": line " + std::to_string(report->lines + 1);
    if (j.is_discarded() || !j.is_object())
      return Status::InvalidInput(at + " is not a JSON object");
    JournalEntry e;
    const auto seq = j.find("sequence");
    const auto ts = j.find("timestamp_s");
    if (seq == j.end() || !seq->is_number_integer() || *seq < 0 || ts == j.end() ||
        !ts->is_number())
      return Status::InvalidInput(at + " has no sequence or timestamp_s");
    e.sequence = seq->get<int64_t>();
    e.timestamp_s = ts->get<double>();
    if (e.sequence < report->next_sequence)
      return Status::InvalidInput(at + ": sequence " + std::to_string(e.sequence) + " after " +
                                  std::to_string(report->next_sequence - 1));
    report->next_sequence = e.sequence + 1;
    if (report->lines > 0) frames += ",";
    frames += line;
    ++report->lines;
    parsed.push_back(e);
  }
  frames += "]}";
  if (Status s = ParseLightLog(frames, source, log); !s.ok()) return s;
  for (size_t i = 0; i < log->frames.size(); ++i) {
    const LightLogEntry& f = log->frames[i];
    if (f.accepted) {
      ++report->accepted;
      if (f.frame.empty() || f.frame.find('/') != std::string::npos)
        return Status::InvalidInput(source + ": line " + std::to_string(i + 1) +
                                    " names no frame file inside frames/");
    } else {
      ++report->rejected[f.why.empty() ? "unknown" : f.why];
    }
    parsed[i].light = f;
  }
  if (entries) *entries = std::move(parsed);
  return Status::Ok();
}

Status ReadSessionJournal(const std::string& dir, LightLog* log, JournalReadReport* report,
                          std::vector<JournalEntry>* entries) {
  const std::string path = SessionFile(dir, "journal.jsonl");
  std::string text;
  if (!fs::exists(path)) return Status::NotFound(dir + " has no journal.jsonl");
  if (Status s = ReadFile(path, &text); !s.ok()) return s;
  return ParseJournal(text, path, log, report, entries);
}

Status ReadSessionFolder(const std::string& dir, SessionContents* c) {
  if (!fs::is_directory(dir)) return Status::NotFound(dir + ": no such session folder");
  if (Status s = ReadRig(SessionFile(dir, "rig.json"), &c->rig); !s.ok()) return s;
  if (fs::exists(SessionFile(dir, "journal.jsonl"))) {
    JournalReadReport report;
    c->log_file = SessionFile(dir, "journal.jsonl");
    if (Status s = ReadSessionJournal(dir, &c->log, &report); !s.ok()) return s;
  } else {
    c->log_file = SessionFile(dir, "track.json");
    std::string text;
    if (!fs::exists(c->log_file))
      return Status::NotFound(dir + " has neither journal.jsonl nor track.json: not a session");
    if (Status s = ReadFile(c->log_file, &text); !s.ok()) return s;
    if (Status s = ParseLightLog(text, c->log_file, &c->log); !s.ok()) return s;
  }
  c->ambient.clear();
  for (const std::string& f : SessionAmbientFrameFiles(dir)) {
    c->ambient.emplace_back();
    if (Status s = ReadFrameFile(f, &c->ambient.back()); !s.ok()) return s;
  }
  return Status::Ok();
}

std::vector<std::string> SessionAmbientFrameFiles(const std::string& dir) {
  std::vector<std::string> files;
  const std::string ambient = SessionFile(dir, "ambient");
  std::error_code ec;
  if (!fs::is_directory(ambient, ec)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(ambient, ec))
    if (e.path().extension() == ".png") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

Status LoadSessionFrame(const std::string& dir, const LightLogEntry& entry, Frame* frame) {
  return ReadFrameFile(SessionFile(dir, "frames/" + entry.frame), frame);
}

SessionWriter::~SessionWriter() {
  if (journal_fd_ >= 0) ::close(journal_fd_);
}

Status SessionWriter::Create(const std::string& dir, const SessionInfo& info, const Rig& rig) {
  if (fs::exists(SessionFile(dir, "session.json")))
    return Status::InvalidInput(dir +
                                " already holds a capture session: give --resume to go on, "
                                "or another --out");
  std::error_code ec;
  fs::create_directories(SessionFile(dir, "frames"), ec);
  if (ec) return Status::IoError("cannot create " + dir + "/frames: " + ec.message());
  if (info.frame_format != "tiff" && info.frame_format != "png")
    return Status::InvalidInput("the frame format must be tiff or png");
  dir_ = dir;
  frame_ext_ = info.frame_format == "png" ? ".png" : ".tif";
  SessionInfo with_rig = info;
  with_rig.rig_crc32 = RigChecksum(rig);
  if (Status s = WriteRig(SessionFile(dir, "rig.json"), rig); !s.ok()) return s;
  if (Status s =
          WriteFileAtomically(SessionFile(dir, "session.json"), InfoJson(with_rig).dump(2) + "\n");
      !s.ok())
    return s;
  return OpenJournal(0);
}

Status SessionWriter::Resume(const std::string& dir, const SessionInfo& info, const Rig& rig,
                             JournalReadReport* report) {
  SessionInfo held;
  if (Status s = ReadSessionInfo(dir, &held); !s.ok()) return s;
  if (held.rig_crc32 != RigChecksum(rig))
    return Status::InvalidInput(dir + " was captured with another rig (rig.json checksum " +
                                held.rig_crc32 + "): resume with the session's own " +
                                SessionFile(dir, "rig.json"));
  if (info.camera.width > 0 && !(held.camera == info.camera))
    return Status::InvalidInput(
        dir + " was captured at " + std::to_string(held.camera.width) + "x" +
        std::to_string(held.camera.height) + ", " + std::to_string(held.camera.bit_depth) +
        " bit, " + std::to_string(held.camera.channels) + " channel(s): this camera differs");
  dir_ = dir;
  frame_ext_ = held.frame_format == "png" ? ".png" : ".tif";
  LightLog log;
  const std::string path = SessionFile(dir, "journal.jsonl");
  std::string text;
  if (fs::exists(path))
    if (Status s = ReadFile(path, &text); !s.ok()) return s;
  if (Status s = ParseJournal(text, path, &log, report); !s.ok()) return s;
  next_sequence_ = report->next_sequence;
  const size_t keep = report->torn_tail ? text.rfind('\n') + 1 : text.size();
  return OpenJournal(static_cast<off_t>(text.empty() ? 0 : keep));
}

Status SessionWriter::OpenJournal(off_t keep_bytes) {
  const std::string path = SessionFile(dir_, "journal.jsonl");
  journal_fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (journal_fd_ < 0) return Status::IoError(Errno("cannot open " + path));
  // A torn tail is cut, so the next line starts on a line of its own.
  if (::ftruncate(journal_fd_, keep_bytes) != 0 || ::lseek(journal_fd_, 0, SEEK_END) < 0)
    return Status::IoError(Errno("cannot position " + path));
  return Status::Ok();
}

Status SessionWriter::Append(const std::string& line, bool sync) {
  if (journal_fd_ < 0) return Status::Internal("the session's journal is not open");
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(journal_fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Status::IoError(Errno("cannot append to " + dir_ + "/journal.jsonl"));
    done += static_cast<size_t>(n);
  }
  if (sync && ::fdatasync(journal_fd_) != 0)
    return Status::IoError(Errno("cannot sync " + dir_ + "/journal.jsonl"));
  return Status::Ok();
}

Status SessionWriter::Accept(const Frame& frame, const FrameTrack& track, JournalEntry* entry) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06lld%s", static_cast<long long>(next_sequence_),
                frame_ext_.c_str());
  entry->sequence = next_sequence_;
  entry->light.frame = name;
  entry->light.accepted = true;
  if (Status s = WriteFrameFile(SessionFile(dir_, std::string("frames/") + name), frame); !s.ok())
    return s;
  if (Status s = Append(LineOf(track, *entry), true); !s.ok()) return s;
  ++next_sequence_;
  return Status::Ok();
}

Status SessionWriter::Reject(const FrameTrack& track, JournalEntry* entry) {
  entry->sequence = next_sequence_++;
  entry->light.frame.clear();
  entry->light.accepted = false;
  return Append(LineOf(track, *entry), false);
}

Status SessionWriter::Finish() {
  if (journal_fd_ >= 0 && ::fdatasync(journal_fd_) != 0)
    return Status::IoError(Errno("cannot sync " + dir_ + "/journal.jsonl"));
  std::string text;
  if (Status s = ReadFile(SessionFile(dir_, "journal.jsonl"), &text); !s.ok()) return s;
  Json report;
  report["mode"] = "live";
  report["frames"] = Json::array();
  int accepted = 0;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    Json line = Json::parse(text.substr(start, end - start), nullptr, false);
    start = end + 1;
    if (line.is_discarded()) continue;  // ReadSessionJournal names it; track.json keeps the rest
    accepted += line.is_object() && line.contains("status") && line["status"] == "accepted";
    report["frames"].push_back(std::move(line));
  }
  report["tracked"] = accepted;
  report["images"] = report["frames"].size();
  return WriteFileAtomically(SessionFile(dir_, "track.json"), report.dump(1) + "\n");
}

}  // namespace pif
