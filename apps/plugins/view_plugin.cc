// pif_view.so: the live window of `pif capture` through OpenCV highgui (Qt), loaded only when a
// window is opened (apps/view_plugin.h).
#include <opencv2/highgui.hpp>

#include "apps/view_plugin.h"

extern "C" {

__attribute__((visibility("default"))) void pif_view_open(const char* title) {
  cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
}

__attribute__((visibility("default"))) int pif_view_show(const char* title, const cv::Mat* bgr) {
  cv::imshow(title, *bgr);
  const int key = cv::waitKey(1);
  if (cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) < 1) return -2;
  return key;
}

__attribute__((visibility("default"))) void pif_view_close(const char* title) {
  cv::destroyWindow(title);
}

}  // extern "C"
