#include "viewer/view_server.h"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string_view>
#include <thread>

#include "viewer/request_guard.h"
#include "viewer/web_assets.h"  // generated from viewer/web/ (viewer/CMakeLists.txt)

namespace pif {
namespace {

using httplib::Server;

constexpr size_t kWriteChunkBytes = 1 << 20;   // bytes handed to the socket per provider call
constexpr size_t kMaxRequestBodyBytes = 4096;  // a GET has no body; anything bigger is refused
constexpr int kStartWaitMs = 2000;             // longest wait for the listener thread to run

// One served resource: bytes owned by the server (or the binary) and their media type.
struct Resource {
  std::string_view body;
  const char* mime;
};

// The page, script and style as compiled into the library.
std::string_view Asset(const unsigned char* bytes, size_t size) {
  return std::string_view(reinterpret_cast<const char*>(bytes), size);
}

// Headers every answer carries: nothing cached, nothing sniffed, nothing fetched from elsewhere.
void SetCommonHeaders(httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'");
}

// Answers `status` with a one-line body, left out when the request has a Range header: cpp-httplib
// 0.11 would apply that range to the error body unchecked.
void Refuse(const httplib::Request& req, httplib::Response& res, int status,
            const std::string& why) {
  SetCommonHeaders(res);
  res.status = status;
  if (req.ranges.empty() && !req.has_header("Range"))
    res.set_content(why + "\n", "text/plain; charset=utf-8");
}

// The host part of a URL for a bind address: wildcards become 127.0.0.1, IPv6 gets brackets.
std::string UrlHost(const std::string& address) {
  if (address == "0.0.0.0" || address == "::" || address.empty()) return "127.0.0.1";
  if (address.find(':') != std::string::npos) return "[" + address + "]";
  return address;
}

}  // namespace

bool ViewServerOptions::Check(std::string* why) const {
  if (bind_address.empty()) return *why = "the bind address must not be empty", false;
  if (port < 0 || port > 65535) return *why = "the port must be in 0..65535", false;
  if (worker_threads < 1 || worker_threads > 64)
    return *why = "worker_threads must be in 1..64", false;
  return true;
}

bool IsLoopbackAddress(const std::string& address) {
  if (address == "localhost" || address == "::1") return true;
  if (address.rfind("127.", 0) != 0) return false;
  return std::all_of(address.begin(), address.end(),
                     [](char c) { return c == '.' || (c >= '0' && c <= '9'); });
}

struct ViewServer::Impl {
  ViewContent content;                     // dataset.json and maps.bin
  std::map<std::string, Resource> routes;  // path -> resource
  Server server;                           // the cpp-httplib server
  std::thread thread;                      // runs server.listen_after_bind()
  bool loopback_only = true;               // check Host headers (DNS rebinding)
  int port = 0;                            // bound port
  std::string url;                         // the page's address

  // The checks before routing; Handled when the request was refused.
  Server::HandlerResponse Guard(const httplib::Request& req, httplib::Response& res) const;
  // Serves a resource (the whole of it or the one checked range) without copying it.
  static void Serve(const Resource& resource, httplib::Response& res);
};

Server::HandlerResponse ViewServer::Impl::Guard(const httplib::Request& req,
                                                httplib::Response& res) const {
  if (!IsAllowedMethod(req.method)) {
    res.set_header("Allow", "GET, HEAD");
    Refuse(req, res, 405, "only GET and HEAD are served");
    return Server::HandlerResponse::Handled;
  }
  if (!IsSafeTarget(req.target)) {
    Refuse(req, res, 400, "bad request target");
    return Server::HandlerResponse::Handled;
  }
  if (loopback_only && !IsLoopbackHost(req.get_header_value("Host"))) {
    Refuse(req, res, 403, "this server answers requests for 127.0.0.1 or localhost only");
    return Server::HandlerResponse::Handled;
  }
  const auto it = routes.find(req.path);
  if (it == routes.end()) {
    Refuse(req, res, 404, "not found");
    return Server::HandlerResponse::Handled;
  }
  ByteRange range;
  const size_t size = it->second.body.size();
  if (req.has_header("Range") && !ParseSingleRange(req.get_header_value("Range"), size, &range)) {
    Refuse(req, res, 416, "one byte range inside the resource, please");
    res.set_header("Content-Range", "bytes */" + std::to_string(size));
    return Server::HandlerResponse::Handled;
  }
  return Server::HandlerResponse::Unhandled;
}

void ViewServer::Impl::Serve(const Resource& resource, httplib::Response& res) {
  SetCommonHeaders(res);
  res.set_header("Accept-Ranges", "bytes");
  const std::string_view body = resource.body;
  res.set_content_provider(
      body.size(), resource.mime, [body](size_t offset, size_t length, httplib::DataSink& sink) {
        if (offset >= body.size()) return false;
        const size_t n = std::min({length, body.size() - offset, kWriteChunkBytes});
        return sink.write(body.data() + offset, n);
      });
}

ViewServer::ViewServer(ViewContent content) : impl_(std::make_unique<Impl>()) {
  impl_->content = std::move(content);
  impl_->routes = {
      {"/", {Asset(web::kIndexHtml, sizeof(web::kIndexHtml)), "text/html; charset=utf-8"}},
      {"/relight.js", {Asset(web::kRelightJs, sizeof(web::kRelightJs)), "text/javascript"}},
      {"/viewer.js", {Asset(web::kViewerJs, sizeof(web::kViewerJs)), "text/javascript"}},
      {"/viewer.css", {Asset(web::kViewerCss, sizeof(web::kViewerCss)), "text/css"}},
      {"/dataset.json", {impl_->content.dataset_json, "application/json"}},
      {"/maps.bin", {impl_->content.maps_bin, "application/octet-stream"}},
  };
}

ViewServer::~ViewServer() { Stop(); }

Status ViewServer::Start(const ViewServerOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("view server: " + why);
  if (impl_->thread.joinable()) return Status::InvalidInput("view server: already started");
  Impl* impl = impl_.get();
  Server& server = impl->server;
  impl->loopback_only = IsLoopbackAddress(options.bind_address);
  const int workers = options.worker_threads;
  server.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  server.set_payload_max_length(kMaxRequestBodyBytes);
  server.set_pre_routing_handler([impl](const httplib::Request& req, httplib::Response& res) {
    return impl->Guard(req, res);
  });
  server.Get(".*", [impl](const httplib::Request& req, httplib::Response& res) {
    Impl::Serve(impl->routes.at(req.path), res);
  });
  const std::string& address = options.bind_address;
  impl->port = options.port == 0 ? server.bind_to_any_port(address)
                                 : (server.bind_to_port(address, options.port) ? options.port : -1);
  if (impl->port <= 0)
    return Status::IoError("view server: cannot listen on " + address + ":" +
                           std::to_string(options.port) + " (address unknown or port in use)");
  impl->url = "http://" + UrlHost(address) + ":" + std::to_string(impl->port) + "/";
  impl->thread = std::thread([impl] { impl->server.listen_after_bind(); });
  for (int ms = 0; ms < kStartWaitMs && !server.is_running(); ++ms)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return Status::Ok();
}

void ViewServer::Stop() {
  if (!impl_->thread.joinable()) return;
  impl_->server.stop();
  impl_->thread.join();
}

int ViewServer::port() const { return impl_->port; }

std::string ViewServer::Url() const { return impl_->url; }

}  // namespace pif
