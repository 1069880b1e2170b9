#pragma once
// `pif view`: a local HTTP server (cpp-httplib) serving one static page that relights a dataset
// in the browser with WebGL2. Routes: GET/HEAD of "/" (the page), "/relight.js", "/viewer.js",
// "/viewer.css", "/dataset.json" and "/maps.bin" (viewer/view_content.h); everything else 404.
// Before routing, a method other than GET/HEAD gets 405, a target with "..", ".", "//", a backslash
// or a bad escape (raw or %-decoded) 400, a foreign Host header on a loopback server 403, and a
// Range header that is not one range inside the resource 416 (viewer/request_guard.h). The page,
// its script and style are compiled into the library (viewer/web/, embedded at build time). Usage
// and formats: docs/viewer.md.

#include <memory>
#include <string>

#include "pif/util/status.h"
#include "viewer/view_content.h"

namespace pif {

// Options of the viewer's server.
struct ViewServerOptions {
  std::string bind_address = "127.0.0.1";  // address to listen on: loopback unless asked otherwise
  int port = 0;                            // TCP port; 0 = a free port chosen by the system
  int worker_threads = 4;                  // HTTP worker threads (connections served at once)

  // False, with the violated rule in *why, for a port outside 0..65535, an empty address or
  // worker_threads outside 1..64.
  bool Check(std::string* why) const;
};

// Whether an address names the loopback interface ("127.0.0.1" .. "127.255.255.255", "::1",
// "localhost").
bool IsLoopbackAddress(const std::string& address);

// The server: serves one dataset's content until stopped (or destroyed).
class ViewServer {
 public:
  explicit ViewServer(ViewContent content);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds to options.bind_address:options.port and serves on a background thread. kInvalidInput
  // for bad options, kIoError when the address cannot be bound (port in use, no such address).
  Status Start(const ViewServerOptions& options);
  // Stops serving and joins the server thread; idempotent.
  void Stop();
  // The bound TCP port (after Start).
  int port() const;
  // The page's address, "http://127.0.0.1:PORT/" (a wildcard bind address is shown as 127.0.0.1).
  std::string Url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pif
