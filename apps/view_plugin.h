#pragma once
// The C interface of the live-window plugin (apps/plugins/view_plugin.cc, pif_view.so): an
// OpenCV highgui window, loaded only when `pif capture` opens one. Images cross as cv::Mat
// (the host and the plugin share libopencv_core).
#include <opencv2/core.hpp>

extern "C" {
// Opens a window of that title.
using PifViewOpenFn = void (*)(const char* title);
// Shows a BGR image and polls the keyboard for 1 ms: the key pressed, -1 none, -2 the window
// was closed.
using PifViewShowFn = int (*)(const char* title, const cv::Mat* bgr);
// Closes the window.
using PifViewCloseFn = void (*)(const char* title);
}
