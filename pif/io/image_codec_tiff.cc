// TIFF through libtiff, in memory: 8/16-bit (and 32-bit float) grey, RGB and RGBA, strips or
// tiles, any compression libtiff has, read as stored; other layouts (palette, YCbCr, CMYK,
// 1-bit) through libtiff's RGBA reader as 8-bit BGRA. Out: uncompressed 8/16-bit.
#include <tiffio.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "pif/io/image_codec.h"
#include "pif/io/image_codec_formats.h"

namespace pif {
namespace codec_internal {
namespace {

// A growable file in memory for TIFFClientOpen (read: `data`; write: `out`).
struct TiffMemory {
  const uint8_t* data = nullptr;
  std::vector<uint8_t>* out = nullptr;
  toff_t size = 0;
  toff_t pos = 0;
};

tsize_t TiffRead(thandle_t h, tdata_t buf, tsize_t n) {
  auto* m = static_cast<TiffMemory*>(h);
  const toff_t left = m->pos < m->size ? m->size - m->pos : 0;
  const toff_t k = std::min<toff_t>(left, static_cast<toff_t>(n));
  const uint8_t* src = m->out ? m->out->data() : m->data;
  if (k) std::memcpy(buf, src + m->pos, k);
  m->pos += k;
  return static_cast<tsize_t>(k);
}

tsize_t TiffWrite(thandle_t h, tdata_t buf, tsize_t n) {
  auto* m = static_cast<TiffMemory*>(h);
  if (!m->out) return 0;
  const toff_t end = m->pos + static_cast<toff_t>(n);
  if (end > m->out->size()) m->out->resize(end);
  std::memcpy(m->out->data() + m->pos, buf, static_cast<size_t>(n));
  m->pos = end;
  m->size = std::max(m->size, end);
  return n;
}

toff_t TiffSeek(thandle_t h, toff_t off, int whence) {
  auto* m = static_cast<TiffMemory*>(h);
  const toff_t base = whence == SEEK_CUR ? m->pos : whence == SEEK_END ? m->size : 0;
  m->pos = base + off;
  return m->pos;
}

int TiffClose(thandle_t) { return 0; }
toff_t TiffSize(thandle_t h) { return static_cast<TiffMemory*>(h)->size; }
int TiffMap(thandle_t, tdata_t*, toff_t*) { return 0; }
void TiffUnmap(thandle_t, tdata_t, toff_t) {}

// libtiff reports through handlers; they are silenced once (errors come back as return codes).
void SilenceTiff() {
  static const bool once = [] {
    TIFFSetErrorHandler(nullptr);
    TIFFSetWarningHandler(nullptr);
    return true;
  }();
  (void)once;
}

// The stored samples of a contiguous 8/16/32-bit grey/RGB/RGBA image, strips or tiles.
bool ReadAsStored(TIFF* tif, int w, int h, int type, cv::Mat* m) {
  m->create(h, w, type);
  const size_t pixel_bytes = m->elemSize();
  if (TIFFIsTiled(tif)) {
    uint32_t tw = 0, th = 0;
    TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(tif, TIFFTAG_TILELENGTH, &th);
    if (tw == 0 || th == 0 || int64_t{tw} * th > kMaxDecodedPixels) return false;
    std::vector<uint8_t> tile(TIFFTileSize(tif));
    if (tile.size() < size_t{tw} * th * pixel_bytes) return false;
    for (uint32_t y0 = 0; y0 < static_cast<uint32_t>(h); y0 += th)
      for (uint32_t x0 = 0; x0 < static_cast<uint32_t>(w); x0 += tw) {
        if (TIFFReadTile(tif, tile.data(), x0, y0, 0, 0) < 0) return false;
        const uint32_t rows = std::min<uint32_t>(th, h - y0), cols = std::min<uint32_t>(tw, w - x0);
        for (uint32_t r = 0; r < rows; ++r)
          std::memcpy(m->ptr(static_cast<int>(y0 + r)) + x0 * pixel_bytes,
                      tile.data() + size_t{r} * tw * pixel_bytes, cols * pixel_bytes);
      }
    return true;
  }
  if (static_cast<size_t>(TIFFScanlineSize(tif)) < w * pixel_bytes) return false;
  std::vector<uint8_t> line(TIFFScanlineSize(tif));
  for (int y = 0; y < h; ++y) {
    if (TIFFReadScanline(tif, line.data(), y, 0) < 0) return false;
    std::memcpy(m->ptr(y), line.data(), w * pixel_bytes);
  }
  return true;
}

}  // namespace

Status DecodeTiff(const uint8_t* data, size_t size, cv::Mat* image) {
  SilenceTiff();
  TiffMemory mem;
  mem.data = data;
  mem.size = size;
  // A corrupt header can ask libtiff for a terabyte: no single allocation beyond this.
  constexpr tmsize_t kMaxTiffAllocBytes = tmsize_t{1} << 30;
  TIFFOpenOptions* open_options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetMaxSingleMemAlloc(open_options, kMaxTiffAllocBytes);
  TIFF* tif = TIFFClientOpenExt("memory", "rm", &mem, TiffRead, TiffWrite, TiffSeek, TiffClose,
                                TiffSize, TiffMap, TiffUnmap, open_options);
  TIFFOpenOptionsFree(open_options);
  if (!tif) return Status::InvalidInput("TIFF: not a readable TIFF header");
  uint32_t w = 0, h = 0;
  uint16_t bits = 8, spp = 1, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG, photo = 0;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photo);
  if (w == 0 || h == 0 || int64_t{w} * h > kMaxDecodedPixels) {
    TIFFClose(tif);
    return Status::InvalidInput("TIFF: a size of " + std::to_string(w) + "x" + std::to_string(h));
  }
  constexpr int kMaxSamplesPerPixel = 8;  // grey, RGB, RGBA and a few extra planes
  if (spp < 1 || spp > kMaxSamplesPerPixel || bits < 1 || bits > 64) {
    TIFFClose(tif);
    return Status::InvalidInput("TIFF: " + std::to_string(spp) + " samples of " +
                                std::to_string(bits) + " bits per pixel");
  }
  const bool plain_photo = photo == PHOTOMETRIC_MINISBLACK || photo == PHOTOMETRIC_RGB;
  const bool plain_samples = (format == SAMPLEFORMAT_UINT && (bits == 8 || bits == 16)) ||
                             (format == SAMPLEFORMAT_IEEEFP && bits == 32);
  const bool plain_layout = planar == PLANARCONFIG_CONTIG && (spp == 1 || spp == 3 || spp == 4) &&
                            (photo == PHOTOMETRIC_RGB) == (spp >= 3);
  cv::Mat m;
  bool ok = false;
  if (plain_photo && plain_samples && plain_layout) {
    const int depth = bits == 8 ? CV_8U : bits == 16 ? CV_16U : CV_32F;
    ok = ReadAsStored(tif, static_cast<int>(w), static_cast<int>(h), CV_MAKETYPE(depth, spp), &m);
    if (ok) SwapRedBlue(&m);
  } else {
    cv::Mat rgba(static_cast<int>(h), static_cast<int>(w), CV_8UC4);
    ok = TIFFReadRGBAImageOriented(tif, w, h, rgba.ptr<uint32_t>(), ORIENTATION_TOPLEFT, 0) == 1;
    if (ok) {
      SwapRedBlue(&rgba);  // ABGR words on a little-endian host are RGBA bytes
      m = rgba;
    }
  }
  TIFFClose(tif);
  if (!ok) return Status::InvalidInput("TIFF: the pixel data does not decode");
  *image = m;
  return Status::Ok();
}

}  // namespace codec_internal

Status EncodeTiff(const cv::Mat& image, std::vector<uint8_t>* bytes) {
  bytes->clear();
  const int channels = image.channels();
  if (image.empty() || (image.depth() != CV_8U && image.depth() != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4))
    return Status::InvalidInput("TIFF: needs an 8/16-bit image of 1, 3 or 4 channels");
  codec_internal::SilenceTiff();
  codec_internal::TiffMemory mem;
  mem.out = bytes;
  TIFF* tif =
      TIFFClientOpen("memory", "w", &mem, codec_internal::TiffRead, codec_internal::TiffWrite,
                     codec_internal::TiffSeek, codec_internal::TiffClose, codec_internal::TiffSize,
                     codec_internal::TiffMap, codec_internal::TiffUnmap);
  if (!tif) return Status::Internal("TIFF: cannot open an encoder");
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(image.cols));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(image.rows));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(image.depth() == CV_8U ? 8 : 16));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(channels));
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
  if (channels == 4) {
    const uint16_t extra = EXTRASAMPLE_UNASSALPHA;
    TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, 1, &extra);
  }
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, static_cast<uint32_t>(image.rows));
  cv::Mat rgb = image.clone();
  codec_internal::SwapRedBlue(&rgb);
  bool ok = true;
  for (int y = 0; y < rgb.rows && ok; ++y) ok = TIFFWriteScanline(tif, rgb.ptr(y), y, 0) == 1;
  TIFFClose(tif);  // writes the directory
  if (!ok) {
    bytes->clear();
    return Status::Internal("TIFF: cannot encode");
  }
  return Status::Ok();
}

}  // namespace pif
