// `pif calibrate camera`: the camera's intrinsics from board images, a focal length, or
// orthographic, into rig.json (docs/calibration.md).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>

#include "apps/calibrate_parts.h"
#include "apps/command.h"
#include "calibration/board/board.h"
#include "calibration/board/table_plane.h"
#include "calibration/image_io.h"
#include "calibration/rig.h"
#include "capture/chain_calibrate.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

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

}  // namespace

std::unique_ptr<Command> MakeCalibrateCameraCommand() {
  return std::make_unique<CalibrateCameraCommand>();
}

}  // namespace pif
