#pragma once
// Runs the pif command in-process for CLI tests, the way the binary does.

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "apps/command.h"

namespace pif {

// Exit code and both output streams of one invocation.
struct Result {
  int code;
  std::string out;
  std::string err;
};

// Runs `pif args...` through RunPif.
inline Result RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), "pif");
  std::ostringstream out, err;
  const int code = RunPif(args, out, err);
  return {code, out.str(), err.str()};
}

// Number of lines; every error must be exactly one.
inline int Lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace pif
