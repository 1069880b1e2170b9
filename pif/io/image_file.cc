#include "pif/io/image_file.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"
#include "pif/srgb.h"

namespace pif {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Extension(const std::string& path) {
  return Lower(std::filesystem::path(path).extension().string());
}

// An OpenEXR output stream into memory, so the file can be written atomically.
class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (pos_ + n > bytes_.size()) bytes_.resize(pos_ + n);
    std::memcpy(bytes_.data() + pos_, c, n);
    pos_ += n;
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  uint64_t pos_ = 0;
};

Status ReadExr(const std::string& path, LoadedImage* image) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    const Imf::ChannelList& ch = file.header().channels();
    const bool rgb = ch.findChannel("R") && ch.findChannel("G") && ch.findChannel("B");
    const bool grey = ch.findChannel("Y") != nullptr;
    if ((!rgb && !grey) || w <= 0 || h <= 0) {
      return Status::InvalidInput("image '" + path + "' is an EXR without R,G,B or Y channels");
    }
    const char* names[3] = {"R", "G", "B"};
    const int planes = rgb ? 3 : 1;
    image->pixels = PlanarImage(w, h, planes);
    Imf::FrameBuffer fb;
    for (int p = 0; p < planes; ++p) {
      char* base = reinterpret_cast<char*>(image->pixels.plane(p)) -
                   (static_cast<ptrdiff_t>(dw.min.y) * w + dw.min.x) * sizeof(float);
      fb.insert(rgb ? names[p] : "Y",
                Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w, 1, 1, 0.0));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    image->bit_depth = ch.begin().channel().type == Imf::HALF ? 16 : 32;
    image->encoding = ColorEncoding::kLinear;
  } catch (const std::exception& e) {
    return Status::InvalidInput("image '" + path + "' cannot be read as EXR: " + e.what());
  }
  return Status::Ok();
}

// Float value of every integer code: code / max, or its linear-light value.
const std::vector<float>& CodeTable(bool sixteen, bool to_linear) {
  static const auto make = [](int max, bool lin) {
    std::vector<float> t(max + 1);
    for (int i = 0; i <= max; ++i) {
      const float v = static_cast<float>(i) / static_cast<float>(max);
      t[i] = lin ? SrgbToLinear(v) : v;
    }
    return t;
  };
  static const std::vector<float> tables[4] = {make(255, false), make(255, true),
                                               make(65535, false), make(65535, true)};
  return tables[(sixteen ? 2 : 0) + (to_linear ? 1 : 0)];
}

Status ReadWithCodecs(const std::string& path, LoadedImage* image, bool to_linear) {
  cv::Mat m;
  if (Status s = DecodeImageFile(path, &m); !s.ok()) {
    if (s.code() == StatusCode::kNotFound) return s;
    return Status::InvalidInput("image '" + path + "' cannot be decoded (" + s.message() +
                                "; give a PNG, JPEG, TIFF, PNM or EXR image)");
  }
  const int depth = m.depth();
  if (depth != CV_8U && depth != CV_16U) {
    return Status::InvalidInput(
        "image '" + path + "' has an unsupported pixel type (use 8/16-bit " + "integer or EXR)");
  }
  const int cn = m.channels();
  const int planes = cn >= 3 ? 3 : 1;
  const std::vector<float>& table = CodeTable(depth == CV_16U, to_linear);
  image->pixels = PlanarImage(m.cols, m.rows, planes);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      for (int p = 0; p < planes; ++p) {
        const int src = planes == 3 ? 2 - p : 0;  // OpenCV stores BGR(A)
        const int code =
            depth == CV_8U ? m.ptr<uint8_t>(y)[x * cn + src] : m.ptr<uint16_t>(y)[x * cn + src];
        image->pixels.at(x, y, p) = table[code];
      }
    }
  }
  image->bit_depth = depth == CV_8U ? 8 : 16;
  image->encoding = to_linear ? ColorEncoding::kLinear : ColorEncoding::kSrgb;
  return Status::Ok();
}

Status WritePng(const std::string& path, const PlanarImage& image, bool png16) {
  const int planes = image.planes();
  const int type = png16 ? CV_16UC(planes) : CV_8UC(planes);
  const double max = png16 ? 65535.0 : 255.0;
  cv::Mat m(image.height(), image.width(), type);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      for (int p = 0; p < planes; ++p) {
        const int dst = planes == 3 ? 2 - p : 0;
        const double v = std::clamp(static_cast<double>(image.at(x, y, p)), 0.0, 1.0) * max + 0.5;
        if (png16) {
          m.ptr<uint16_t>(y)[x * planes + dst] = static_cast<uint16_t>(v);
        } else {
          m.ptr<uint8_t>(y)[x * planes + dst] = static_cast<uint8_t>(v);
        }
      }
    }
  }
  std::vector<uint8_t> bytes;
  if (Status s = EncodePng(m, kFigurePngLevel, &bytes); !s.ok()) return s;
  return WriteFileAtomically(path,
                             std::string_view(reinterpret_cast<char*>(bytes.data()), bytes.size()));
}

Status WriteExr(const std::string& path, const PlanarImage& image) {
  MemoryOStream stream;
  try {
    Imf::Header header(image.width(), image.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    const char* names[3] = {"R", "G", "B"};
    const bool rgb = image.planes() == 3;
    Imf::FrameBuffer fb;
    for (int p = 0; p < image.planes(); ++p) {
      const char* name = rgb ? names[p] : "Y";
      header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      fb.insert(name, Imf::Slice(Imf::FLOAT,
                                 const_cast<char*>(reinterpret_cast<const char*>(image.plane(p))),
                                 sizeof(float), sizeof(float) * image.width()));
    }
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(fb);
    file.writePixels(image.height());
  } catch (const std::exception& e) {
    return Status::Internal(std::string("EXR encoding failed: ") + e.what());
  }
  return WriteFileAtomically(path, stream.bytes());
}

}  // namespace

const char* ColorEncodingName(ColorEncoding e) {
  return e == ColorEncoding::kSrgb ? "srgb" : "linear";
}

Status ReadImage(const std::string& path, LoadedImage* image, bool to_linear) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Status::NotFound("image '" + path + "' does not exist");
  }
  if (Extension(path) == ".exr") return ReadExr(path, image);
  return ReadWithCodecs(path, image, to_linear);
}

Status ReadImageSize(const std::string& path, int* width, int* height, int* channels) {
  LoadedImage image;
  Status s = ReadImage(path, &image);
  if (!s.ok()) return s;
  *width = image.pixels.width();
  *height = image.pixels.height();
  *channels = image.pixels.planes();
  return Status::Ok();
}

Status WriteImage(const std::string& path, const PlanarImage& image, bool png16) {
  if (image.planes() != 1 && image.planes() != 3) {
    return Status::InvalidInput("an image to write needs 1 or 3 planes");
  }
  const std::string ext = Extension(path);
  if (ext == ".png") return WritePng(path, image, png16);
  if (ext == ".exr") return WriteExr(path, image);
  return Status::InvalidInput("output '" + path + "' must end in .png or .exr");
}

}  // namespace pif
