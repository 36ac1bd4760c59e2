#pragma once
// A small command-line reader for pamc-cli's subcommands: "--key value" options, "--flag"
// switches and positional arguments, with errors that name the offending word.

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace pamc::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CliArgs {
 public:
  // valued: options that take a value ("--input"); switches: options that do not ("--all").
  CliArgs(const std::vector<std::string>& words, const std::set<std::string>& valued,
          const std::set<std::string>& switches = {});

  std::optional<std::string> value(const std::string& option) const;
  std::string required(const std::string& option) const;
  bool has(const std::string& option) const { return switches_.contains(option); }
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> switches_;
  std::vector<std::string> positional_;
};

}  // namespace pamc::cli
