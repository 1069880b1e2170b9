// JPEG through libjpeg-turbo: grey and YCbCr/RGB baseline or progressive in (as BGR), 8-bit out.
// jpeglib.h uses size_t and FILE without including their headers.
#include <cstddef>
#include <cstdio>
// (after them)
#include <jpeglib.h>
// (after it)
#include <jerror.h>

#include <algorithm>
#include <csetjmp>
#include <cstdlib>
#include <string>

#include "pif/io/image_codec.h"
#include "pif/io/image_codec_formats.h"

namespace pif {
namespace codec_internal {
namespace {

// libjpeg's error manager, extended with the jump back into our code, the message, and whether
// the data ended early (libjpeg only warns and fills the rest of the image with grey).
struct JpegError {
  jpeg_error_mgr manager;
  jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = "";
  bool truncated = false;
};

void OnJpegError(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  longjmp(e->jump, 1);
}

// Warnings (e.g. extraneous bytes before a marker, common in camera files) are not fatal; the
// premature end of the data is: a photograph half grey is no photograph.
void OnJpegMessage(j_common_ptr cinfo, int level) {
  if (level < 0 && cinfo->err->msg_code == JWRN_JPEG_EOF)
    reinterpret_cast<JpegError*>(cinfo->err)->truncated = true;
}

}  // namespace

Status DecodeJpeg(const uint8_t* data, size_t size, cv::Mat* image) {
  jpeg_decompress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = OnJpegError;
  error.manager.emit_message = OnJpegMessage;
  cv::Mat m;  // before setjmp: a longjmp must not skip a constructor
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return Status::InvalidInput(std::string("JPEG: ") + error.message);
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  if (int64_t{cinfo.image_width} * cinfo.image_height > kMaxDecodedPixels) {
    jpeg_destroy_decompress(&cinfo);
    return Status::InvalidInput("JPEG: the image is implausibly large");
  }
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
    jpeg_destroy_decompress(&cinfo);
    return Status::InvalidInput("JPEG: CMYK images are not supported; save it as RGB");
  }
  const bool grey = cinfo.jpeg_color_space == JCS_GRAYSCALE;
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  m.create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width),
           grey ? CV_8UC1 : CV_8UC3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = m.ptr(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  if (error.truncated)
    return Status::InvalidInput("JPEG: the file ends inside its image data (truncated?)");
  *image = m;
  return Status::Ok();
}

}  // namespace codec_internal

Status EncodeJpeg(const cv::Mat& image, int quality, std::vector<uint8_t>* bytes) {
  bytes->clear();
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    return Status::InvalidInput("JPEG: needs an 8-bit image of 1 or 3 channels");
  jpeg_compress_struct cinfo;
  codec_internal::JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = codec_internal::OnJpegError;
  unsigned char* buffer = nullptr;
  unsigned long buffer_size = 0;
  if (setjmp(error.jump)) {
    jpeg_destroy_compress(&cinfo);
    std::free(buffer);
    return Status::Internal(std::string("JPEG: cannot encode: ") + error.message);
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &buffer, &buffer_size);
  cinfo.image_width = image.cols;
  cinfo.image_height = image.rows;
  cinfo.input_components = image.channels();
  cinfo.in_color_space = image.channels() == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, std::clamp(quality, 1, 100), TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image.ptr<uint8_t>(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  bytes->assign(buffer, buffer + buffer_size);
  jpeg_destroy_compress(&cinfo);
  std::free(buffer);
  return Status::Ok();
}

}  // namespace pif
