// The one file that instantiates CLI11's option code for the commands (see options.h).
#include "apps/options.h"

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>

namespace pif {

OptionHandle* OptionHandle::required() {
  option_->required();
  return this;
}

OptionHandle* OptionHandle::capture_default_str() {
  option_->capture_default_str();
  return this;
}

OptionHandle* OptionHandle::delimiter(char separator) {
  option_->delimiter(separator);
  return this;
}

OptionHandle* OptionHandle::allow_extra_args(bool allow) {
  option_->allow_extra_args(allow);
  return this;
}

OptionSet::~OptionSet() = default;

template <typename T>
OptionHandle* OptionSet::add_option(const std::string& name, T& value,
                                    const std::string& description) {
  handles_.push_back(std::make_unique<OptionHandle>(app_->add_option(name, value, description)));
  return handles_.back().get();
}

OptionHandle* OptionSet::add_flag(const std::string& name, bool& value,
                                  const std::string& description) {
  handles_.push_back(std::make_unique<OptionHandle>(app_->add_flag(name, value, description)));
  return handles_.back().get();
}

void OptionSet::require_subcommand(int min, int max) { app_->require_subcommand(min, max); }

OptionSet* OptionSet::add_subcommand(const std::string& name, const std::string& summary) {
  CLI::App* sub = app_->add_subcommand(name, summary);
  sub->fallthrough();
  subcommands_.push_back(std::make_unique<OptionSet>(sub));
  return subcommands_.back().get();
}

bool OptionSet::parsed() const { return app_->parsed(); }

// The value types the commands bind (a new type: add it here; the linker names what is missing).
template OptionHandle* OptionSet::add_option(const std::string&, std::string&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, int&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, bool&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::int64_t&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, double&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::optional<double>&,
                                             const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, float&, const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::uint64_t&,
                                             const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::vector<std::string>&,
                                             const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::vector<int>&,
                                             const std::string&);
template OptionHandle* OptionSet::add_option(const std::string&, std::vector<double>&,
                                             const std::string&);

}  // namespace pif
