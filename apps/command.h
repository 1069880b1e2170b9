#pragma once
// The pif command library: every subcommand is a Command registered in one table (commands.cc), so
// tests run commands in-process through RunPif() exactly as the binary does.

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "apps/options.h"
#include "pif/util/status.h"

namespace pif {

// What a running command may use: its output streams and the global flags.
struct CommandContext {
  std::ostream& out;   // results (human-readable or JSON)
  std::ostream& err;   // the one error line, warnings
  bool quiet = false;  // --quiet: no progress lines
};

// One subcommand: binds its options, then runs with them.
class Command {
 public:
  virtual ~Command() = default;
  // Declares the subcommand's options on `app`, bound to fields of the command's options struct.
  virtual void AddOptions(OptionSet* app) = 0;
  // Runs after parsing; returns a status whose exit_code() becomes the process's.
  virtual Status Run(CommandContext& ctx) = 0;
};

// An entry of the command table.
struct CommandInfo {
  std::string name;                                // subcommand name, e.g. "render"
  std::string summary;                             // one line for `pif --help`
  std::function<std::unique_ptr<Command>()> make;  // creates a fresh instance per invocation
};

// The table of all subcommands, in the order `pif --help` lists them.
const std::vector<CommandInfo>& CommandTable();

// The subjects of `pif bench`, e.g. "relight", "codec".
const std::vector<CommandInfo>& BenchTable();

// Parses argv and runs one subcommand. Exit codes: 0 success, 1 runtime failure, 2 bad usage or
// bad input. Errors are printed as one line on `err`.
int RunPif(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

// Convenience for tests: RunPif({"pif", "version"}, out, err).
int RunPif(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace pif
