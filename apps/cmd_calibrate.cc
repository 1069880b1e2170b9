// `pif calibrate camera|spheres|response`: calibrates the rig once per setup, writing or updating
// rig.json (docs/rig-format.md) and printing a short report (or --json).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>
#include <sstream>

#include "apps/command.h"
#include "calibration/board.h"
#include "calibration/image_io.h"
#include "calibration/radiometry.h"
#include "calibration/rig.h"
#include "calibration/sphere_detect.h"
#include "calibration/table_plane.h"
#include "capture/chain_calibrate.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

// Parses "AxB" (e.g. "9x6", "36x24") into two numbers; false if malformed.
template <typename T>
bool ParsePair(const std::string& s, T* a, T* b) {
  const size_t x = s.find('x');
  if (x == std::string::npos) return false;
  std::istringstream sa(s.substr(0, x)), sb(s.substr(x + 1));
  return static_cast<bool>(sa >> *a) && sa.eof() && static_cast<bool>(sb >> *b) && sb.eof();
}

// Reads the rig when the file exists (else a fresh rig); `must_exist` makes a missing file an
// error.
Status LoadRig(const std::string& path, bool must_exist, Rig* rig) {
  if (std::filesystem::exists(path)) return ReadRig(path, rig);
  if (must_exist) {
    return Status::NotFound(path + " not found; run 'pif calibrate camera --rig " + path +
                            " ...' first");
  }
  *rig = Rig();
  return Status::Ok();
}

// ---- pif calibrate camera ------------------------------------------------------------------

// Options of `pif calibrate camera`.
struct CameraOptions {
  std::string rig = "rig.json";             // rig file written / updated
  std::vector<std::string> board_images;    // board views
  std::string board = "9x6";                // inner corners, cols x rows
  std::string board_type = "chessboard";    // "chessboard" or "charuco"
  double square_mm = 25;                    // square side, millimetres
  double marker_mm = 0;                     // ChArUco marker side, millimetres (0: 0.75 square)
  std::string dictionary = "DICT_5X5_100";  // ChArUco ArUco dictionary
  double focal_mm = 0;                      // lens focal length (with --sensor-mm and --size)
  std::string sensor_mm;                    // sensor size "WxH", millimetres
  std::string size;                         // image size "WxH", pixels
  bool orthographic = false;                // no calibration: orthographic camera
  double px_per_mm = 0;                     // orthographic scale; 0: unknown
  std::string table_board;                  // a frame with the board lying on the table
  double board_thickness_mm = 0;            // the table is this far below the board's top
  bool json = false;                        // print JSON
  CameraCalibrationOptions calib;           // view rejection

  bool Check(std::string* why) const {
    const int modes = !board_images.empty() + (focal_mm > 0) + orthographic;
    if (modes != 1) {
      return *why =
                 "give exactly one of --board-images, --focal-mm (with --sensor-mm, --size) or "
                 "--orthographic (with --size)",
             false;
    }
    if (!(square_mm > 0)) return *why = "--square-mm must be > 0", false;
    if (board_type != "chessboard" && board_type != "charuco") {
      return *why = "--board-type must be chessboard or charuco", false;
    }
    if (!(marker_mm >= 0)) return *why = "--marker-mm must be >= 0", false;
    if ((focal_mm > 0 || orthographic) && size.empty())
      return *why = "--size WxH is required", false;
    if (focal_mm > 0 && sensor_mm.empty()) return *why = "--sensor-mm WxH is required", false;
    if (!(px_per_mm >= 0)) return *why = "--px-per-mm must be >= 0", false;
    if (!(board_thickness_mm >= 0)) return *why = "--board-thickness-mm must be >= 0", false;
    return calib.Check(why);
  }
};

class CalibrateCameraCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    CameraOptions& o = options_;
    app->add_option("--rig", o.rig, "rig file to write or update")->capture_default_str();
    app->add_option("--board-images", o.board_images, "board images (15 or more views)");
    app->add_option("--board", o.board, "inner corners COLSxROWS")->capture_default_str();
    app->add_option("--board-type", o.board_type,
                    "chessboard, or charuco (markers in the white squares: partial views work)")
        ->capture_default_str();
    app->add_option("--square-mm", o.square_mm, "board square side, mm")->capture_default_str();
    app->add_option("--marker-mm", o.marker_mm, "ChArUco marker side, mm (0: 0.75 of a square)")
        ->capture_default_str();
    app->add_option("--dictionary", o.dictionary, "ChArUco marker dictionary (OpenCV name)")
        ->capture_default_str();
    app->add_option("--focal-mm", o.focal_mm, "lens focal length, mm (no board)");
    app->add_option("--sensor-mm", o.sensor_mm, "sensor size WxH, mm (with --focal-mm)");
    app->add_option("--size", o.size, "image size WxH, pixels (with --focal-mm/--orthographic)");
    app->add_flag("--orthographic", o.orthographic, "unknown camera: orthographic projection");
    app->add_option("--px-per-mm", o.px_per_mm, "orthographic scale, px/mm (0: unknown)");
    app->add_option("--table-board", o.table_board, "image of the board lying on the table");
    app->add_option("--board-thickness-mm", o.board_thickness_mm, "board thickness, mm");
    app->add_option("--max-view-rms-px", o.calib.max_view_rms_px, "reject views above this RMS")
        ->capture_default_str();
    app->add_flag("--json", o.json, "print the report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Rig rig;
    Status st = LoadRig(options_.rig, false, &rig);
    if (!st.ok()) return st;
    BoardSpec board;
    if (!ParsePair(options_.board, &board.cols, &board.rows)) {
      return Status::InvalidInput("--board must be COLSxROWS, e.g. 9x6");
    }
    board.square_m = options_.square_mm * 1e-3;
    if (options_.board_type == "charuco") {
      board.type = BoardType::kCharuco;
      board.marker_m =
          (options_.marker_mm > 0 ? options_.marker_mm : 0.75 * options_.square_mm) * 1e-3;
      board.dictionary = options_.dictionary;
    }
    if (!board.Check(&why)) return Status::InvalidInput(why);
    Json report;
    if (!options_.board_images.empty()) {
      st = FromBoard(board, &rig.camera, &report);
    } else {
      st = FromSize(&rig.camera);
    }
    if (!st.ok()) return st;
    if (!options_.table_board.empty()) {
      st = TableFromBoard(board, &rig);
      if (!st.ok()) return st;
    }
    st = WriteRig(options_.rig, rig);
    if (!st.ok()) return st;
    const Camera& c = rig.camera;
    report["rig"] = options_.rig;
    report["projection"] = ProjectionName(c.projection);
    report["fx_px"] = c.fx_px;
    report["fy_px"] = c.fy_px;
    report["cx_px"] = c.cx_px;
    report["cy_px"] = c.cy_px;
    if (options_.json) {
      ctx.out << report.dump(2) << "\n";
    } else {
      ctx.out << "camera " << c.width_px << "x" << c.height_px << " "
              << ProjectionName(c.projection) << ": fx " << c.fx_px << " fy " << c.fy_px << " cx "
              << c.cx_px << " cy " << c.cy_px << " px";
      if (report.contains("rms_px")) {
        ctx.out << ", rms " << c.rms_px << " px over " << report["views_used"].size() << " views ("
                << report["views_rejected"].size() << " rejected)";
      }
      ctx.out << "\nwrote " << options_.rig << "\n";
    }
    return Status::Ok();
  }

 private:
  Status FromBoard(const BoardSpec& board, Camera* camera, Json* report) {
    CameraCalibrationResult result;
    BoardViewsReport used;
    Status st =
        CalibrateCameraFromFiles(options_.board_images, board, options_.calib, &result, &used);
    if (!st.ok()) return st;
    *camera = result.camera;
    (*report)["rms_px"] = result.camera.rms_px;
    (*report)["views_used"] = Json::array();
    for (const BoardViewsReport::View& v : used.used)
      (*report)["views_used"].push_back({{"image", options_.board_images[v.index]},
                                         {"rms_px", v.rms_px},
                                         {"corners", v.corners}});
    (*report)["views_rejected"] = Json::array();
    for (int f : used.rejected) (*report)["views_rejected"].push_back(options_.board_images[f]);
    (*report)["board_not_found"] = Json::array();
    for (int f : used.not_found) (*report)["board_not_found"].push_back(options_.board_images[f]);
    (*report)["board_type"] = options_.board_type;
    (*report)["intrinsics_std_px"] = result.camera.intrinsics_std;
    return Status::Ok();
  }

  Status FromSize(Camera* camera) {
    int w = 0, h = 0;
    if (!ParsePair(options_.size, &w, &h) || w <= 0 || h <= 0) {
      return Status::InvalidInput("--size must be WxH in pixels, e.g. 1920x1080");
    }
    if (options_.orthographic) {
      *camera = OrthographicCamera(w, h, options_.px_per_mm > 0 ? options_.px_per_mm * 1e3 : 1.0);
      return Status::Ok();
    }
    double sw = 0, sh = 0;
    if (!ParsePair(options_.sensor_mm, &sw, &sh) || !(sw > 0) || !(sh > 0)) {
      return Status::InvalidInput("--sensor-mm must be WxH in millimetres, e.g. 36x24");
    }
    *camera = CameraFromFocalLength(options_.focal_mm, sw, sh, w, h);
    return Status::Ok();
  }

  Status TableFromBoard(const BoardSpec& board, Rig* rig) {
    cv::Mat g;
    Status st = ReadGrayImage(options_.table_board, &g);
    if (!st.ok()) return st;
    st = CheckImageSize(*rig, g.cols, g.rows);
    if (!st.ok()) return Status(st.code(), options_.table_board + ": " + st.message());
    cv::Mat g8;
    g.convertTo(g8, CV_8UC1, 255.0);
    const std::optional<BoardObservation> view = DetectBoard(g8, board);
    if (!view) {
      return Status::InvalidInput("no " + options_.board + " " + options_.board_type +
                                  " found in " + options_.table_board +
                                  "; lay the whole board flat in view");
    }
    const Eigen::Isometry3d cam_from_board =
        EstimateBoardPose(rig->camera, board, view->corners_px, view->ids);
    RigTable t;
    t.plane = PlaneFromBoardPose(cam_from_board, options_.board_thickness_mm * 1e-3);
    t.cam_from_table = CamFromTable(t.plane, cam_from_board.translation());
    t.source = "board";
    rig->table = t;
    return Status::Ok();
  }

  CameraOptions options_;
};

// ---- pif calibrate spheres -----------------------------------------------------------------

// Options of `pif calibrate spheres`.
struct SpheresOptions {
  std::string rig = "rig.json";     // rig file with the camera; spheres and table are written
  std::vector<std::string> images;  // frames of the static scene (several: median/max used)
  std::vector<double> radius_mm;    // one for all, or one per sphere (left to right); 0: unknown
  std::vector<std::string> kinds;   // override the detected kinds, left to right
  std::string mask;                 // non-zero around each sphere, one region per sphere
  std::vector<std::string> guess;   // approximate spheres "x,y,r" (pixels), one per sphere
  std::string review;               // PNG with the fitted outlines drawn
  bool keep_table = false;          // hold the rig's table plane (e.g. from a board) fixed
  int spheres = 0;                  // how many spheres the scene holds; 0: as many values as
                                    // --radius-mm or --kinds has (if more than one), else any
  bool json = false;                // print JSON
  SphereDetectOptions detect;       // detection
  SphereCalibrationOptions fit;     // edges and refinement

  bool Check(std::string* why) const {
    if (images.empty()) return *why = "--images is required (frames showing the spheres)", false;
    if (radius_mm.empty()) return *why = "--radius-mm is required (0 for unknown radii)", false;
    for (double r : radius_mm) {
      if (!(r >= 0)) return *why = "--radius-mm values must be >= 0 (0: unknown)", false;
    }
    if (!guess.empty() && !mask.empty()) return *why = "give --mask or --guess, not both", false;
    if (spheres < 0) return *why = "--spheres must be >= 0 (0: from --radius-mm or --kinds)", false;
    return detect.Check(why) && fit.Check(why);
  }
};

// The mask of `pif calibrate spheres --guess`: a disc 1.25 times each guessed radius, so the
// detection searches one sphere near each guess. InvalidInput for a malformed guess.
Status MaskFromGuesses(const std::vector<std::string>& guesses, cv::Size size, cv::Mat* mask) {
  *mask = cv::Mat::zeros(size, CV_8UC1);
  for (const std::string& g : guesses) {
    double x, y, r;
    char tail;
    if (std::sscanf(g.c_str(), "%lf,%lf,%lf%c", &x, &y, &r, &tail) != 3 || !(r >= 3) ||
        !(x >= 0 && y >= 0 && x < size.width && y < size.height)) {
      return Status::InvalidInput("--guess '" + g +
                                  "': want x,y,r in pixels (centre inside the image, r >= 3)");
    }
    const double reach = 1.25 * r;
    for (int py = std::max(0, int(y - reach)); py <= std::min(size.height - 1, int(y + reach));
         ++py) {
      for (int px = std::max(0, int(x - reach)); px <= std::min(size.width - 1, int(x + reach));
           ++px) {
        if (std::hypot(px - x, py - y) <= reach) mask->at<uint8_t>(py, px) = 255;
      }
    }
  }
  return Status::Ok();
}

class CalibrateSpheresCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    SpheresOptions& o = options_;
    app->add_option("--rig", o.rig, "rig file with the camera (updated)")->capture_default_str();
    app->add_option("--images", o.images, "frames of the static scene");
    app->add_option("--radius-mm", o.radius_mm,
                    "sphere radius, mm: one for all or one per sphere "
                    "left to right; 0 = unknown (from the table)")
        ->delimiter(',');
    app->add_option("--kinds", o.kinds,
                    "sphere kinds left to right: mirror, glossy_black, "
                    "matte_white, unknown")
        ->delimiter(',');
    app->add_option("--mask", o.mask, "mask image: non-zero around each sphere");
    app->add_option("--guess", o.guess,
                    "approximate sphere x,y,r in pixels (repeat per sphere; instead of --mask)");
    app->add_option("--review", o.review, "write a review PNG with the fitted outlines");
    app->add_flag("--keep-table", o.keep_table, "hold the rig's table plane fixed");
    app->add_option("--spheres", o.spheres,
                    "how many spheres the scene holds (the best candidates are kept); "
                    "0: one per --radius-mm or --kinds value when several are given")
        ->capture_default_str();
    app->add_option("--min-radius-px", o.detect.min_radius_px, "smallest sphere radius, px")
        ->capture_default_str();
    app->add_option("--max-radius-px", o.detect.max_radius_px, "largest sphere radius, px (0 auto)")
        ->capture_default_str();
    app->add_flag("--json", o.json, "print the report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Rig rig;
    Status st = LoadRig(options_.rig, true, &rig);
    if (!st.ok()) return st;
    std::vector<cv::Mat> frames, clipped;  // grey frames; where a colour channel clipped
    st = ReadGrayFrames(options_.images, &frames, &clipped);
    if (!st.ok()) return st;
    st = CheckImageSize(rig, frames[0].cols, frames[0].rows);
    if (!st.ok()) return Status(st.code(), options_.images[0] + ": " + st.message());
    RigSpheresOptions spheres;
    for (double r_mm : options_.radius_mm) spheres.radius_m.push_back(r_mm * 1e-3);
    spheres.kinds = options_.kinds;
    spheres.spheres = options_.spheres;
    spheres.keep_table = options_.keep_table;
    spheres.detect = options_.detect;
    spheres.fit = options_.fit;
    if (!options_.mask.empty()) {
      cv::Mat m;
      st = ReadGrayImage(options_.mask, &m);
      if (!st.ok()) return st;
      spheres.mask = m > 0.5 / 255;
    }
    if (!options_.guess.empty()) {
      st = MaskFromGuesses(options_.guess, frames[0].size(), &spheres.mask);
      if (!st.ok()) return st;
    }
    RigSpheresResult found;
    st = CalibrateRigSpheres(frames, clipped, spheres, &rig, &found);
    if (!st.ok()) return st;
    const SphereCalibration& cal = found.calibration;
    st = WriteRig(options_.rig, rig);
    if (!st.ok()) return st;
    if (!options_.review.empty()) {
      st =
          WritePng(options_.review, DrawSphereReview(PixelMedian(frames), rig.camera, rig.spheres));
      if (!st.ok()) return st;
    }
    Report(rig, cal, ctx);
    return Status::Ok();
  }

 private:
  void Report(const Rig& rig, const SphereCalibration& cal, CommandContext& ctx) const {
    Json j;
    j["rig"] = options_.rig;
    j["refinement"] = cal.summary.BriefReport();
    j["spheres"] = Json::array();
    for (size_t i = 0; i < rig.spheres.size(); ++i) {
      const RigSphere& s = rig.spheres[i];
      const auto& reflection = cal.reflection.at(i);
      j["spheres"].push_back(
          {{"kind", SphereKindName(s.kind)},
           {"outline_from", reflection ? "reflection" : "silhouette"},
           {"reflectance", reflection ? reflection->reflectance : 0.0},
           {"center_in_cam_m", {s.center_in_cam.x(), s.center_in_cam.y(), s.center_in_cam.z()}},
           {"center_std_mm", std::sqrt(s.center_cov.trace()) * 1e3},
           {"radius_mm", s.radius * 1e3},
           {"radius_std_mm", s.radius_std * 1e3},
           {"ellipse_center_px", {s.ellipse.center_px.x(), s.ellipse.center_px.y()}},
           {"fit_rms_px", s.fit_rms_px}});
    }
    if (rig.table) {
      j["table"] = {{"normal_in_cam",
                     {rig.table->plane.normal_in_cam.x(), rig.table->plane.normal_in_cam.y(),
                      rig.table->plane.normal_in_cam.z()}},
                    {"distance_m", rig.table->plane.distance},
                    {"normal_std_deg", rig.table->normal_std_deg},
                    {"source", rig.table->source}};
    }
    j["notes"] = cal.notes;
    if (options_.json) {
      ctx.out << j.dump(2) << "\n";
      return;
    }
    ctx.out << rig.spheres.size() << " spheres (" << cal.summary.BriefReport() << ")\n";
    for (size_t i = 0; i < rig.spheres.size(); ++i) {
      const RigSphere& s = rig.spheres[i];
      ctx.out << "  " << i + 1 << " " << SphereKindName(s.kind) << ": centre ("
              << s.center_in_cam.x() * 1e3 << ", " << s.center_in_cam.y() * 1e3 << ", "
              << s.center_in_cam.z() * 1e3 << ") mm +- " << std::sqrt(s.center_cov.trace()) * 1e3
              << " mm, radius " << s.radius * 1e3 << " mm" << (s.radius_known ? "" : " (solved)")
              << ", outline rms " << s.fit_rms_px << " px";
      if (cal.reflection.at(i)) {
        ctx.out << ", outline from its reflection of the table (R "
                << cal.reflection[i]->reflectance << ")";
      }
      ctx.out << "\n";
    }
    for (const std::string& note : cal.notes) ctx.out << "  note: " << note << "\n";
    if (rig.table) {
      ctx.out << "  table (" << rig.table->source << "): distance " << rig.table->plane.distance
              << " m, normal +- " << rig.table->normal_std_deg << " deg\n";
    }
    ctx.out << "wrote " << options_.rig
            << (options_.review.empty() ? "" : " and " + options_.review) << "\n";
  }

  SpheresOptions options_;
};

// ---- pif calibrate response ----------------------------------------------------------------

// Options of `pif calibrate response`.
struct ResponseOptions {
  std::string rig = "rig.json";      // rig file (updated; created if missing)
  std::string curve;                 // linear, srgb or gamma (no bracket)
  double gamma = 2.2;                // exponent of --curve gamma
  std::vector<std::string> bracket;  // exposure bracket of a static scene
  std::vector<double> exposures_ms;  // exposure of each bracket image, ms
  std::vector<std::string> dark;     // dark frames (lens capped) for the black level
  bool json = false;                 // print JSON
  ResponseFitOptions fit;            // the Ceres fit for 16-bit/float brackets

  bool Check(std::string* why) const {
    if (curve.empty() == bracket.empty() && dark.empty()) {
      return *why = "give --curve or --bracket (with --exposures-ms), and/or --dark", false;
    }
    if (!curve.empty() && !bracket.empty())
      return *why = "give --curve or --bracket, not both", false;
    if (!curve.empty() && curve != "linear" && curve != "srgb" && curve != "gamma") {
      return *why = "--curve must be linear, srgb or gamma", false;
    }
    if (!(gamma > 0)) return *why = "--gamma must be > 0", false;
    if (bracket.size() != exposures_ms.size()) {
      return *why = "--exposures-ms needs one value per --bracket image", false;
    }
    return fit.Check(why);
  }
};

class CalibrateResponseCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    ResponseOptions& o = options_;
    app->add_option("--rig", o.rig, "rig file to update")->capture_default_str();
    app->add_option("--curve", o.curve, "known response: linear, srgb or gamma");
    app->add_option("--gamma", o.gamma, "exponent of --curve gamma")->capture_default_str();
    app->add_option("--bracket", o.bracket, "exposure bracket images of a static scene");
    app->add_option("--exposures-ms", o.exposures_ms, "exposure of each bracket image, ms")
        ->delimiter(',');
    app->add_option("--dark", o.dark, "dark frames (lens capped) for the black level");
    app->add_option("--degree", o.fit.degree, "polynomial degree of the 16-bit fit")
        ->capture_default_str();
    app->add_flag("--json", o.json, "print the report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Rig rig;
    Status st = LoadRig(options_.rig, false, &rig);
    if (!st.ok()) return st;
    Response& r = rig.response;
    if (!options_.curve.empty()) {
      ParseResponseKind(options_.curve, &r.kind);
      r.gamma = options_.gamma;
    }
    if (!options_.bracket.empty()) {
      std::vector<cv::Mat> images;
      std::vector<double> times;
      for (size_t i = 0; i < options_.bracket.size(); ++i) {
        cv::Mat m;
        st = ReadRawImage(options_.bracket[i], &m);
        if (!st.ok()) return st;
        images.push_back(m);
        times.push_back(options_.exposures_ms[i] * 1e-3);
      }
      const std::vector<double> black = r.black_level;
      st = CalibrateResponse(images, times, options_.fit, &r);
      if (!st.ok()) return st;
      r.black_level = black;
    }
    if (!options_.dark.empty()) {
      st = CalibrateBlackLevelFromFiles(options_.dark, &r);
      if (!st.ok()) return st;
    }
    if (rig.camera.width_px > 0 && !options_.bracket.empty()) {
      cv::Mat first;
      st = ReadRawImage(options_.bracket[0], &first);
      if (st.ok()) st = CheckImageSize(rig, first.cols, first.rows);
      if (!st.ok()) return st;
    }
    st = WriteRig(options_.rig, rig);
    if (!st.ok()) return st;
    Json j;
    j["rig"] = options_.rig;
    j["kind"] = ResponseKindName(r.kind);
    j["fit_rms"] = r.fit_rms;
    j["black_level"] = r.black_level;
    j["samples"] = Json::array();
    for (double code : {0.1, 0.25, 0.5, 0.75, 1.0}) {
      j["samples"].push_back({{"code", code}, {"linear", r.ToLinear(code)}});
    }
    if (options_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "response " << ResponseKindName(r.kind) << ": code 0.25 -> " << r.ToLinear(0.25)
              << ", 0.5 -> " << r.ToLinear(0.5) << ", 0.75 -> " << r.ToLinear(0.75);
      if (!r.black_level.empty()) ctx.out << "; black level " << r.black_level[0];
      ctx.out << "\nwrote " << options_.rig << "\n";
    }
    return Status::Ok();
  }

 private:
  ResponseOptions options_;
};

// ---- pif calibrate -------------------------------------------------------------------------

class CalibrateCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->require_subcommand(1, 1);
    Add(app, "camera", "camera intrinsics from board images, a focal length, or orthographic",
        std::make_unique<CalibrateCameraCommand>());
    Add(app, "spheres", "detect and locate the calibration spheres (and the table plane)",
        std::make_unique<CalibrateSpheresCommand>());
    Add(app, "response", "camera response, black level",
        std::make_unique<CalibrateResponseCommand>());
  }

  Status Run(CommandContext& ctx) override {
    for (size_t i = 0; i < subs_.size(); ++i) {
      if (subs_[i]->parsed()) return parts_[i]->Run(ctx);
    }
    return Status::InvalidInput("name what to calibrate: camera, spheres or response");
  }

 private:
  void Add(OptionSet* app, const char* name, const char* summary, std::unique_ptr<Command> cmd) {
    OptionSet* sub = app->add_subcommand(name, summary);
    cmd->AddOptions(sub);
    subs_.push_back(sub);
    parts_.push_back(std::move(cmd));
  }

  std::vector<std::unique_ptr<Command>> parts_;
  std::vector<OptionSet*> subs_;
};

}  // namespace

std::unique_ptr<Command> MakeCalibrateCommand() { return std::make_unique<CalibrateCommand>(); }

}  // namespace pif
