#include "CliArgs.h"

namespace pamc::cli {

CliArgs::CliArgs(const std::vector<std::string>& words, const std::set<std::string>& valued,
                 const std::set<std::string>& switches) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    if (word.rfind("--", 0) != 0 || word == "--") {
      positional_.push_back(word);
      continue;
    }
    std::string name = word, inline_value;
    const bool has_inline = word.find('=') != std::string::npos;
    if (has_inline) {
      name = word.substr(0, word.find('='));
      inline_value = word.substr(word.find('=') + 1);
    }
    if (switches.contains(name) && !has_inline) {
      switches_.insert(name);
    } else if (valued.contains(name)) {
      if (has_inline) {
        values_[name] = inline_value;
      } else {
        if (i + 1 >= words.size()) throw UsageError("option " + name + " needs a value");
        values_[name] = words[++i];
      }
    } else {
      throw UsageError("unknown option " + word);
    }
  }
}

std::optional<std::string> CliArgs::value(const std::string& option) const {
  const auto it = values_.find(option);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string CliArgs::required(const std::string& option) const {
  const auto v = value(option);
  if (!v) throw UsageError("missing required option " + option);
  return *v;
}

}  // namespace pamc::cli
