#include "pif/io/ptm_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pif/io/atomic_file.h"
#include "pif/io/header_lines.h"

namespace pif {
namespace {

// Largest |scale| read: (byte - bias) * scale then stays finite in float (real files hold
// values of order 1). The writer takes coefficients up to kPtmMaxWritten, whose scale (at most
// that) the reader takes back.
constexpr double kPtmMaxScale = 1e20;
constexpr float kPtmMaxWritten = 1e18f;

// Largest side and pixel count accepted (a guard on top of the file-size bound).
constexpr int64_t kPtmMaxSide = 1 << 20;
constexpr int64_t kPtmMaxPixels = int64_t{1} << 30;
// Header numbers after the format line: width, height, 6 scales, 6 biases.
constexpr int kPtmHeaderNumbers = 2 + 2 * kPtmTerms;

Status Bad(const std::string& name, const std::string& what) {
  return Status::InvalidInput(name + ": " + what);
}

std::string_view TrimRight(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The parsed header.
struct PtmHeader {
  bool v11 = false;  // PTM_1.1: 9 interleaved bytes per pixel
  int64_t width = 0, height = 0;
  std::vector<PtmCoeffQuant> quant;
};

// Reads the numeric fields after the format line (they may share or split lines).
Status ReadNumbers(HeaderLines* in, const std::string& name, std::vector<std::string_view>* out) {
  std::string_view line;
  while (static_cast<int>(out->size()) < kPtmHeaderNumbers) {
    if (!in->NextLine(&line))
      return Bad(name, "truncated header (expected width, height, 6 scales, 6 biases)");
    for (std::string_view f : SplitFields(line)) out->push_back(f);
  }
  if (static_cast<int>(out->size()) != kPtmHeaderNumbers) {
    return Bad(name,
               "line " + std::to_string(in->line_number()) + ": extra fields after the biases");
  }
  return Status::Ok();
}

Status ParseHeader(HeaderLines* in, const std::string& name, PtmHeader* h) {
  std::string_view line;
  if (!in->NextLine(&line) || (TrimRight(line) != "PTM_1.2" && TrimRight(line) != "PTM_1.1")) {
    return Bad(name, "not a PTM file (the first line must be PTM_1.2 or PTM_1.1)");
  }
  h->v11 = TrimRight(line) == "PTM_1.1";
  if (!in->NextLine(&line)) return Bad(name, "truncated header (no format line)");
  if (TrimRight(line) != "PTM_FORMAT_LRGB") {
    return Bad(name, "format " + QuoteLine(line) + " is not supported (only PTM_FORMAT_LRGB)");
  }
  std::vector<std::string_view> f;
  Status s = ReadNumbers(in, name, &f);
  if (!s.ok()) return s;
  if (!ParseIntField(f[0], 1, kPtmMaxSide, &h->width) ||
      !ParseIntField(f[1], 1, kPtmMaxSide, &h->height)) {
    return Bad(name,
               "width and height must be integers in [1, " + std::to_string(kPtmMaxSide) + "]");
  }
  if (h->width * h->height > kPtmMaxPixels) return Bad(name, "image too large");
  h->quant.resize(kPtmTerms);
  for (int i = 0; i < kPtmTerms; ++i) {
    double scale;
    int64_t bias;
    if (!ParseFloatField(f[2 + i], &scale) || !(std::fabs(scale) <= kPtmMaxScale))
      return Bad(name,
                 "scale " + std::to_string(i) + " is not a finite number of magnitude <= 1e20");
    if (!ParseIntField(f[2 + kPtmTerms + i], 0, 255, &bias)) {
      return Bad(name, "bias " + std::to_string(i) + " must be an integer 0..255");
    }
    h->quant[i] = {static_cast<float>(scale), static_cast<int>(bias)};
  }
  return Status::Ok();
}

// Decodes the binary blocks (rows bottom to top).
void DecodePixels(std::string_view raw, const PtmHeader& h, PtmLrgbImage* image) {
  const int w = static_cast<int>(h.width), ht = static_cast<int>(h.height);
  const size_t coeff_stride = h.v11 ? 9 : 6;
  const size_t rgb_base = h.v11 ? 6 : static_cast<size_t>(w) * ht * 6;
  const size_t rgb_stride = h.v11 ? 9 : 3;
  for (int row = 0; row < ht; ++row) {
    const int y = ht - 1 - row;
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(row) * w + x;
      for (int i = 0; i < kPtmTerms; ++i) {
        const int byte = static_cast<unsigned char>(raw[p * coeff_stride + i]);
        image->coeffs.at(x, y, i) = h.quant[i].scale * static_cast<float>(byte - h.quant[i].bias);
      }
      for (int c = 0; c < 3; ++c) {
        image->rgb.at(x, y, c) =
            static_cast<unsigned char>(raw[rgb_base + p * rgb_stride + c]) / 255.0f;
      }
    }
  }
}

std::string FormatFloat(float v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", static_cast<double>(v));
  return buf;
}

std::string HeaderText(const PtmLrgbImage& image, const std::vector<PtmCoeffQuant>& quant) {
  std::string out = "PTM_1.2\nPTM_FORMAT_LRGB\n" + std::to_string(image.width()) + "\n" +
                    std::to_string(image.height()) + "\n";
  for (int i = 0; i < kPtmTerms; ++i) out += FormatFloat(quant[i].scale) + (i < 5 ? " " : "\n");
  for (int i = 0; i < kPtmTerms; ++i) out += std::to_string(quant[i].bias) + (i < 5 ? " " : "\n");
  return out;
}

// The quantisation of one coefficient with values in [lo, hi].
PtmCoeffQuant QuantFor(float lo, float hi) {
  constexpr float kMinScale = 1e-6f;  // a constant coefficient still gets a positive scale
  PtmCoeffQuant q;
  if (lo >= 0) {
    q.bias = 0, q.scale = std::max(hi / 255.0f, kMinScale);
  } else if (hi <= 0) {
    q.bias = 255, q.scale = std::max(-lo / 255.0f, kMinScale);
  } else {
    q.bias = std::clamp(static_cast<int>(std::lround(255.0 * -lo / (hi - lo))), 1, 254);
    q.scale = std::max({-lo / q.bias, hi / (255 - q.bias), kMinScale});
  }
  return q;
}

uint8_t QuantiseCoeff(float a, const PtmCoeffQuant& q) {
  return static_cast<uint8_t>(std::clamp<long>(std::lround(a / q.scale + q.bias), 0, 255));
}

}  // namespace

void EvalPtmBasis(const Eigen::Vector3d& dir_rti, double* out) {
  const double u = dir_rti.x(), v = dir_rti.y();
  out[0] = u * u, out[1] = v * v, out[2] = u * v, out[3] = u, out[4] = v, out[5] = 1.0;
}

std::vector<PtmCoeffQuant> PtmQuantisation(const PtmLrgbImage& image) {
  std::vector<PtmCoeffQuant> quant(kPtmTerms);
  for (int i = 0; i < kPtmTerms; ++i) {
    const float* p = image.coeffs.plane(i);
    const auto [lo, hi] = std::minmax_element(p, p + image.coeffs.plane_size());
    quant[i] = QuantFor(*lo, *hi);
  }
  return quant;
}

Status SerializePtm(const PtmLrgbImage& image, std::string* bytes) {
  if (image.coeffs.empty() || image.coeffs.planes() != kPtmTerms || image.rgb.planes() != 3 ||
      image.rgb.width() != image.width() || image.rgb.height() != image.height()) {
    return Status::InvalidInput(
        "cannot write .ptm: needs 6 coefficient and 3 RGB planes of one size");
  }
  for (const float v : image.coeffs.data()) {
    if (!(std::fabs(v) <= kPtmMaxWritten))
      return Status::InvalidInput("cannot write .ptm: a coefficient is non-finite or beyond 1e18");
  }
  const std::vector<PtmCoeffQuant> quant = PtmQuantisation(image);
  *bytes = HeaderText(image, quant);
  const int w = image.width(), h = image.height();
  bytes->reserve(bytes->size() + static_cast<size_t>(w) * h * 9);
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      for (int i = 0; i < kPtmTerms; ++i)
        bytes->push_back(static_cast<char>(QuantiseCoeff(image.coeffs.at(x, y, i), quant[i])));
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float v = std::isfinite(image.rgb.at(x, y, c)) ? image.rgb.at(x, y, c) : 0.0f;
        bytes->push_back(static_cast<char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)));
      }
    }
  }
  return Status::Ok();
}

Status ParsePtm(std::string_view bytes, const std::string& name, PtmLrgbImage* image) {
  HeaderLines in(bytes);
  PtmHeader h;
  Status s = ParseHeader(&in, name, &h);
  if (!s.ok()) return s;
  const uint64_t need = static_cast<uint64_t>(h.width) * h.height * 9;
  if (in.remaining() < need) {
    return Bad(name, "truncated pixel data (" + std::to_string(in.remaining()) + " of " +
                         std::to_string(need) + " bytes)");
  }
  image->coeffs = PlanarImage(static_cast<int>(h.width), static_cast<int>(h.height), kPtmTerms);
  image->rgb = PlanarImage(static_cast<int>(h.width), static_cast<int>(h.height), 3);
  DecodePixels(in.Take(need), h, image);
  return Status::Ok();
}

Status WritePtmFile(const std::string& path, const PtmLrgbImage& image) {
  std::string bytes;
  Status s = SerializePtm(image, &bytes);
  if (!s.ok()) return Status::InvalidInput(path + ": " + s.message());
  return WriteFileAtomically(path, bytes);
}

Status ReadPtmFile(const std::string& path, PtmLrgbImage* image) {
  std::string bytes;
  Status s = ReadFile(path, &bytes);
  if (!s.ok()) return s;
  return ParsePtm(bytes, path, image);
}

double EvalPtmPixel(const PtmLrgbImage& image, int x, int y, int c,
                    const Eigen::Vector3d& dir_rti) {
  double basis[kPtmTerms];
  EvalPtmBasis(dir_rti, basis);
  double lum = 0.0;
  for (int i = 0; i < kPtmTerms; ++i) lum += basis[i] * image.coeffs.at(x, y, i);
  return image.rgb.at(x, y, c) * lum / 255.0;
}

}  // namespace pif
