// PNG through libpng: 1/2/4/8/16-bit grey, grey+alpha, palette, RGB and RGBA in; 8/16-bit out.
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <string>

#include "pif/io/image_codec.h"
#include "pif/io/image_codec_formats.h"

namespace pif {
namespace codec_internal {
namespace {

// The bytes libpng reads from and the first error it reported.
struct PngInput {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  std::string error;
};

void ReadFromMemory(png_structp png, png_bytep out, png_size_t n) {
  auto* in = static_cast<PngInput*>(png_get_io_ptr(png));
  if (in->size - in->pos < n) png_error(png, "the file ends early");
  std::memcpy(out, in->data + in->pos, n);
  in->pos += n;
}

// libpng's errors longjmp back into the decoder with the message kept.
void OnPngError(png_structp png, png_const_charp message) {
  auto* error = static_cast<std::string*>(png_get_error_ptr(png));
  if (error->empty()) *error = message;
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

void WriteToVector(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void FlushNothing(png_structp) {}

}  // namespace

Status DecodePng(const uint8_t* data, size_t size, cv::Mat* image) {
  PngInput in;
  in.data = data;
  in.size = size;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &in.error, OnPngError, OnPngWarning);
  if (!png) return Status::Internal("PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  cv::Mat m;                    // before setjmp: a longjmp must not skip a constructor
  std::vector<png_bytep> rows;  // (nor a destructor)
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return Status::InvalidInput("PNG: " + (in.error.empty() ? "cannot decode" : in.error));
  }
  png_set_read_fn(png, &in, ReadFromMemory);
  png_set_user_limits(png, 1 << 20, 1 << 20);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (int64_t{w} * h > kMaxDecodedPixels) png_error(png, "the image is implausibly large");
  png_set_expand(png);  // palette -> RGB, grey < 8 bits -> 8, tRNS -> alpha
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);  // network -> host byte order
  const int colour = png_get_color_type(png, info);
  if (colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);  // as BGRA
  png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  m.create(static_cast<int>(h), static_cast<int>(w), CV_MAKETYPE(depth, channels));
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = m.ptr(static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  *image = m;
  return Status::Ok();
}

}  // namespace codec_internal

Status EncodePng(const cv::Mat& image, int compression_level, std::vector<uint8_t>* bytes) {
  bytes->clear();
  const int channels = image.channels();
  if (image.empty() || (image.depth() != CV_8U && image.depth() != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4))
    return Status::InvalidInput("PNG: needs an 8/16-bit image of 1, 3 or 4 channels");
  std::string error;
  png_structp png = png_create_write_struct(
      PNG_LIBPNG_VER_STRING, &error, codec_internal::OnPngError, codec_internal::OnPngWarning);
  if (!png) return Status::Internal("PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    bytes->clear();
    return Status::Internal("PNG: cannot encode: " + error);
  }
  png_set_write_fn(png, bytes, codec_internal::WriteToVector, codec_internal::FlushNothing);
  png_set_compression_level(png, std::clamp(compression_level, 0, 9));
  const int colour = channels == 1   ? PNG_COLOR_TYPE_GRAY
                     : channels == 3 ? PNG_COLOR_TYPE_RGB
                                     : PNG_COLOR_TYPE_RGB_ALPHA;
  const int bit_depth = image.depth() == CV_16U ? 16 : 8;
  png_set_IHDR(png, info, image.cols, image.rows, bit_depth, colour, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  if (channels >= 3) png_set_bgr(png);
  for (int y = 0; y < image.rows; ++y)
    png_write_row(png, const_cast<png_bytep>(image.ptr<uint8_t>(y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return Status::Ok();
}

}  // namespace pif
