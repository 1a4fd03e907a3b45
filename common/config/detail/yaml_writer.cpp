#include "common/config/detail/yaml_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "common/config/detail/text.hpp"

namespace valvesim::config::detail {

namespace {

bool plain_safe(const std::string& text) {
  if (text.empty()) return false;
  const auto first = static_cast<unsigned char>(text.front());
  if (std::isalpha(first) == 0 && first != '_' && first != '/') return false;
  const bool chars_ok = std::all_of(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isalnum(u) != 0 || c == '_' || c == '.' || c == '/' || c == '-';
  });
  if (!chars_ok) return false;
  // Words YAML readers turn into booleans or null.
  static const char* const kReserved[] = {"true", "false", "yes",  "no",  "on", "off",
                                          "y",    "n",     "null", "nan", "inf"};
  const std::string lower = to_lower(text);
  return std::none_of(std::begin(kReserved), std::end(kReserved),
                      [&](const char* word) { return lower == word; });
}

}  // namespace

std::string yaml_scalar(const std::string& text) {
  if (plain_safe(text)) return text;
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\x%02x", u);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

namespace {

// "[a, b]"
std::string flow(const std::vector<std::string>& items) {
  std::string out(1, '[');
  out += join(items);
  out += ']';
  return out;
}

}  // namespace

std::string yaml_value(const Value& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return "~"; }
    std::string operator()(double v) const { return format_real(v); }
    std::string operator()(long v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return yaml_scalar(v); }
    std::string operator()(const std::vector<double>& v) const {
      std::vector<std::string> items;
      for (double x : v) items.push_back(format_real(x));
      return flow(items);
    }
    std::string operator()(const std::vector<std::string>& v) const {
      std::vector<std::string> items;
      for (const auto& x : v) items.push_back(yaml_scalar(x));
      return flow(items);
    }
  };
  return std::visit(Visitor{}, value);
}

void YamlLines::add(int indent, std::string text, std::string comment, int comment_column) {
  lines_.push_back(Line{indent, std::move(text), std::move(comment), comment_column});
}

void YamlLines::mark_item(std::size_t first) {
  if (first >= lines_.size()) return;
  std::size_t target = first;
  while (target < lines_.size() && lines_[target].comment_column >= 0) ++target;
  if (target == lines_.size()) target = first;  // all commented: a template item
  Line& line = lines_[target];
  line.indent -= 2;
  line.text = "- " + line.text;
}

std::string YamlLines::render(std::size_t max_comment_column) const {
  const auto body = [](const Line& line) {
    const int indent = std::max(line.indent, 0);
    if (line.comment_column < 0) {
      return std::string(static_cast<std::size_t>(indent), ' ') + line.text;
    }
    const int column = std::min(line.comment_column, indent);
    return std::string(static_cast<std::size_t>(column), ' ') + "# " +
           std::string(static_cast<std::size_t>(indent - column), ' ') + line.text;
  };
  std::size_t column = 0;
  for (const Line& line : lines_) {
    const std::size_t width = body(line).size();
    if (!line.comment.empty() && width + 2 <= max_comment_column) {
      column = std::max(column, width + 2);
    }
  }
  std::string out;
  for (const Line& line : lines_) {
    std::string text = body(line);
    if (!line.comment.empty()) {
      text += std::string(text.size() + 2 <= column ? column - text.size() : 2, ' ');
      text += "# " + line.comment;
    }
    out += text + "\n";
  }
  return out;
}

}  // namespace valvesim::config::detail
