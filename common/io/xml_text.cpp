#include "common/io/xml_text.hpp"

#include <cctype>

namespace valvesim::io {

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace detail {

std::string xml_unescape(const std::string& s) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    bool matched = false;
    if (s[i] == '&') {
      for (const auto& [entity, c] : kEntities) {
        const std::string e(entity);
        if (s.compare(i, e.size(), e) == 0) {
          out += c;
          i += e.size() - 1;
          matched = true;
          break;
        }
      }
    }
    if (!matched) out += s[i];
  }
  return out;
}

int line_of(const std::string& text, std::size_t pos) {
  int line = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
  }
  return line;
}

std::optional<XmlAttributes> parse_xml_attributes(const std::string& body) {
  XmlAttributes out;
  std::size_t i = 0;
  auto skip_space = [&] {
    while (i < body.size() && std::isspace(static_cast<unsigned char>(body[i]))) ++i;
  };
  while (true) {
    skip_space();
    if (i >= body.size() || body[i] == '/') return out;
    const std::size_t name_begin = i;
    while (i < body.size() && body[i] != '=' && !std::isspace(static_cast<unsigned char>(body[i])))
      ++i;
    std::string name = body.substr(name_begin, i - name_begin);
    skip_space();
    if (name.empty() || i >= body.size() || body[i] != '=') return std::nullopt;
    ++i;
    skip_space();
    if (i >= body.size() || (body[i] != '"' && body[i] != '\'')) return std::nullopt;
    const char quote = body[i++];
    const std::size_t value_end = body.find(quote, i);
    if (value_end == std::string::npos) return std::nullopt;
    out.emplace_back(std::move(name), xml_unescape(body.substr(i, value_end - i)));
    i = value_end + 1;
  }
}

}  // namespace detail
}  // namespace valvesim::io
