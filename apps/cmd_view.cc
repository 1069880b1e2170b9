// `pif view DATASET.pif [--port P] [--open] [--bind ADDR]`: serves a page that relights the dataset
// in the browser (WebGL2): drag the lights, add lights, change their colour and the exposure, see
// the coverage of the light directions the dataset was built from. Loopback only unless --bind
// says otherwise; serves until Ctrl-C. The server: viewer/view_server.h; usage: docs/viewer.md.
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ostream>
#include <thread>

#include "apps/command.h"
#include "viewer/view_server.h"

extern char** environ;

namespace pif {
namespace {

constexpr int kPollMs = 100;  // how often the serving loop looks at the stop flag

std::atomic<bool> g_view_stop{false};  // set by SIGINT/SIGTERM
extern "C" void OnViewSignal(int) { g_view_stop.store(true); }

// Options of `pif view`.
struct ViewCommandOptions {
  std::string dataset;       // input .pif
  ViewServerOptions server;  // bind address and port
  bool open = false;         // run xdg-open on the URL
  int threads = 2;           // threads decoding the dataset

  bool Check(std::string* why) const {
    if (dataset.empty()) return *why = "name the dataset: pif view DATASET.pif", false;
    if (threads < 1) return *why = "--threads must be >= 1", false;
    return server.Check(why);
  }
};

// Starts `xdg-open url` without a shell; its pid, or -1 when xdg-open cannot be run.
pid_t OpenInBrowser(const std::string& url) {
  std::string program = "xdg-open", arg = url;
  char* argv[] = {program.data(), arg.data(), nullptr};
  pid_t pid = -1;
  return posix_spawnp(&pid, "xdg-open", nullptr, nullptr, argv, environ) == 0 ? pid : -1;
}

class ViewCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.dataset, "dataset (.pif)");
    app->add_option("--port", o_.server.port, "TCP port (0 = a free port)")->capture_default_str();
    app->add_option("--bind", o_.server.bind_address,
                    "address to listen on (anything but loopback exposes the dataset)")
        ->capture_default_str();
    app->add_flag("--open", o_.open, "open the page with xdg-open");
    app->add_option("--threads", o_.threads, "threads decoding the dataset")->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    ViewContent content;
    if (Status s = LoadViewContent(o_.dataset, o_.threads, &content); !s.ok()) return s;
    ViewServer server(std::move(content));
    if (Status s = server.Start(o_.server); !s.ok()) return s;
    if (!IsLoopbackAddress(o_.server.bind_address))
      ctx.err << "warning: listening on " << o_.server.bind_address
              << ": anyone who can reach it can read the dataset\n";
    ctx.out << "serving " << o_.dataset << " at " << server.Url() << " (Ctrl-C stops)" << std::endl;
    pid_t opener = o_.open ? OpenInBrowser(server.Url()) : 0;
    if (opener < 0) ctx.err << "xdg-open is not available: open " << server.Url() << " yourself\n";
    ServeUntilSignal(&opener);
    server.Stop();
    if (!ctx.quiet) ctx.err << "stopped\n";
    return Status::Ok();
  }

 private:
  // Waits for SIGINT or SIGTERM, reaping the xdg-open child when it exits.
  static void ServeUntilSignal(pid_t* opener) {
    g_view_stop.store(false);
    std::signal(SIGINT, OnViewSignal);
    std::signal(SIGTERM, OnViewSignal);
    while (!g_view_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(kPollMs));
      if (*opener > 0 && waitpid(*opener, nullptr, WNOHANG) == *opener) *opener = 0;
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }

  ViewCommandOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeViewCommand() { return std::make_unique<ViewCommand>(); }

}  // namespace pif
