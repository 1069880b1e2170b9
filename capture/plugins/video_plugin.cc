// pif_video.so: video files through OpenCV videoio (FFmpeg, GStreamer), loaded only when a
// `video:` source is opened (capture/video_plugin.h).
#include <opencv2/videoio.hpp>

#include "capture/video_plugin.h"

extern "C" {

__attribute__((visibility("default"))) void* pif_video_open(const char* path, double* fps) {
  auto* capture = new cv::VideoCapture();
  try {
    // FFmpeg alone: it reads every common container, and probing the others (GStreamer, dc1394
    // over libusb) for a file that is no video costs a second and leaks inside those libraries.
    if (!capture->open(path, cv::CAP_FFMPEG)) {
      delete capture;
      return nullptr;
    }
    *fps = capture->get(cv::CAP_PROP_FPS);
  } catch (const cv::Exception&) {
    delete capture;
    return nullptr;
  }
  return capture;
}

__attribute__((visibility("default"))) int pif_video_read(void* video, cv::Mat* frame,
                                                          double* position_ms) {
  auto* capture = static_cast<cv::VideoCapture*>(video);
  try {
    if (!capture->read(*frame) || frame->empty()) return 0;
    *position_ms = capture->get(cv::CAP_PROP_POS_MSEC);
  } catch (const cv::Exception&) {
    return 0;
  }
  return 1;
}

__attribute__((visibility("default"))) void pif_video_close(void* video) {
  delete static_cast<cv::VideoCapture*>(video);
}

}  // extern "C"
