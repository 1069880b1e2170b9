#include "viewer/view_content.h"

#include <Imath/half.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pif/relight_local.h"
#include "pif/sh.h"

namespace pif {
namespace {

constexpr size_t kPixelBlock = 16384;  // pixels converted per GEMM: 16384 x K floats in flight

// Writes v as 4 little-endian bytes at p.
void PutU32(uint32_t v, char* p) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

// Reads 4 little-endian bytes at p.
uint32_t GetU32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<uint32_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

// Writes the half-float bits of v as 2 little-endian bytes at p.
void PutHalf(float v, char* p) {
  const uint16_t bits = Imath::half(v).bits();
  p[0] = static_cast<char>(bits & 0xff);
  p[1] = static_cast<char>(bits >> 8);
}

// Reads a little-endian half float at p.
float GetHalf(const char* p) {
  Imath::half h;
  h.setBits(static_cast<uint16_t>(static_cast<unsigned char>(p[0]) |
                                  (static_cast<unsigned char>(p[1]) << 8)));
  return static_cast<float>(h);
}

// Writes the c_sh of pixels [p0, p0 + rows) of channel c into the texel layers at `texels`.
void PutBlock(const Eigen::MatrixXf& c_sh, int c, size_t p0, int groups, size_t n, char* texels) {
  const int k = static_cast<int>(c_sh.cols());
  for (int g = 0; g < groups; ++g) {
    char* layer = texels + (static_cast<size_t>(c) * groups + g) * n * 8;
    for (Eigen::Index i = 0; i < c_sh.rows(); ++i) {
      for (int q = 0; q < 4; ++q) {
        const int kk = 4 * g + q;
        PutHalf(kk < k ? c_sh(i, kk) : 0.0f, layer + ((p0 + i) * 4 + q) * 2);
      }
    }
  }
}

}  // namespace

int ViewMapsLayers(int channels, int lmax) { return channels * ((ShCount(lmax) + 3) / 4); }

std::string EncodeViewMaps(const ShMaps& maps) {
  const int k = maps.coeff_count(), groups = (k + 3) / 4;
  const size_t n = maps.coeffs.plane_size();
  const int layers = ViewMapsLayers(maps.channels, maps.lmax);
  std::string out(kViewMapsHeaderBytes + layers * n * 8, '\0');
  std::memcpy(out.data(), kViewMapsMagic, 8);
  const uint32_t fields[6] = {
      static_cast<uint32_t>(maps.width()),  static_cast<uint32_t>(maps.height()),
      static_cast<uint32_t>(maps.channels), static_cast<uint32_t>(maps.lmax),
      static_cast<uint32_t>(groups),        kViewMapsFloat16};
  for (int i = 0; i < 6; ++i) PutU32(fields[i], out.data() + 8 + 4 * i);
  const ShMaps sh = ToShBasis(maps);  // the page evaluates plain SH
  char* texels = out.data() + kViewMapsHeaderBytes;
  using PlaneMatrix = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  for (int c = 0; c < sh.channels; ++c) {
    for (size_t p0 = 0; p0 < n; p0 += kPixelBlock) {
      const Eigen::Index rows = static_cast<Eigen::Index>(std::min(kPixelBlock, n - p0));
      PutBlock(PlaneMatrix(sh.map(c, 0) + p0, rows, k, Eigen::OuterStride<>(n)), c, p0, groups, n,
               texels);
    }
  }
  return out;
}

Status DecodeViewMaps(const std::string& bytes, ShMaps* maps) {
  if (bytes.size() < kViewMapsHeaderBytes || std::memcmp(bytes.data(), kViewMapsMagic, 8) != 0)
    return Status::InvalidInput("maps.bin: no PIFVIEW1 header");
  uint32_t f[6];
  for (int i = 0; i < 6; ++i) f[i] = GetU32(bytes.data() + 8 + 4 * i);
  if (f[2] < 1 || f[2] > 4 || f[3] > 15 || f[4] != (ShCount(f[3]) + 3u) / 4 ||
      f[5] != kViewMapsFloat16)
    return Status::InvalidInput("maps.bin: bad channels, lmax, groups or element type");
  const size_t n = static_cast<size_t>(f[0]) * f[1];
  if (f[0] > 65536 || f[1] > 65536 ||
      bytes.size() != kViewMapsHeaderBytes + static_cast<size_t>(f[2]) * f[4] * n * 8)
    return Status::InvalidInput("maps.bin: size does not match the header");
  *maps = ShMaps(static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2]),
                 static_cast<int>(f[3]));
  const char* texels = bytes.data() + kViewMapsHeaderBytes;
  for (int c = 0; c < maps->channels; ++c)
    for (int kk = 0; kk < maps->coeff_count(); ++kk) {
      const char* layer = texels + (static_cast<size_t>(c) * f[4] + kk / 4) * n * 8;
      float* dst = maps->map(c, kk);
      for (size_t p = 0; p < n; ++p) dst[p] = GetHalf(layer + (p * 4 + kk % 4) * 2);
    }
  return Status::Ok();
}

std::vector<Eigen::Vector3d> CoverageLightDirs(const std::string& metadata_json) {
  std::vector<Eigen::Vector3d> dirs;
  const nlohmann::json meta = nlohmann::json::parse(metadata_json, nullptr, false);
  if (!meta.is_object() || !meta.contains("light_dirs") || !meta["light_dirs"].is_array())
    return dirs;
  for (const nlohmann::json& d : meta["light_dirs"]) {
    if (!d.is_array() || d.size() != 3) continue;
    if (!d[0].is_number() || !d[1].is_number() || !d[2].is_number()) continue;
    const Eigen::Vector3d v(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
    const double norm = v.norm();
    if (std::isfinite(norm) && norm > 0.0) dirs.push_back(v / norm);
  }
  return dirs;
}

std::string ViewDatasetJson(const PifDataset& dataset, const std::string& name) {
  const PifHeader& h = dataset.header;
  nlohmann::ordered_json j;
  j["name"] = name;
  j["width"] = h.width;
  j["height"] = h.height;
  j["channels"] = h.channels;
  j["lmax"] = h.lmax;
  j["coeff_count"] = ShCount(h.lmax);
  j["stored_basis"] = PifBasisName(h.basis);
  j["served_basis"] = PifBasisName(PifBasis::kShRealOrthonormal);
  j["light_frame"] = PifLightFrameName(h.light_frame);
  j["colour_space"] = PifColourSpaceName(h.colour_space);
  j["srgb_maps"] = IsSrgbColourSpace(h.colour_space);
  j["units"] = PifUnitsName(h.units);
  const nlohmann::json meta = nlohmann::json::parse(dataset.metadata_json, nullptr, false);
  j["metadata"] = meta.is_object() ? meta : nlohmann::json(nullptr);
  const std::vector<Eigen::Vector3d> dirs = CoverageLightDirs(dataset.metadata_json);
  j["light_dirs"] = nlohmann::json(nullptr);
  if (!dirs.empty()) {
    j["light_dirs"] = nlohmann::json::array();
    for (const Eigen::Vector3d& d : dirs) j["light_dirs"].push_back({d.x(), d.y(), d.z()});
  }
  const int groups = (ShCount(h.lmax) + 3) / 4;
  const size_t layers = ViewMapsLayers(h.channels, h.lmax);
  j["maps"] = {{"url", "/maps.bin"},
               {"dtype", "float16"},
               {"groups", groups},
               {"layers", layers},
               {"bytes", kViewMapsHeaderBytes + layers * h.width * h.height * 8}};
  return j.dump();
}

Status LoadViewContent(const std::string& path, int threads, ViewContent* content) {
  PifDataset dataset;
  ShMaps maps;
  if (Status s = ReadAndDecodePifFile(path, &dataset, &maps, threads); !s.ok()) return s;
  content->maps_bin = EncodeViewMaps(maps);
  content->dataset_json = ViewDatasetJson(dataset, std::filesystem::path(path).filename().string());
  return Status::Ok();
}

}  // namespace pif
