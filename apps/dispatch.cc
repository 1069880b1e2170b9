// RunPif: the pif command line parsed once (CLI11) and dispatched to its command in the table
// (apps/commands.cc). The binary's main and the tests call it alike.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <sstream>

#include "apps/command.h"

namespace pif {
namespace {

// Prints a CLI11 parse error as one line and returns its exit code (0 for --help).
int ReportParseError(const CLI::ParseError& e, const CLI::App& app, std::ostream& out,
                     std::ostream& err) {
  if (e.get_exit_code() == 0) {  // --help, --help-all, --version
    std::ostringstream help;
    app.exit(e, help, help);
    out << help.str();
    return 0;
  }
  err << "pif: error: " << e.what() << " (see 'pif --help')\n";
  return 2;
}

}  // namespace

int RunPif(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"pif: image-based relighting capture with handheld light tracking", "pif"};
  app.require_subcommand(1, 1);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress lines");
  app.footer("Run 'pif <command> --help' for a command's options.\n");

  const auto& table = CommandTable();
  OptionSet root(&app);
  std::vector<std::unique_ptr<Command>> commands;
  std::vector<OptionSet*> subs;
  for (const CommandInfo& info : table) {
    commands.push_back(info.make());
    OptionSet* sub = root.add_subcommand(info.name, info.summary);
    commands.back()->AddOptions(sub);
    subs.push_back(sub);
  }

  // A first word that is not an option must name a command.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    bool known = false;
    for (const CommandInfo& info : table) known = known || info.name == word;
    if (!known) {
      err << "pif: error: unknown command '" << word << "' (see 'pif --help' for the list)\n";
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Show the help of the deepest subcommand given (pif bench relight --help).
    const CLI::App* deepest = &app;
    for (bool found = true; found;) {
      found = false;
      for (const CLI::App* sub : deepest->get_subcommands()) {
        if (sub->parsed()) deepest = sub, found = true;
      }
    }
    return ReportParseError(e, *deepest, out, err);
  }

  CommandContext ctx{out, err, quiet};
  for (size_t i = 0; i < subs.size(); ++i) {
    if (!subs[i]->parsed()) continue;
    try {
      const Status status = commands[i]->Run(ctx);
      if (!status.ok()) err << "pif " << table[i].name << ": error: " << status.message() << "\n";
      return status.exit_code();
    } catch (const StatusError& e) {
      err << "pif " << table[i].name << ": error: " << e.status().message() << "\n";
      return e.status().exit_code();
    } catch (const std::bad_alloc&) {
      err << "pif " << table[i].name << ": error: out of memory (try a smaller input)\n";
      return 1;
    } catch (const std::exception& e) {
      err << "pif " << table[i].name << ": internal error: " << e.what()
          << " (please report this with the command line)\n";
      return 1;
    }
  }
  err << "pif: error: no command given (see 'pif --help')\n";
  return 2;
}

int RunPif(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<const char*> argv;
  argv.reserve(args.size());
  for (const std::string& a : args) argv.push_back(a.c_str());
  return RunPif(static_cast<int>(argv.size()), argv.data(), out, err);
}

}  // namespace pif
