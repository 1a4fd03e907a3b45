#include "common/config/parse.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "common/config/detail/resolved.hpp"
#include "common/config/detail/text.hpp"
#include "common/config/detail/yaml_writer.hpp"
#include "common/config/units.hpp"
#include "common/core/error.hpp"

namespace valvesim::config {

namespace {

using detail::Entry;
using detail::MapData;

int line_of(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : fallback;
}

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// "in section 'solid'" / "at the top level".
std::string in_section(const std::string& path) {
  return path.empty() ? "at the top level" : "in section '" + path + "'";
}

// The value as the user wrote it, on one line, for messages.
std::string inline_text(const YAML::Node& node) {
  std::string out;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out = node.Scalar();
      break;
    case YAML::NodeType::Sequence: {
      std::vector<std::string> items;
      for (const auto& item : node) items.push_back(inline_text(item));
      out = "[" + detail::join(items) + "]";
      break;
    }
    case YAML::NodeType::Map: {
      std::vector<std::string> items;
      for (const auto& pair : node) {
        items.push_back(inline_text(pair.first) + ": " + inline_text(pair.second));
      }
      out = "{" + detail::join(items) + "}";
      break;
    }
    default:
      break;
  }
  constexpr std::size_t kMax = 80;
  if (out.size() > kMax) out = out.substr(0, kMax - 3) + "...";
  return out;
}

std::string what_it_is(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a section (map)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Scalar:
      return "the value '" + node.Scalar() + "'";
    default:
      return "no value";
  }
}

// "choose a value in (0, 0.5] Pa" / "choose a value > 0 Pa".
std::string range_fix(const std::string& described) {
  const bool interval = !described.empty() && (described[0] == '[' || described[0] == '(');
  return std::string("choose a value ") + (interval ? "in " : "") + described;
}

std::string with_help(const std::string& fix, const Field& field) {
  return fix + " (" + field.key + ": " + field.help + ")";
}

bool parse_bool(const std::string& text, bool& value) {
  static const char* const kTrue[] = {"true", "True", "TRUE", "yes", "Yes",
                                      "YES",  "on",   "On",   "ON"};
  static const char* const kFalse[] = {"false", "False", "FALSE", "no", "No",
                                       "NO",    "off",   "Off",   "OFF"};
  const auto is = [&](const char* word) { return text == word; };
  if (std::any_of(std::begin(kTrue), std::end(kTrue), is)) {
    value = true;
    return true;
  }
  if (std::any_of(std::begin(kFalse), std::end(kFalse), is)) {
    value = false;
    return true;
  }
  return false;
}

class Resolver {
 public:
  explicit Resolver(std::string file) : file_(std::move(file)) {}

  std::shared_ptr<const MapData> map(const YAML::Node* yaml,
                                     const std::shared_ptr<const Schema>& schema,
                                     const std::string& path, int line) {
    auto data = std::make_shared<MapData>();
    data->file = file_;
    data->path = path;
    data->line = line;
    data->schema = schema;
    const Schema& s = *schema;

    struct Pair {
      std::string key;
      int line;
      YAML::Node value;
    };
    std::vector<Pair> pairs;
    if (yaml != nullptr && yaml->IsMap()) {
      std::map<std::string, int> seen;
      for (const auto& item : *yaml) {
        const int key_line = line_of(item.first, line);
        if (!item.first.IsScalar()) {
          throw Error("a key must be a plain name, not " + what_it_is(item.first),
                      at(key_line, path, inline_text(item.first)),
                      "write keys as 'name: value' with names of letters, digits and '_'");
        }
        const std::string key = item.first.Scalar();
        const auto [it, inserted] = seen.emplace(key, key_line);
        if (!inserted) {
          throw Error("key '" + key + "' is given twice " + in_section(path) + " (first on line " +
                          std::to_string(it->second) + ")",
                      at(key_line, child_path(path, key), inline_text(item.second)),
                      "remove one of the two");
        }
        pairs.push_back(Pair{key, key_line, item.second});
      }
    }

    if (const OneOf* part = s.alternatives()) {
      data->alternative = select_alternative(*part, pairs, path, line);
    }

    for (const Pair& pair : pairs) {
      const Field* field = detail::find_field(s, data->alternative, pair.key);
      if (field == nullptr)
        unknown_key(s, data->alternative, pair.key, pair.line, pair.value, path);
      Entry entry;
      entry.field = field;
      entry.given = true;
      entry.line = pair.line;
      entry.text = inline_text(pair.value);
      resolve(entry, *field, pair.value, child_path(path, pair.key), pair.line);
      data->entries.emplace(pair.key, std::move(entry));
    }

    for (const Field* field : s.ordered_fields(data->alternative)) {
      if (data->entries.count(field->key) != 0) continue;
      const std::string field_path = child_path(path, field->key);
      if (field->presence == Presence::is_required) missing(*field, path, line);
      if (field->presence == Presence::is_optional) continue;
      Entry entry;
      entry.field = field;
      entry.line = line;
      if (field->kind == Kind::section) {
        entry.section = map(nullptr, field->schema, field_path, line);
      } else if (field->kind != Kind::list) {
        entry.value = field->default_value;
        entry.text = detail::yaml_value(field->default_value);
      }
      data->entries.emplace(field->key, std::move(entry));
    }
    return data;
  }

 private:
  ErrorContext at(int line, const std::string& field, const std::string& value) const {
    return ErrorContext{.file = file_, .line = line, .field = field, .value = value};
  }

  template <class Pairs>
  std::string select_alternative(const OneOf& part, const Pairs& pairs, const std::string& path,
                                 int line) const {
    const std::string& key = part.discriminator.key;
    const std::string choices = detail::join(part.names());
    const auto it =
        std::find_if(pairs.begin(), pairs.end(), [&](const auto& pair) { return pair.key == key; });
    if (it == pairs.end()) {
      throw Error("missing required key '" + key + "' " + in_section(path),
                  at(line, child_path(path, key), ""),
                  "add '" + key + ": <" + detail::join(part.names(), "|") + ">' (" +
                      part.discriminator.help + ")");
    }
    const std::string field_path = child_path(path, key);
    if (!it->value.IsScalar()) {
      throw Error("expects one of " + choices + ", not " + what_it_is(it->value),
                  at(it->line, field_path, inline_text(it->value)),
                  "write e.g. '" + key + ": " + part.names().front() + "'");
    }
    const std::string name = it->value.Scalar();
    if (part.find(name) == nullptr) {
      throw Error(
          "unknown " + key + " '" + name + "' " + in_section(path), at(it->line, field_path, name),
          detail::did_you_mean(detail::nearest(name, part.names())) + "Choose one of: " + choices);
    }
    return name;
  }

  [[noreturn]] void unknown_key(const Schema& s, const std::string& alternative,
                                const std::string& key, int line, const YAML::Node& value,
                                const std::string& path) const {
    std::vector<std::string> valid;
    for (const Field* field : s.ordered_fields(alternative)) valid.push_back(field->key);
    const ErrorContext where = at(line, child_path(path, key), inline_text(value));
    const OneOf* part = s.alternatives();
    if (part != nullptr && s.declares(key)) {
      std::vector<std::string> owners;
      for (const auto& [name, schema] : part->alternatives) {
        if (schema->find(key) != nullptr) owners.push_back(name);
      }
      const std::string& discriminator = part->discriminator.key;
      throw Error("key '" + key + "' is not valid " + in_section(path) + " with " + discriminator +
                      " '" + alternative + "'; it belongs to " + discriminator + " '" +
                      detail::join(owners, "' or '") + "'",
                  where,
                  "remove '" + key + "' or set '" + discriminator + ": " + owners.front() +
                      "'. The keys allowed with " + discriminator + " '" + alternative +
                      "' are: " + detail::join(valid));
    }
    const std::string label =
        in_section(path) +
        (alternative.empty() ? "" : " with " + part->discriminator.key + " '" + alternative + "'");
    throw Error("unknown key '" + key + "' " + label, where,
                detail::did_you_mean(detail::nearest(key, valid)) + "The keys allowed " + label +
                    " are: " + detail::join(valid));
  }

  [[noreturn]] void missing(const Field& field, const std::string& path, int line) const {
    std::string example = "<value>";
    if (field.kind == Kind::section) example = "{...}";
    if (field.kind == Kind::list) example = "[{...}]";
    if (field.kind == Kind::string && !field.allowed.empty()) {
      example = "<" + detail::join(field.allowed, "|") + ">";
    }
    if (field.kind == Kind::real && !field.unit.empty()) example = "<value in " + field.unit + ">";
    throw Error("missing required key '" + field.key + "' " + in_section(path),
                at(line, child_path(path, field.key), ""),
                "add '" + field.key + ": " + example + "' (" + field.help + ")");
  }

  double real(const Field& field, const YAML::Node& node, const std::string& path, int line) const {
    const ErrorContext where = at(line, path, inline_text(node));
    const std::string unit_name =
        field.unit.empty() ? "" : " in " + field.unit + " (" + dimension_name(field.unit) + ")";
    if (!node.IsScalar()) {
      throw Error("expects a number" + unit_name + ", not " + what_it_is(node), where,
                  with_help("write a single number, e.g. '" + field.key + ": 1.5'", field));
    }
    double value = 0.0;
    try {
      value = parse_quantity(node.Scalar(), field.unit);
    } catch (const Error& e) {
      throw Error(e.problem(), where, e.fix());
    }
    if (!field.range.contains(value)) {
      const std::string described = field.range.describe(field.unit);
      const std::string si = detail::format_real(value);
      const bool converted = detail::trim(node.Scalar()) != si;
      throw Error("is out of range " + described +
                      (converted ? " (it is " + si + " " + field.unit + " in SI units)" : ""),
                  where, with_help(range_fix(described), field));
    }
    return value;
  }

  long integer(const Field& field, const YAML::Node& node, const std::string& path,
               int line) const {
    const ErrorContext where = at(line, path, inline_text(node));
    const std::string example = "write a whole number such as 3";
    if (!node.IsScalar()) {
      throw Error("expects an integer, not " + what_it_is(node), where, with_help(example, field));
    }
    std::string_view text = detail::trim(node.Scalar());
    const bool sign = !text.empty() && (text[0] == '+' || text[0] == '-');
    const bool digits = text.size() > (sign ? 1u : 0u) &&
                        std::all_of(text.begin() + (sign ? 1 : 0), text.end(), [](char c) {
                          return std::isdigit(static_cast<unsigned char>(c)) != 0;
                        });
    if (!digits) {
      const bool real_like = detail::scan_number(text) == text.size() && !text.empty();
      throw Error(real_like ? "expects an integer, written without decimal point or exponent"
                            : "expects an integer",
                  where, with_help(example, field));
    }
    if (text[0] == '+') text.remove_prefix(1);
    long value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc{} || end != text.data() + text.size()) {
      throw Error("is too large for an integer", where, with_help(example, field));
    }
    if (!field.integer_range.contains(value)) {
      const std::string described = field.integer_range.describe();
      throw Error("is out of range " + described, where, with_help(range_fix(described), field));
    }
    return value;
  }

  std::string text(const Field& field, const YAML::Node& node, const std::string& path,
                   int line) const {
    const ErrorContext where = at(line, path, inline_text(node));
    if (!node.IsScalar()) {
      throw Error(
          "expects a text value, not " + what_it_is(node), where,
          with_help(field.allowed.empty() ? "write a single value, e.g. '" + field.key + ": name'"
                                          : "choose one of: " + detail::join(field.allowed),
                    field));
    }
    const std::string value = node.Scalar();
    if (!field.allowed.empty() &&
        std::find(field.allowed.begin(), field.allowed.end(), value) == field.allowed.end()) {
      throw Error("'" + value + "' is not an allowed value", where,
                  detail::did_you_mean(detail::nearest(value, field.allowed)) +
                      "Choose one of: " + detail::join(field.allowed));
    }
    return value;
  }

  void resolve(Entry& entry, const Field& field, const YAML::Node& node, const std::string& path,
               int line) {
    const ErrorContext where = at(line, path, inline_text(node));
    const bool empty = node.IsNull() || !node.IsDefined();
    if (empty && field.kind != Kind::section && field.kind != Kind::list) {
      throw Error("has no value", where,
                  field.presence == Presence::defaulted
                      ? "write a value after the ':' or remove the key to use the default " +
                            detail::yaml_value(field.default_value)
                      : "write a value after the ':'");
    }
    switch (field.kind) {
      case Kind::real:
        entry.value = real(field, node, path, line);
        return;
      case Kind::integer:
        entry.value = integer(field, node, path, line);
        return;
      case Kind::boolean: {
        bool value = false;
        if (!node.IsScalar() || !parse_bool(node.Scalar(), value)) {
          throw Error("expects true or false", where, "write true or false");
        }
        entry.value = value;
        return;
      }
      case Kind::string:
        entry.value = text(field, node, path, line);
        return;
      case Kind::real_vector:
        entry.value = real_vector(field, node, path, line);
        return;
      case Kind::string_list:
        entry.value = string_list(field, node, path, line);
        return;
      case Kind::section:
        if (!empty && !node.IsMap()) {
          throw Error("expects a section (a map of 'key: value' lines), not " + what_it_is(node),
                      where,
                      "write the keys of '" + field.key + "' indented on the lines below it");
        }
        entry.section = map(&node, field.schema, path, line);
        return;
      case Kind::list:
        entry.items = list(field, node, path, line);
        return;
    }
  }

  std::vector<double> real_vector(const Field& field, const YAML::Node& node,
                                  const std::string& path, int line) const {
    const std::string count = field.length > 0 ? std::to_string(field.length) + " " : "";
    const std::string example = field.length == 3 ? "[0, 0, 1]" : "[1.0, 2.0]";
    if (!node.IsSequence()) {
      throw Error("expects a list of " + count + "numbers, not " + what_it_is(node),
                  at(line, path, inline_text(node)),
                  with_help("write e.g. '" + field.key + ": " + example + "'", field));
    }
    if (field.length > 0 && node.size() != static_cast<std::size_t>(field.length)) {
      throw Error(
          "expects " + std::to_string(field.length) + " values, got " + std::to_string(node.size()),
          at(line, path, inline_text(node)),
          with_help("give exactly " + std::to_string(field.length) + " values", field));
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node element = node[i];
      const int element_line = line_of(element, line);
      if (!element.IsScalar()) {
        throw Error("expects a number, not " + what_it_is(element),
                    at(element_line, index_path(path, i), inline_text(element)),
                    with_help("write a flat list, e.g. " + example, field));
      }
      values.push_back(real(field, element, index_path(path, i), element_line));
    }
    return values;
  }

  std::vector<std::string> string_list(const Field& field, const YAML::Node& node,
                                       const std::string& path, int line) const {
    if (!node.IsSequence()) {
      throw Error("expects a list of text values, not " + what_it_is(node),
                  at(line, path, inline_text(node)),
                  with_help("write e.g. '" + field.key + ": [a, b]'", field));
    }
    std::vector<std::string> values;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node element = node[i];
      if (!element.IsScalar()) {
        throw Error("expects a text value, not " + what_it_is(element),
                    at(line_of(element, line), index_path(path, i), inline_text(element)),
                    with_help("write a flat list, e.g. [a, b]", field));
      }
      values.push_back(element.Scalar());
    }
    return values;
  }

  std::vector<std::shared_ptr<const MapData>> list(const Field& field, const YAML::Node& node,
                                                   const std::string& path, int line) {
    const bool empty = node.IsNull() || !node.IsDefined();
    if (!empty && !node.IsSequence()) {
      throw Error("expects a list of sections (items starting with '- '), not " + what_it_is(node),
                  at(line, path, inline_text(node)),
                  with_help("write each item on its own line as '- key: value'", field));
    }
    std::vector<std::shared_ptr<const MapData>> items;
    if (!empty) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        const YAML::Node item = node[i];
        const int item_line = line_of(item, line);
        const std::string item_path = index_path(path, i);
        if (!item.IsMap() && !item.IsNull()) {
          throw Error(
              "expects each item of '" + field.key + "' to be a section (map), not " +
                  what_it_is(item),
              at(item_line, item_path, inline_text(item)),
              "write the item as '- key: value' with the keys of one " + field.key + " item");
        }
        items.push_back(map(&item, field.schema, item_path, item_line));
      }
    }
    if (items.empty() && field.presence == Presence::is_required) {
      throw Error("needs at least one item", at(line, path, inline_text(node)),
                  with_help("add an item as '- key: value'", field));
    }
    return items;
  }

  std::string file_;
};

}  // namespace

Node parse_string(const std::string& yaml, const Schema& schema, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    // yaml-cpp reports an unclosed bracket at the end of input: clamp to the last line.
    const auto lines = static_cast<int>(std::count(yaml.begin(), yaml.end(), '\n') +
                                        (!yaml.empty() && yaml.back() != '\n' ? 1 : 0));
    const int line = e.mark.line >= 0 ? std::min(e.mark.line + 1, std::max(lines, 1)) : 0;
    throw Error("YAML syntax error: " + e.msg,
                ErrorContext{.file = source_name, .line = line, .field = {}, .value = {}},
                "correct the YAML near this line (indentation, a missing ':', an unclosed "
                "bracket or quote)");
  } catch (const YAML::Exception& e) {
    throw Error("the YAML could not be read: " + e.msg, ErrorContext{.file = source_name},
                "check that the file is a YAML document");
  }
  const int line = line_of(root, 1);
  if (!root.IsMap() && !root.IsNull()) {
    throw Error("the case file must be a map of 'key: value' lines, not " + what_it_is(root),
                ErrorContext{.file = source_name, .line = line, .field = {}, .value = {}},
                "start the file with top-level keys such as those listed by "
                "'valvesim case --print-defaults'");
  }
  Resolver resolver(source_name);
  auto data = resolver.map(&root, std::make_shared<const Schema>(schema), "", line);
  return detail::NodeAccess::make(std::move(data));
}

Node parse_file(const std::string& path, const Schema& schema) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error("cannot open the case file", ErrorContext{.file = path},
                "check that the file exists and is readable");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw Error("cannot read the case file", ErrorContext{.file = path},
                "check that the file is readable");
  }
  return parse_string(text.str(), schema, path);
}

}  // namespace valvesim::config
