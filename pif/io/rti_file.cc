#include "pif/io/rti_file.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pif/io/atomic_file.h"
#include "pif/io/header_lines.h"

namespace pif {
namespace {

// Largest |scale| or |bias| read: byte * scale + bias then stays finite in float (real files
// hold values of order 1). The writer takes coefficients up to kRtiMaxWritten, whose scale and bias
// (at most twice that) the reader takes back.
constexpr float kRtiMaxQuant = 1e20f;
constexpr float kRtiMaxWritten = 1e18f;

// Largest side and pixel count accepted (a guard on top of the file-size bound).
constexpr int64_t kRtiMaxSide = 1 << 20;
constexpr int64_t kRtiMaxPixels = int64_t{1} << 30;
// Most '#' comment lines accepted before the type line.
constexpr int kRtiMaxComments = 256;

Status Bad(const std::string& name, const std::string& what) {
  return Status::InvalidInput(name + ": " + what);
}

// Reads a header line of exactly `count` integers in [lo, hi].
bool IntLine(HeaderLines* in, int count, int64_t lo, int64_t hi, std::vector<int64_t>* values,
             std::string_view* line) {
  if (!in->NextLine(line)) return false;
  const std::vector<std::string_view> fields = SplitFields(*line);
  if (static_cast<int>(fields.size()) != count) return false;
  values->assign(count, 0);
  for (int i = 0; i < count; ++i) {
    if (!ParseIntField(fields[i], lo, hi, &(*values)[i])) return false;
  }
  return true;
}

// The header up to (not including) the scale/bias floats.
struct RtiHeader {
  int64_t width = 0, height = 0, terms = 0;
};

Status ParseComments(HeaderLines* in, const std::string& name, RtiHshImage* image) {
  std::string_view line;
  if (!in->PeekIs('#') || !in->NextLine(&line)) {
    return Bad(name, "not an .rti file (the first line must be a '#' line such as #HSH1.2)");
  }
  image->comments.clear();
  while (in->PeekIs('#')) {
    if (!in->NextLine(&line) || static_cast<int>(image->comments.size()) >= kRtiMaxComments) {
      return Bad(name, "too many or too long '#' comment lines");
    }
    image->comments.emplace_back(line.substr(1));
  }
  return Status::Ok();
}

Status ParseHeader(HeaderLines* in, const std::string& name, RtiHeader* h) {
  std::string_view line;
  std::vector<int64_t> v;
  if (!IntLine(in, 1, -1000, 1000, &v, &line)) {
    return Bad(name, "line " + std::to_string(in->line_number()) +
                         ": expected the RTI type (3 = HSH), got " + QuoteLine(line));
  }
  if (v[0] != 3) {
    return Bad(name, "RTI type " + std::to_string(v[0]) + " is not supported (only 3 = HSH)");
  }
  if (!IntLine(in, 3, 1, kRtiMaxSide, &v, &line)) {
    return Bad(name, "line " + std::to_string(in->line_number()) +
                         ": expected 'width height channels', got " + QuoteLine(line));
  }
  if (v[2] != 3) return Bad(name, std::to_string(v[2]) + " colour channels (only 3 supported)");
  h->width = v[0], h->height = v[1];
  if (h->width * h->height > kRtiMaxPixels) return Bad(name, "image too large");
  if (!IntLine(in, 3, -1000, 1000, &v, &line)) {
    return Bad(name, "line " + std::to_string(in->line_number()) +
                         ": expected 'terms basis_type element_size', got " + QuoteLine(line));
  }
  if (!IsHshTermCount(static_cast<int>(v[0]))) {
    return Bad(name, std::to_string(v[0]) + " basis terms (4, 9 or 16 expected)");
  }
  if (v[2] != 1) {
    return Bad(name, "element size " + std::to_string(v[2]) + " is not supported (only 1 = byte)");
  }
  h->terms = v[0];
  return Status::Ok();
}

// Reads scale[T] and bias[T].
Status ParseQuant(HeaderLines* in, const std::string& name, int terms,
                  std::vector<RtiTermQuant>* quant) {
  if (in->remaining() < static_cast<size_t>(8 * terms)) return Bad(name, "truncated scale/bias");
  const std::string_view raw = in->Take(8 * terms);
  quant->resize(terms);
  for (int k = 0; k < terms; ++k) {
    (*quant)[k].scale = ReadFloat32Le(raw.data() + 4 * k);
    (*quant)[k].bias = ReadFloat32Le(raw.data() + 4 * (terms + k));
    if (!(std::fabs((*quant)[k].scale) <= kRtiMaxQuant) ||
        !(std::fabs((*quant)[k].bias) <= kRtiMaxQuant)) {
      return Bad(name, "scale or bias of term " + std::to_string(k) +
                           " is not a finite number of magnitude <= 1e20");
    }
  }
  return Status::Ok();
}

// Decodes the pixel bytes (rows bottom to top, per pixel R[T] G[T] B[T]).
void DecodePixels(std::string_view raw, const std::vector<RtiTermQuant>& quant,
                  RtiHshImage* image) {
  const int w = image->width(), h = image->height(), t = image->terms;
  size_t i = 0;
  for (int row = 0; row < h; ++row) {
    const int y = h - 1 - row;
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < t; ++k) {
          const float byte = static_cast<unsigned char>(raw[i++]);
          image->coeffs.at(x, y, c * t + k) = byte / 255.0f * quant[k].scale + quant[k].bias;
        }
      }
    }
  }
}

void AppendHeader(const RtiHshImage& image, std::string* out) {
  *out += "#HSH1.2\n";
  for (const std::string& c : image.comments) *out += "#" + c + "\n";
  *out += "3\n" + std::to_string(image.width()) + " " + std::to_string(image.height()) + " 3\n";
  *out += std::to_string(image.terms) + " 2 1\n";
}

}  // namespace

bool IsHshTermCount(int terms) {
  return terms == kHshTerms4 || terms == kHshTerms9 || terms == kHshTerms16;
}

void EvalHsh(int terms, const Eigen::Vector3d& dir_rti, double* out) {
  if (!IsHshTermCount(terms)) throw std::invalid_argument("EvalHsh: terms must be 4, 9 or 16");
  const double pi = M_PI;
  const double c = std::clamp(dir_rti.z(), 0.0, 1.0);
  const double s = std::sqrt(std::max(0.0, c - c * c));
  const double phi = std::atan2(dir_rti.y(), dir_rti.x());
  const double c1 = std::cos(phi), s1 = std::sin(phi);
  out[0] = 1.0 / std::sqrt(2 * pi);
  out[1] = std::sqrt(6 / pi) * c1 * s;
  out[2] = std::sqrt(3 / (2 * pi)) * (2 * c - 1);
  out[3] = std::sqrt(6 / pi) * s1 * s;
  if (terms == kHshTerms4) return;
  const double c2 = std::cos(2 * phi), s2 = std::sin(2 * phi), cc = c * c - c;
  out[4] = std::sqrt(30 / pi) * c2 * cc;
  out[5] = std::sqrt(30 / pi) * c1 * (2 * c - 1) * s;
  out[6] = std::sqrt(5 / (2 * pi)) * (6 * c * c - 6 * c + 1);
  out[7] = std::sqrt(30 / pi) * s1 * (2 * c - 1) * s;
  out[8] = std::sqrt(30 / pi) * s2 * cc;
  if (terms == kHshTerms9) return;
  const double c3 = std::cos(3 * phi), s3 = std::sin(3 * phi), p = 5 * c * c - 5 * c + 1;
  out[9] = 2 * std::sqrt(35 / pi) * c3 * s * s * s;
  out[10] = std::sqrt(210 / pi) * c2 * (2 * c - 1) * cc;
  out[11] = 2 * std::sqrt(21 / pi) * c1 * s * p;
  out[12] = std::sqrt(7 / (2 * pi)) * (20 * c * c * c - 30 * c * c + 12 * c - 1);
  out[13] = 2 * std::sqrt(21 / pi) * s1 * s * p;
  out[14] = std::sqrt(210 / pi) * s2 * (2 * c - 1) * cc;
  out[15] = 2 * std::sqrt(35 / pi) * s3 * s * s * s;
}

std::vector<RtiTermQuant> RtiQuantisation(const RtiHshImage& image) {
  std::vector<RtiTermQuant> quant(image.terms);
  for (int k = 0; k < image.terms; ++k) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int c = 0; c < 3; ++c) {
      const float* p = image.coeffs.plane(c * image.terms + k);
      for (size_t i = 0; i < image.coeffs.plane_size(); ++i) lo = std::min(lo, p[i]);
      for (size_t i = 0; i < image.coeffs.plane_size(); ++i) hi = std::max(hi, p[i]);
    }
    quant[k].bias = lo;
    quant[k].scale = hi > lo ? hi - lo : 1.0f;
  }
  return quant;
}

Status SerializeRti(const RtiHshImage& image, std::string* bytes) {
  if (!IsHshTermCount(image.terms))
    return Status::InvalidInput("cannot write .rti: terms must be 4, 9 or 16");
  if (image.coeffs.empty() || image.coeffs.planes() != 3 * image.terms) {
    return Status::InvalidInput(
        "cannot write .rti: the image must hold 3 x terms non-empty planes");
  }
  for (const float v : image.coeffs.data()) {
    if (!(std::fabs(v) <= kRtiMaxWritten))
      return Status::InvalidInput("cannot write .rti: a coefficient is non-finite or beyond 1e18");
  }
  for (const std::string& c : image.comments) {
    if (c.find_first_of("\r\n") != std::string::npos || c.size() > kHeaderMaxLine - 1) {
      return Status::InvalidInput("cannot write .rti: a comment holds a line break or is too long");
    }
  }
  const std::vector<RtiTermQuant> quant = RtiQuantisation(image);
  bytes->clear();
  AppendHeader(image, bytes);
  for (const RtiTermQuant& q : quant) AppendFloat32Le(q.scale, bytes);
  for (const RtiTermQuant& q : quant) AppendFloat32Le(q.bias, bytes);
  const int w = image.width(), h = image.height(), t = image.terms;
  bytes->reserve(bytes->size() + static_cast<size_t>(w) * h * 3 * t);
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < t; ++k) {
          const float v = (image.coeffs.at(x, y, c * t + k) - quant[k].bias) / quant[k].scale;
          bytes->push_back(static_cast<char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)));
        }
      }
    }
  }
  return Status::Ok();
}

Status ParseRti(std::string_view bytes, const std::string& name, RtiHshImage* image) {
  HeaderLines in(bytes);
  Status s = ParseComments(&in, name, image);
  RtiHeader h;
  if (!s.ok() || !(s = ParseHeader(&in, name, &h)).ok()) return s;
  std::vector<RtiTermQuant> quant;
  if (!(s = ParseQuant(&in, name, static_cast<int>(h.terms), &quant)).ok()) return s;
  const uint64_t need = static_cast<uint64_t>(h.width) * h.height * 3 * h.terms;
  if (in.remaining() < need) {
    return Bad(name, "truncated pixel data (" + std::to_string(in.remaining()) + " of " +
                         std::to_string(need) + " bytes)");
  }
  image->terms = static_cast<int>(h.terms);
  image->coeffs = PlanarImage(static_cast<int>(h.width), static_cast<int>(h.height),
                              static_cast<int>(3 * h.terms));
  DecodePixels(in.Take(need), quant, image);
  return Status::Ok();
}

Status WriteRtiFile(const std::string& path, const RtiHshImage& image) {
  std::string bytes;
  Status s = SerializeRti(image, &bytes);
  if (!s.ok()) return Status::InvalidInput(path + ": " + s.message());
  return WriteFileAtomically(path, bytes);
}

Status ReadRtiFile(const std::string& path, RtiHshImage* image) {
  std::string bytes;
  Status s = ReadFile(path, &bytes);
  if (!s.ok()) return s;
  return ParseRti(bytes, path, image);
}

double EvalRtiPixel(const RtiHshImage& image, int x, int y, int c, const Eigen::Vector3d& dir_rti) {
  double basis[kHshTerms16];
  EvalHsh(image.terms, dir_rti, basis);
  double v = 0.0;
  for (int k = 0; k < image.terms; ++k) v += basis[k] * image.coeffs.at(x, y, c * image.terms + k);
  return v;
}

}  // namespace pif
