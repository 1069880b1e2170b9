#include "pif/io/relight_folder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"
#include "pif/io/image_file.h"
#include "pif/io/staged_folder.h"

namespace pif {
namespace {

std::string PlaneName(int j) { return "plane_" + std::to_string(j) + ".jpg"; }

// The JPEG of coefficient j: R, G, B = the quantised planes 3 j, 3 j + 1, 3 j + 2.
Status WritePlaneJpeg(const std::string& path, const RtiHshImage& image, int j,
                      const std::vector<RelightPlaneQuant>& quant, int quality) {
  cv::Mat m(image.height(), image.width(), CV_8UC3);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      for (int c = 0; c < 3; ++c) {
        const RelightPlaneQuant& q = quant[3 * j + c];
        const float tex = image.coeffs.at(x, y, c * kHshTerms9 + j) / q.scale + q.bias;
        m.ptr<uint8_t>(y)[3 * x + 2 - c] =
            static_cast<uint8_t>(std::lround(std::clamp(tex, 0.0f, 1.0f) * 255.0f));
      }
    }
  }
  std::vector<uint8_t> bytes;
  if (Status s = EncodeJpeg(m, quality, &bytes); !s.ok()) return s;
  return WriteFileAtomically(path,
                             std::string_view(reinterpret_cast<char*>(bytes.data()), bytes.size()));
}

Status Bad(const std::string& dir, const std::string& what) {
  return Status::InvalidInput(dir + "/info.json: " + what);
}

// Checks info.json's fields: size and the 27 scale/bias pairs. May throw nlohmann's type_error
// (value() of a key of another type).
Status ParseInfo(const nlohmann::json& j, const std::string& dir, int* width, int* height,
                 std::vector<RelightPlaneQuant>* quant) {
  if (!j.is_object()) return Bad(dir, "not a JSON object");
  if (j.value("type", "") != "hsh" || j.value("colorspace", "") != "rgb" ||
      j.value("nplanes", 0) != kRelightHshPlanes) {
    return Bad(dir, "only type 'hsh', colorspace 'rgb', nplanes 27 is supported");
  }
  *width = j.value("width", 0), *height = j.value("height", 0);
  if (*width <= 0 || *height <= 0) return Bad(dir, "width and height must be positive");
  const nlohmann::json& m =
      j.contains("materials") && j["materials"].is_array() && !j["materials"].empty()
          ? j["materials"][0]
          : nlohmann::json();
  if (!m.is_object() || !m.contains("scale") || !m.contains("bias") || !m["scale"].is_array() ||
      !m["bias"].is_array() || m["scale"].size() != kRelightHshPlanes ||
      m["bias"].size() != kRelightHshPlanes) {
    return Bad(dir, "materials[0] must hold 27 scale and 27 bias numbers");
  }
  quant->resize(kRelightHshPlanes);
  for (int p = 0; p < kRelightHshPlanes; ++p) {
    if (!m["scale"][p].is_number() || !m["bias"][p].is_number())
      return Bad(dir, "non-numeric scale/bias");
    (*quant)[p] = {m["scale"][p].get<float>(), m["bias"][p].get<float>()};
  }
  return Status::Ok();
}

// Reads and checks info.json.
Status ReadInfo(const std::string& dir, int* width, int* height,
                std::vector<RelightPlaneQuant>* quant) {
  std::string text;
  Status s = ReadFile(dir + "/info.json", &text);
  if (!s.ok()) return s;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  try {
    return ParseInfo(j, dir, width, height, quant);
  } catch (const nlohmann::json::exception&) {
    return Bad(dir, "a field of the wrong type (type, colorspace, nplanes, width, height)");
  }
}

}  // namespace

bool RelightFolderOptions::Check(std::string* why) const {
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return *why = "jpeg_quality must be in [1, 100]", false;
  return true;
}

std::vector<RelightPlaneQuant> RelightQuantisation(const RtiHshImage& image) {
  std::vector<RelightPlaneQuant> quant(kRelightHshPlanes);
  for (int j = 0; j < kHshTerms9; ++j) {
    for (int c = 0; c < 3; ++c) {
      const float* p = image.coeffs.plane(c * kHshTerms9 + j);
      const auto [lo, hi] = std::minmax_element(p, p + image.coeffs.plane_size());
      RelightPlaneQuant& q = quant[3 * j + c];
      q.scale = *hi > *lo ? *hi - *lo : 1.0f;
      q.bias = -*lo / q.scale;
    }
  }
  return quant;
}

std::string RelightInfoJson(const RtiHshImage& image, const std::vector<RelightPlaneQuant>& quant,
                            const RelightFolderOptions& options) {
  nlohmann::json scale = nlohmann::json::array(), bias = nlohmann::json::array();
  for (const RelightPlaneQuant& q : quant) scale.push_back(q.scale), bias.push_back(q.bias);
  nlohmann::json j = {{"width", image.width()},
                      {"height", image.height()},
                      {"format", "jpg"},
                      {"type", "hsh"},
                      {"colorspace", "rgb"},
                      {"nplanes", kRelightHshPlanes},
                      {"quality", options.jpeg_quality},
                      {"materials", nlohmann::json::array({{{"scale", scale}, {"bias", bias}}})}};
  if (!image.comments.empty()) j["pif_export"] = image.comments;
  return j.dump(1) + "\n";
}

Status WriteRelightFolder(const std::string& dir, const RtiHshImage& image,
                          const RelightFolderOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("relight folder: " + why);
  if (image.terms != kHshTerms9 || image.coeffs.empty() || image.coeffs.planes() != 27) {
    return Status::InvalidInput("relight folder: needs a 9-term HSH image (OpenLIME evaluates 9)");
  }
  StagedFolder folder;
  Status s = folder.Open(dir);
  if (!s.ok()) return s;
  const std::vector<RelightPlaneQuant> quant = RelightQuantisation(image);
  if (!(s = WriteFileAtomically(folder.PathOf("info.json"), RelightInfoJson(image, quant, options)))
           .ok())
    return s;
  for (int j = 0; j < kHshTerms9; ++j) {
    if (!(s = WritePlaneJpeg(folder.PathOf(PlaneName(j)), image, j, quant, options.jpeg_quality))
             .ok())
      return s;
  }
  return folder.Commit();
}

Status ReadRelightFolder(const std::string& dir, RtiHshImage* image) {
  int width = 0, height = 0;
  std::vector<RelightPlaneQuant> quant;
  Status s = ReadInfo(dir, &width, &height, &quant);
  if (!s.ok()) return s;
  image->terms = kHshTerms9;
  image->comments.clear();
  image->coeffs = PlanarImage(width, height, kRelightHshPlanes);
  for (int j = 0; j < kHshTerms9; ++j) {
    LoadedImage plane;
    if (!(s = ReadImage(dir + "/" + PlaneName(j), &plane)).ok()) return s;
    if (plane.pixels.width() != width || plane.pixels.height() != height ||
        plane.pixels.planes() != 3) {
      return Status::InvalidInput(dir + "/" + PlaneName(j) + ": not a " + std::to_string(width) +
                                  "x" + std::to_string(height) + " RGB image");
    }
    for (int c = 0; c < 3; ++c) {
      const RelightPlaneQuant& q = quant[3 * j + c];
      const float* src = plane.pixels.plane(c);
      float* dst = image->coeffs.plane(c * kHshTerms9 + j);
      for (size_t i = 0; i < plane.pixels.plane_size(); ++i) dst[i] = (src[i] - q.bias) * q.scale;
    }
  }
  return Status::Ok();
}

}  // namespace pif
