#include "common/config/describe.hpp"

#include "common/config/detail/resolved.hpp"
#include "common/config/detail/text.hpp"
#include "common/config/detail/yaml_writer.hpp"
#include "common/config/units.hpp"

namespace valvesim::config {

namespace {

using detail::YamlLines;

std::string unit_text(const std::string& unit) { return unit + " (" + dimension_name(unit) + ")"; }

// "real, Pa (pressure), > 0: Young's modulus".
std::string field_comment(const Field& field) {
  std::vector<std::string> parts;
  switch (field.kind) {
    case Kind::real:
      parts.emplace_back("real");
      if (!field.unit.empty()) parts.push_back(unit_text(field.unit));
      if (field.range.bounded()) parts.push_back(field.range.describe());
      break;
    case Kind::integer:
      parts.emplace_back("integer");
      if (field.integer_range.bounded()) parts.push_back(field.integer_range.describe());
      break;
    case Kind::boolean:
      parts.emplace_back("true/false");
      break;
    case Kind::string:
      parts.push_back(field.allowed.empty() ? "text"
                                            : "one of {" + detail::join(field.allowed) + "}");
      break;
    case Kind::real_vector:
      parts.push_back(field.length > 0 ? std::to_string(field.length) + " reals" : "list of reals");
      if (!field.unit.empty()) parts.push_back(unit_text(field.unit));
      if (field.range.bounded()) parts.push_back("each " + field.range.describe());
      break;
    case Kind::string_list:
      parts.emplace_back("list of texts");
      break;
    case Kind::section:
      parts.emplace_back(field.presence == Presence::is_required   ? "section, required"
                         : field.presence == Presence::is_optional ? "section, optional"
                                                                   : "section");
      break;
    case Kind::list:
      parts.emplace_back(field.presence == Presence::is_required
                             ? "list of sections, at least one, each item as below"
                             : "list of sections, empty by default, each item as below");
      break;
  }
  return detail::join(parts) + ": " + field.help;
}

std::string value_text(const Field& field) {
  switch (field.presence) {
    case Presence::is_required:
      return "<required>";
    case Presence::is_optional:
      return "<optional>";
    case Presence::defaulted:
      break;
  }
  return detail::yaml_value(field.default_value);
}

// `column` < 0: written as is; otherwise commented out with "# " at that column.
void describe_map(YamlLines& out, const Schema& schema, int indent, int column);

void describe_field(YamlLines& out, const Field& field, int indent, int column) {
  const std::string comment = field_comment(field);
  switch (field.kind) {
    case Kind::section: {
      const bool empty = field.schema->fields().empty() && field.schema->alternatives() == nullptr;
      if (empty) {
        out.add(indent, field.key + ": {}", comment, column);
        return;
      }
      // An optional section is shown commented out: uncomment it to use it.
      const int inner = column >= 0 || field.presence != Presence::is_optional ? column : indent;
      out.add(indent, field.key + ":", comment, inner);
      describe_map(out, *field.schema, indent + 2, inner);
      return;
    }
    case Kind::list: {
      // A list that may be empty starts empty: its item template is commented out.
      const int inner =
          column >= 0 || field.presence == Presence::is_required ? column : indent + 2;
      out.add(indent, field.key + ":", comment, column);
      const std::size_t first = out.size();
      describe_map(out, *field.schema, indent + 4, inner);
      if (out.size() == first) out.add(indent + 4, "{}", "", inner);
      out.mark_item(first);
      return;
    }
    default:
      out.add(indent, field.key + ": " + value_text(field), comment, column);
      return;
  }
}

void describe_map(YamlLines& out, const Schema& schema, int indent, int column) {
  const std::vector<Field>& fields = schema.fields();
  const OneOf* part = schema.alternatives();
  const std::size_t split = part != nullptr ? part->position : fields.size();
  for (std::size_t i = 0; i < split; ++i) describe_field(out, fields[i], indent, column);
  if (part != nullptr) {
    const Field& discriminator = part->discriminator;
    out.add(indent, discriminator.key + ": <required>",
            "one of {" + detail::join(part->names()) +
                "}, selects the keys below: " + discriminator.help,
            column);
    const int inner = column >= 0 ? column : indent;
    for (const auto& [name, alternative] : part->alternatives) {
      const bool none = alternative->fields().empty();
      out.add(indent,
              "with " + discriminator.key + ": " + name + (none ? " (no further keys)" : ""), "",
              inner);
      describe_map(out, *alternative, indent, inner);
    }
  }
  for (std::size_t i = split; i < fields.size(); ++i) {
    describe_field(out, fields[i], indent, column);
  }
}

void write_map(YamlLines& out, const detail::MapData& data, int indent) {
  for (const Field* field : data.schema->ordered_fields(data.alternative)) {
    const auto it = data.entries.find(field->key);
    if (it == data.entries.end()) {
      out.add(indent, field->key + ": <optional, not given>", "", indent);
      continue;
    }
    const detail::Entry& entry = it->second;
    std::string comment = field->unit;
    if (!entry.given) comment += comment.empty() ? "default" : ", default";
    switch (field->kind) {
      case Kind::section:
        if (entry.section->entries.empty()) {
          out.add(indent, field->key + ": {}", comment);
        } else {
          out.add(indent, field->key + ":", comment);
          write_map(out, *entry.section, indent + 2);
        }
        break;
      case Kind::list:
        if (entry.items.empty()) {
          out.add(indent, field->key + ": []", comment);
          break;
        }
        out.add(indent, field->key + ":", comment);
        for (const auto& item : entry.items) {
          const std::size_t first = out.size();
          if (item->entries.empty()) {
            out.add(indent + 4, "{}");
          } else {
            write_map(out, *item, indent + 4);
          }
          out.mark_item(first);
        }
        break;
      default:
        out.add(indent, field->key + ": " + detail::yaml_value(entry.value), comment);
        break;
    }
  }
}

}  // namespace

std::string describe(const Schema& schema) {
  YamlLines out;
  out.add(0, "valvesim case file: every key with its default (values in SI units;", "", 0);
  out.add(0, "input may use other units, e.g. '1.2 MPa'). <required> keys must be given,", "", 0);
  out.add(0, "<optional> keys may be left out; commented blocks show alternatives.", "", 0);
  describe_map(out, schema, 0, -1);
  return out.render();
}

std::string resolved_yaml(const Node& node) {
  const detail::MapData& data = detail::NodeAccess::data(node);
  YamlLines out;
  out.add(0,
          "Resolved configuration" + (data.file.empty() ? "" : " of " + data.file) +
              (data.path.empty() ? "" : ", section '" + data.path + "'") +
              ": input and defaults, values in SI units.",
          "", 0);
  write_map(out, data, 0);
  return out.render();
}

}  // namespace valvesim::config
