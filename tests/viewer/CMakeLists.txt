pif_add_test(viewer request_guard SRCS request_guard_test.cc DEPS pif_viewer)
pif_add_test(viewer view_content SRCS view_content_test.cc DEPS pif_viewer)
# Starts the server in-process and, when /usr/bin/chromium exists, relights in headless Chromium
# (WebGL2 on SwiftShader) and compares the read-back pixels with RelightLinear.
pif_add_test(viewer view_server SRCS view_server_test.cc DEPS pif_viewer pif_dataset LABELS browser)
