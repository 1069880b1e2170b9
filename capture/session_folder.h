#pragma once
// The capture session's folder: what `pif capture` writes and `pif build SESSION` reads.
//   session.json   the source, the camera's format and controls, the rig's checksum, the settings
//   rig.json       the rig the session is captured with (a copy)
//   frames/        every accepted frame as a 16-bit TIFF (or PNG), each written atomically
//   journal.jsonl  one line per frame seen (accepted or rejected and why), appended; a line is
//                  fsync'ed after its frame's file, so a kill loses at most the frame in flight
//   track.json     the light log (the `pif track --report` format), rewritten from the journal
//   ambient/       optional frames with the spotlight off (subtracted by the build)
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/light_log.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// The camera's format as the session's first frame had it.
struct SessionCamera {
  int width = 0, height = 0;  // pixels
  int channels = 0;           // 1 or 3
  int bit_depth = 0;          // 8..16
  std::string bayer;          // "" or the mosaic's pattern
  bool operator==(const SessionCamera& o) const {
    return width == o.width && height == o.height && channels == o.channels &&
           bit_depth == o.bit_depth && bayer == o.bayer;
  }
};

// What session.json holds.
struct SessionInfo {
  std::string source;       // the source spec, e.g. "v4l2:/dev/video0"
  std::string source_line;  // the source's Describe()
  SessionCamera camera;
  std::string rig_crc32;  // CRC-32 of the rig's JSON (hex): refuses another rig
  std::map<std::string, std::string> controls;  // what the camera reported (e.g. V4L2 readback)
  std::map<std::string, double> settings;       // e.g. target_gap_deg, min_separation_deg
  // How frames/ holds the frames: "tiff" (uncompressed: fast enough for video rates at 1080p) or
  // "png" (about a quarter smaller, ~15x slower to encode).
  std::string frame_format = "tiff";
};

// One journal line: a frame seen by the session.
struct JournalEntry {
  LightLogEntry light;     // frame file (accepted frames), accepted or why, direction, σ, exposure
  double timestamp_s = 0;  // start of exposure, seconds since the stream began
  int64_t sequence = 0;    // the session's frame counter (continues across --resume)
};

// What reading a journal found.
struct JournalReadReport {
  int lines = 0;           // complete lines read
  bool torn_tail = false;  // the last line was cut (a kill mid-write) and was dropped
  int accepted = 0;
  std::map<std::string, int> rejected;  // reason -> count
  int64_t next_sequence = 0;            // one past the largest sequence read
};

// The path of `name` inside the session folder `dir`.
std::string SessionFile(const std::string& dir, const std::string& name);

// Reads session.json. NotFound when the folder holds no session; InvalidInput naming the field.
Status ReadSessionInfo(const std::string& dir, SessionInfo* info);
// Parses session.json text (`source` names it in messages); never throws (fuzzed).
Status ParseSessionInfo(const std::string& text, const std::string& source, SessionInfo* info);

// Reads journal.jsonl into the light log (accepted and rejected frames in the order seen). A torn
// last line is dropped and reported; any other bad line is InvalidInput naming its number.
Status ReadSessionJournal(const std::string& dir, LightLog* log, JournalReadReport* report,
                          std::vector<JournalEntry>* entries = nullptr);

// Parses journal text (`source` names it in messages); the reader's core, fuzzed.
Status ParseJournal(const std::string& text, const std::string& source, LightLog* log,
                    JournalReadReport* report, std::vector<JournalEntry>* entries = nullptr);

// Writes a session folder: Create() a new one or Resume() one, then Accept()/Reject() frames in
// the order seen, then Finish(). Not thread-safe: one writer thread.
class SessionWriter {
 public:
  SessionWriter() = default;
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // Creates `dir` (refused when it already holds a session: use Resume), writes session.json and
  // rig.json, opens the journal.
  Status Create(const std::string& dir, const SessionInfo& info, const Rig& rig);
  // Reopens a session: refuses another rig (by checksum) or another camera format (`info`'s
  // camera, when known); the journal continues after its last complete line (a torn tail is cut).
  Status Resume(const std::string& dir, const SessionInfo& info, const Rig& rig,
                JournalReadReport* report);
  // Writes the frame (frames/frame_NNNNNN.tif or .png, atomically), then appends its line and
  // fsyncs.
  // Sets entry->light.frame to the file's name and entry->sequence.
  Status Accept(const Frame& frame, const FrameTrack& track, JournalEntry* entry);
  // Appends a rejected frame's line (synced with the next accepted frame, or by Finish()).
  Status Reject(const FrameTrack& track, JournalEntry* entry);
  // Syncs the journal and writes track.json from it (with the spot's cone when given).
  Status Finish();

  const std::string& dir() const { return dir_; }
  int64_t next_sequence() const { return next_sequence_; }

 private:
  Status OpenJournal(off_t keep_bytes);
  Status Append(const std::string& line, bool sync);

  std::string dir_;
  std::string frame_ext_ = ".tif";
  int journal_fd_ = -1;
  int64_t next_sequence_ = 0;
};

// A session folder read for the build: the rig, the light log (journal.jsonl, or track.json for a
// folder `pif run` wrote), the ambient frames (ambient/*.png, may be none).
struct SessionContents {
  Rig rig;
  LightLog log;
  std::vector<Frame> ambient;
  std::string log_file;  // which file the log came from
};
// Reads `dir`; NotFound/InvalidInput naming the missing or bad file.
Status ReadSessionFolder(const std::string& dir, SessionContents* contents);
// The session's spotlight-off frames (ambient/*.png, sorted; none without the folder).
std::vector<std::string> SessionAmbientFrameFiles(const std::string& dir);
// Loads an entry's frame from the session's frames/ folder.
Status LoadSessionFrame(const std::string& dir, const LightLogEntry& entry, Frame* frame);

// The CRC-32 (hex) of the rig's canonical JSON: the identity a resumed session checks.
std::string RigChecksum(const Rig& rig);

}  // namespace pif
