#pragma once
// The subset of CLI11 the commands use to declare their options, behind a light header. CLI11 is
// header-only and its inline code costs ~19 s of compile per file at -O2; confined to options.cc
// and dispatch.cc it is compiled twice instead of in every command's file.

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace pif {

// One declared option; the calls chain like CLI11's (`->required()->capture_default_str()`).
class OptionHandle {
 public:
  explicit OptionHandle(CLI::Option* option) : option_(option) {}
  // The option must be given.
  OptionHandle* required();
  // `--help` shows the bound variable's value at declaration as the default.
  OptionHandle* capture_default_str();
  // A list option also splits each value at `separator` (`--lmax 2,4,6`).
  OptionHandle* delimiter(char separator);
  // Whether a list option takes the words after it that are not options (`--circle a b`).
  OptionHandle* allow_extra_args(bool allow);

 private:
  CLI::Option* option_;  // owned by the CLI::App
};

// A command's (or subcommand's) option table, bound to fields of the command's options struct.
class OptionSet {
 public:
  explicit OptionSet(CLI::App* app) : app_(app) {}
  OptionSet(const OptionSet&) = delete;
  OptionSet& operator=(const OptionSet&) = delete;
  ~OptionSet();

  // An option with a value ("--name" or "-n,--name"; a name without dashes is positional), bound to
  // `value`. Instantiated in options.cc for the types the commands use.
  template <typename T>
  OptionHandle* add_option(const std::string& name, T& value, const std::string& description);
  // A flag without a value: `value` becomes true when given.
  OptionHandle* add_flag(const std::string& name, bool& value, const std::string& description);
  // Exactly between `min` and `max` subcommands must be named.
  void require_subcommand(int min, int max);
  // A subcommand whose unknown options fall through to its parent; owned by this set.
  OptionSet* add_subcommand(const std::string& name, const std::string& summary);
  // Whether this (sub)command was named on the command line, after parsing.
  bool parsed() const;
  // The CLI11 app behind this set (for dispatch.cc, the one other file that includes CLI11).
  CLI::App* app() const { return app_; }

 private:
  CLI::App* app_;                                       // owned by the caller or the parent app
  std::vector<std::unique_ptr<OptionHandle>> handles_;  // the options declared here
  std::vector<std::unique_ptr<OptionSet>> subcommands_;
};

}  // namespace pif
