#include "pif/io/exr_maps.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <Imath/half.h>

#include <cmath>
#include <exception>
#include <vector>

#include "pif/io/atomic_file.h"

namespace pif {
namespace {

constexpr int kMaxSide = 65535;  // px, as in the .pif format
constexpr int kMaxLmax = 15;     // as in the .pif format
constexpr int kMaxChannels = 4;
constexpr const char* kBasis = "sh_real_orthonormal";  // pif/sh.h convention

bool GoodKey(const std::string& key) {
  if (key.empty()) return false;
  for (char ch : key)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.') return false;
  return true;
}

// Frame buffer of FLOAT slices over the maps' planes (the library converts to/from HALF).
Imf::FrameBuffer Slices(ShMaps& maps) {
  Imf::FrameBuffer fb;
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < maps.coeff_count(); ++k)
      fb.insert(ExrChannelName(k, c, maps.channels),
                Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(maps.map(c, k)), sizeof(float),
                           sizeof(float) * maps.width()));
  return fb;
}

}  // namespace

std::string ExrChannelName(int k, int c, int channels) {
  const int l = static_cast<int>(std::sqrt(static_cast<double>(k)));
  const int m = k - l * l - l;
  std::string colour;
  if (channels == 1) {
    colour = "Y";
  } else if (channels == 3 || channels == 4) {
    colour = std::string(1, "RGBA"[c]);
  } else {
    colour = 'c';
    colour += std::to_string(c);
  }
  std::string name = "l";  // built by appends (GCC 12 warns falsely on chained operator+)
  name += std::to_string(l);
  name += 'm';
  name += std::to_string(m);
  name += '.';
  name += colour;
  return name;
}

Status WriteShMapsExr(const std::string& path, const ShMaps& maps,
                      const std::map<std::string, std::string>& attributes,
                      const ExrMapsOptions& options) {
  if (maps.width() < 1 || maps.height() < 1 || maps.channels < 1 || maps.channels > kMaxChannels)
    return Status::InvalidInput("EXR export of '" + path + "': empty maps or more than 4 colours");
  for (const auto& [key, value] : attributes)
    if (!GoodKey(key))
      return Status::InvalidInput("EXR export: attribute key '" + key +
                                  "' must be letters, digits, '_' or '.'");
  try {
    Imf::Header h(maps.width(), maps.height());
    h.compression() =
        options.compression == ExrCompression::kPiz ? Imf::PIZ_COMPRESSION : Imf::ZIP_COMPRESSION;
    const Imf::PixelType type = options.half ? Imf::HALF : Imf::FLOAT;
    for (int c = 0; c < maps.channels; ++c)
      for (int k = 0; k < maps.coeff_count(); ++k)
        h.channels().insert(ExrChannelName(k, c, maps.channels), Imf::Channel(type));
    h.insert("pif.lmax", Imf::IntAttribute(maps.lmax));
    h.insert("pif.channels", Imf::IntAttribute(maps.channels));
    h.insert("pif.basis", Imf::StringAttribute(kBasis));
    for (const auto& [key, value] : attributes) h.insert("pif." + key, Imf::StringAttribute(value));
    Imf::StdOSStream stream;
    {
      Imf::OutputFile file(stream, h);
      ShMaps& writable = const_cast<ShMaps&>(maps);  // slices are read only when writing
      // The writer does not convert pixel types: HALF channels need half buffers.
      std::vector<Imath::half> halves;
      Imf::FrameBuffer fb;
      if (options.half) {
        halves.assign(maps.coeffs.data().begin(), maps.coeffs.data().end());
        for (int p = 0; p < maps.coeffs.planes(); ++p)
          fb.insert(
              ExrChannelName(p % maps.coeff_count(), p / maps.coeff_count(), maps.channels),
              Imf::Slice(Imf::HALF,
                         reinterpret_cast<char*>(halves.data() + p * maps.coeffs.plane_size()),
                         sizeof(Imath::half), sizeof(Imath::half) * maps.width()));
      } else {
        fb = Slices(writable);
      }
      file.setFrameBuffer(fb);
      file.writePixels(maps.height());
    }
    return WriteFileAtomically(path, stream.str());
  } catch (const std::exception& e) {
    return Status::IoError("EXR export of '" + path + "' failed: " + e.what());
  }
}

Status ReadShMapsExr(const std::string& path, ShMaps* maps,
                     std::map<std::string, std::string>* attributes) {
  std::string bytes;
  Status s = ReadFile(path, &bytes);
  if (!s.ok()) return s;
  auto bad = [&](const std::string& what) {
    return Status::InvalidInput("EXR SH maps '" + path + "': " + what);
  };
  try {
    Imf::StdISStream stream;
    stream.str(bytes);
    Imf::InputFile file(stream);
    const Imf::Header& h = file.header();
    const auto* lmax = h.findTypedAttribute<Imf::IntAttribute>("pif.lmax");
    const auto* channels = h.findTypedAttribute<Imf::IntAttribute>("pif.channels");
    if (!lmax || !channels) return bad("no pif.lmax/pif.channels attributes (not pif SH maps)");
    if (lmax->value() < 0 || lmax->value() > kMaxLmax || channels->value() < 1 ||
        channels->value() > kMaxChannels)
      return bad("pif.lmax must be 0..15 and pif.channels 1..4");
    const Imath::Box2i dw = h.dataWindow();
    const int64_t width = int64_t{dw.max.x} - dw.min.x + 1;
    const int64_t height = int64_t{dw.max.y} - dw.min.y + 1;
    if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
      return bad("image size outside 1..65535 px");
    ShMaps out(static_cast<int>(width), static_cast<int>(height), channels->value(), lmax->value());
    for (int c = 0; c < out.channels; ++c)
      for (int k = 0; k < out.coeff_count(); ++k) {
        const std::string name = ExrChannelName(k, c, out.channels);
        const Imf::Channel* ch = h.channels().findChannel(name);
        if (!ch) return bad("channel '" + name + "' is missing");
        if (ch->type == Imf::UINT || ch->xSampling != 1 || ch->ySampling != 1)
          return bad("channel '" + name + "' is not a full-resolution FLOAT or HALF channel");
      }
    Imf::FrameBuffer fb = Slices(out);
    // Slices address pixel (x, y) at base + x * xs + y * ys; shift for a data window not at 0.
    for (auto it = fb.begin(); it != fb.end(); ++it)
      it.slice().base -= (int64_t{dw.min.y} * out.width() + dw.min.x) * int64_t{sizeof(float)};
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (attributes) {
      attributes->clear();
      for (auto it = h.begin(); it != h.end(); ++it) {
        const std::string key = it.name();
        const auto* str = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
        if (str && key.rfind("pif.", 0) == 0 && key != "pif.basis")
          (*attributes)[key.substr(4)] = str->value();
      }
    }
    *maps = std::move(out);
    return Status::Ok();
  } catch (const std::exception& e) {
    return bad(std::string("cannot be read: ") + e.what());
  }
}

}  // namespace pif
