// A small command-line parser for the valvetrain subcommands: "--key value" options,
// repeatable options, flags and positional arguments, with errors that name the option.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace valvetrain_hil::cli {

/// Bad command line: the tool prints the message and exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Arguments {
 public:
  /// @param value_options options that take a value ("--duration")
  /// @param flags options without a value ("--json")
  Arguments(const std::vector<std::string>& args, const std::vector<std::string>& value_options,
            const std::vector<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const;
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;  ///< last given
  std::vector<std::string> values(const std::string& name) const;   ///< all given
  /// Number option; throws UsageError naming the option if it is not a finite number > lo.
  std::optional<double> number(const std::string& name, double lo_exclusive) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
  std::map<std::string, bool> flags_;
};

}  // namespace valvetrain_hil::cli
