#pragma once
// The C interface of the video plugin (capture/plugins/video_plugin.cc, pif_video.so): a video
// file decoded by OpenCV videoio into 8-bit BGR or grey frames. The host and the plugin share
// libopencv_core, so frames cross as cv::Mat.
#include <opencv2/core.hpp>

extern "C" {
// Opens `path`; null when it cannot be decoded. *fps: the container's frame rate (0: unknown).
using PifVideoOpenFn = void* (*)(const char* path, double* fps);
// The next frame and its position (ms); 0 at the end of the stream.
using PifVideoReadFn = int (*)(void* video, cv::Mat* frame, double* position_ms);
// Closes a video from PifVideoOpenFn.
using PifVideoCloseFn = void (*)(void* video);
}
