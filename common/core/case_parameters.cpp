#include "common/core/case_parameters.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "common/core/error.hpp"

namespace valvesim {

std::string substitute_parameters(const std::string& text,
                                  const std::map<std::string, std::string>& overrides,
                                  const std::string& source) {
  std::string out;
  out.reserve(text.size());
  std::set<std::string> seen;
  int line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '$' && i + 1 < text.size() && text[i + 1] == '{') {
      const std::size_t close = text.find('}', i);
      const std::size_t newline = text.find('\n', i);
      if (close == std::string::npos || (newline != std::string::npos && newline < close)) {
        throw Error("unterminated parameter marker", {.file = source, .line = line},
                    "write parameters as ${name:default}");
      }
      const std::string body = text.substr(i + 2, close - i - 2);
      const std::size_t colon = body.find(':');
      if (colon == std::string::npos || colon == 0) {
        throw Error("parameter marker without a default",
                    {.file = source, .line = line, .value = "${" + body + "}"},
                    "write parameters as ${name:default}");
      }
      const std::string name = body.substr(0, colon);
      seen.insert(name);
      const auto it = overrides.find(name);
      out += it != overrides.end() ? it->second : body.substr(colon + 1);
      i = close;
      continue;
    }
    out += c;
  }
  for (const auto& [name, value] : overrides) {
    if (!seen.count(name)) {
      std::string known;
      for (const auto& s : seen) known += (known.empty() ? "" : ", ") + s;
      throw Error("the case file has no parameter '" + name + "'",
                  {.file = source, .value = name + "=" + value},
                  known.empty() ? "this case file declares no ${name:default} parameters"
                                : "use one of: " + known);
    }
  }
  return out;
}

std::string read_case_text(const std::string& path,
                           const std::map<std::string, std::string>& overrides) {
  std::ifstream in(path);
  if (!in) {
    throw Error(std::string("cannot open the case file: ") + std::strerror(errno), {.file = path},
                "check the path");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return substitute_parameters(ss.str(), overrides, path);
}

}  // namespace valvesim
