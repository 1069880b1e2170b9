#pragma once
// The synthetic tabletop scene: camera over a table, objects, calibration spheres, a handheld
// spotlight, a simple room environment, a sensor and the nuisances, each switchable. Table frame:
// origin on the table top, z up; camera frame: OpenCV. SI units (metres, seconds, radians) unless a
// suffix says otherwise. Documented field by field in docs/synth.md; JSON in scene_json.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "geometry/camera.h"
#include "geometry/sphere_kind.h"

namespace pif {

// Surface reflectance: Lambertian albedo plus a normalized Blinn-Phong lobe plus a perfect mirror.
struct Material {
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};  // diffuse albedo per channel, [0, 1]
  double specular = 0.0;                  // weight of the glossy lobe, [0, 1]
  double shininess = 50.0;                // Blinn-Phong exponent
  double mirror = 0.0;                    // perfect-mirror reflectance, [0, 1]
};

// The material a sphere kind stands for: the three calibration kinds have fixed materials
// (synth/scene.cc); kDiffuse and kUnknown a grey albedo 0.5.
Material MaterialOfKind(SphereKind kind);

// A sphere resting on (or floating over) the table.
struct SphereObject {
  std::string name;                                  // unique, e.g. "mirror_left"
  SphereKind kind = SphereKind::kDiffuse;            // calibration kind or plain object
  Eigen::Vector3d center_in_table{0.0, 0.0, 0.025};  // metres
  double radius = 0.025;                             // metres
  Material material;                                 // used for kDiffuse; set from kind otherwise
};

// A box standing on the table, turned by yaw about the table's z axis.
struct BoxObject {
  std::string name;
  Eigen::Vector3d center_in_table{0.0, 0.0, 0.03};  // metres
  Eigen::Vector3d half_size{0.03, 0.03, 0.03};      // metres
  double yaw_rad = 0.0;                             // rotation about table z
  Material material;
};

// One Gaussian bump of a relief: height * exp(-|xy - center|^2 / (2 sigma^2)).
struct ReliefBump {
  Eigen::Vector2d center{0.0, 0.0};  // metres, relative to the relief's centre
  double sigma = 0.01;               // metres
  double height = 0.005;             // metres (negative for a dent)
};

// A height field over a rectangle of the table: z = base_height + sum of bumps.
struct ReliefObject {
  std::string name;
  Eigen::Vector2d center_in_table{0.0, 0.0};  // metres
  Eigen::Vector2d half_size{0.05, 0.05};      // metres
  double base_height = 0.002;                 // metres above the table
  std::vector<ReliefBump> bumps;
  Material material;
};

// The table top: the plane z = 0 over a rectangle, with a checker texture and grain.
struct Table {
  Eigen::Vector2d half_size{0.6, 0.4};         // metres
  Eigen::Vector3d albedo_a{0.55, 0.42, 0.30};  // checker colour A
  Eigen::Vector3d albedo_b{0.45, 0.33, 0.22};  // checker colour B
  double checker_m = 0.05;                     // checker cell size, metres
  double specular = 0.05;                      // glossy lobe weight of the varnish
  double shininess = 20.0;                     // Blinn-Phong exponent of the varnish
};

// The handheld spotlight and the path a person walks with it.
struct HandheldLight {
  Eigen::Vector3d intensity_w_sr{1.0, 1.0, 1.0};  // on-axis radiant intensity per channel, W/sr
  double cone_inner_deg = 25.0;                   // full intensity inside this half angle
  double cone_outer_deg = 45.0;                   // zero intensity outside this half angle
  double emitter_radius_m = 0.01;                 // radius of the visible emitter (seen in mirrors)
  double emitter_radiance = 2000.0;               // radiance at the emitter's centre, W/(m^2 sr)
  Eigen::Vector3d target_in_table{0.0, 0.0, 0.0};  // where the person aims, roughly
  double aim_jitter_deg = 5.0;                     // random aim error
  double fps = 30.0;                               // frames per second
  double distance_min_m = 0.4;                     // path distance from the target, metres
  double distance_max_m = 1.5;
  double elevation_min_deg = 15.0;  // elevation over the table plane
  double elevation_max_deg = 80.0;
  double sweep_deg_per_s = 40.0;    // typical azimuth speed
  double pause_probability = 0.02;  // per frame: start a pause
  double sweep_probability = 0.02;  // per frame: start a fast sweep (x4 speed)
  double jitter_m = 0.003;          // hand tremor, metres (standard deviation per frame)
};

// The room the mirrors reflect: a constant background plus a window and a ceiling lamp.
struct Environment {
  Eigen::Vector3d background{0.02, 0.02, 0.025};       // radiance of the room, W/(m^2 sr)
  Eigen::Vector3d window_dir_in_table{0.8, 0.0, 0.6};  // centre direction of the window
  double window_half_width_deg = 15.0;
  double window_half_height_deg = 10.0;
  Eigen::Vector3d window_radiance{0.6, 0.65, 0.8};
  Eigen::Vector3d lamp_dir_in_table{-0.2, 0.3, 1.0};  // ceiling lamp direction
  double lamp_radius_deg = 3.0;
  Eigen::Vector3d lamp_radiance{3.0, 2.8, 2.4};
  Eigen::Vector3d ambient{0.01, 0.01, 0.01};  // uniform ambient radiance lighting diffuse surfaces
};

// Sensor: radiance -> electrons -> noise -> black level -> saturation -> bits -> response.
struct SensorModel {
  double exposure_s = 1.0 / 60.0;     // exposure time
  double electrons_per_unit = 1.5e6;  // electrons per (W/(m^2 sr)) * s reaching a pixel
  double full_well_e = 12000.0;       // saturation, electrons
  double read_noise_e = 4.0;          // read noise standard deviation, electrons
  int black_level_dn = 64;            // offset at the output bit depth
  int bit_depth = 12;                 // output bits, 8..16
  std::string response = "linear";    // "linear", "srgb" or "gamma"
  double gamma = 2.2;                 // for response "gamma": out = in^(1/gamma)
  std::string bayer = "RGGB";         // mosaic pattern when nuisances.bayer is on
};

// Switches for every nuisance; all on in the default scene except the Bayer mosaic.
struct Nuisances {
  bool distortion = true;          // lens distortion (off: ideal pinhole)
  bool shadows = true;             // shadow rays
  bool ambient = true;             // ambient light on diffuse surfaces
  bool environment = true;         // window/lamp/room in mirror reflections (off: black)
  bool spot_cone = true;           // spotlight cone falloff (off: isotropic point light)
  bool motion_blur = true;         // light moves during the exposure
  int blur_samples = 3;            // light samples over the exposure when motion_blur is on
  bool texture = true;             // table checker (off: uniform albedo_a)
  bool hand = true;                // a forearm crossing over a sphere in some frames
  double hand_probability = 0.01;  // per frame: start a hand episode
  bool emitter_visible = true;     // the emitter is visible directly and in mirrors
  bool shot_noise = true;          // Poisson noise in electrons
  bool read_noise = true;          // Gaussian read noise
  bool black_level = true;         // add the black level offset
  bool saturation = true;          // clip at full well
  bool bayer = false;              // Bayer mosaic (single plane)
};

// The whole scene.
struct Scene {
  std::string name = "tabletop";
  Camera camera = PinholeCamera(640, 480, 560.0);  // as built; Check() bounds it
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  Table table;
  std::vector<SphereObject> spheres;
  std::vector<BoxObject> boxes;
  std::vector<ReliefObject> reliefs;
  HandheldLight light;
  Environment environment;
  SensorModel sensor;
  Nuisances nuisances;
  int frames = 120;  // frames of the default capture

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
  // The camera as rendered: distortion zeroed when nuisances.distortion is off.
  Camera EffectiveCamera() const;
};

// A camera pose looking at `target_in_table` from `eye_in_table`, image "up" towards +y of the
// table when possible. Returns cam_from_table.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye_in_table,
                         const Eigen::Vector3d& target_in_table);

// The built-in default scene (also fixtures/tabletop.json): a 640x480 camera 0.9 m over a table,
// mirror, glossy black and matte white spheres, two boxes, a diffuse ball and a relief.
Scene DefaultScene();

// The spheres' radii (metres) and rig kind names, left to right in the image, as the person who set
// up the rig knows them (`pif calibrate spheres --radius-mm ... --kinds ...`).
std::vector<std::pair<double, std::string>> SphereRadiiAndKinds(const Scene& scene);

}  // namespace pif
