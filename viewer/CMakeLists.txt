# Above pif/io, below apps: `pif view`, a local HTTP server with a WebGL2 relighting page. The page
# (viewer/web/) is compiled into the library: a generated header holds its bytes, rebuilt when a
# web file changes, so the pif binary needs no files at run time.
# cpp-httplib from Debian is a compiled library (libcpp-httplib.so) whose pkg-config flags define
# its TLS/compression options; GLOBAL so the link reaches pif_viewer's users in other folders.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib>=0.11)
set(PIF_VIEWER_WEB
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/relight.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.css)
set(PIF_VIEWER_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${PIF_VIEWER_GENERATED}/viewer/web_assets.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${PIF_VIEWER_GENERATED}/viewer/web_assets.h
    "-DFILES=kIndexHtml=${CMAKE_CURRENT_SOURCE_DIR}/web/index.html|kRelightJs=${CMAKE_CURRENT_SOURCE_DIR}/web/relight.js|kViewerJs=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js|kViewerCss=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.css"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${PIF_VIEWER_WEB} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding the viewer page (viewer/web/)"
  VERBATIM)

pif_add_library(pif_viewer
  SRCS
    request_guard.cc
    view_content.cc
    view_server.cc
    ${PIF_VIEWER_GENERATED}/viewer/web_assets.h
  DEPS pif_io nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(pif_viewer PRIVATE PkgConfig::HTTPLIB)
target_include_directories(pif_viewer PRIVATE ${PIF_VIEWER_GENERATED})
