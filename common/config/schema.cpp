#include "common/config/schema.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "common/config/detail/text.hpp"
#include "common/config/units.hpp"

namespace valvesim::config {

// ---- ranges ---------------------------------------------------------------------------

bool Range::bounded() const { return std::isfinite(min) || std::isfinite(max); }

bool Range::contains(double value) const {
  const bool above = min_inclusive ? value >= min : value > min;
  const bool below = max_inclusive ? value <= max : value < max;
  return above && below;
}

std::string Range::describe(const std::string& unit) const {
  const std::string suffix = unit.empty() ? "" : " " + unit;
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string(min_inclusive ? "[" : "(") + detail::format_real(min) + ", " +
           detail::format_real(max) + (max_inclusive ? "]" : ")") + suffix;
  }
  if (has_min) return std::string(min_inclusive ? ">= " : "> ") + detail::format_real(min) + suffix;
  if (has_max) return std::string(max_inclusive ? "<= " : "< ") + detail::format_real(max) + suffix;
  return "any value";
}

std::string IntegerRange::describe() const {
  if (min != LONG_MIN && max != LONG_MAX) {
    std::string out(1, '[');
    out += std::to_string(min);
    out += ", ";
    out += std::to_string(max);
    out += ']';
    return out;
  }
  if (min != LONG_MIN) return ">= " + std::to_string(min);
  if (max != LONG_MAX) return "<= " + std::to_string(max);
  return "any value";
}

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::real:
      return "real";
    case Kind::integer:
      return "integer";
    case Kind::boolean:
      return "boolean";
    case Kind::string:
      return "string";
    case Kind::real_vector:
      return "real vector";
    case Kind::string_list:
      return "string list";
    case Kind::section:
      return "section";
    case Kind::list:
      return "list";
  }
  return "?";
}

// ---- one_of ---------------------------------------------------------------------------

const Schema* OneOf::find(const std::string& name) const {
  for (const auto& [alternative, schema] : alternatives) {
    if (alternative == name) return schema.get();
  }
  return nullptr;
}

std::vector<std::string> OneOf::names() const {
  std::vector<std::string> out;
  for (const auto& alternative : alternatives) out.push_back(alternative.first);
  return out;
}

// ---- declaration checks -----------------------------------------------------------------

namespace {

[[noreturn]] void declaration_error(const std::string& key, const std::string& problem) {
  throw std::logic_error("config schema: key '" + key + "': " + problem);
}

void check_key_spelling(const std::string& key) {
  const bool valid = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  });
  if (!valid) declaration_error(key, "keys may contain only letters, digits and '_'");
}

void check_unit(const Field& field) {
  bool coherent = false;
  try {
    coherent = is_coherent_si(field.unit);
  } catch (const std::exception& e) {
    declaration_error(field.key, "unit '" + field.unit + "' does not parse: " + e.what());
  }
  if (!coherent) {
    declaration_error(field.key, "unit '" + field.unit +
                                     "' is not a coherent SI unit; declare keys in SI units "
                                     "(values are converted on input)");
  }
}

void check_real_default(const Field& field, double value) {
  if (!std::isfinite(value)) declaration_error(field.key, "default is not finite");
  if (!field.range.contains(value)) {
    declaration_error(field.key, "default " + detail::format_real(value) + " is outside " +
                                     field.range.describe());
  }
}

void check_range(const Field& field) {
  const Range& r = field.range;
  if (std::isnan(r.min) || std::isnan(r.max) || r.min > r.max ||
      (r.min == r.max && !(r.min_inclusive && r.max_inclusive))) {
    declaration_error(field.key, "empty range " + r.describe());
  }
}

}  // namespace

void Schema::check_new_key(const std::string& key) const {
  check_key_spelling(key);
  if (declares(key)) declaration_error(key, "declared twice in the same section");
}

void Schema::add(Field field) {
  check_new_key(field.key);
  if (field.help.empty()) declaration_error(field.key, "a help text is required");
  fields_.push_back(std::move(field));
}

// ---- builder --------------------------------------------------------------------------

Schema& Schema::real(const std::string& key, Default<double> value, const std::string& unit,
                     const std::string& help, Range range) {
  Field field{.key = key, .kind = Kind::real, .help = help, .presence = value.presence()};
  field.unit = unit;
  field.range = range;
  check_unit(field);
  check_range(field);
  if (field.presence == Presence::defaulted) {
    check_real_default(field, value.value());
    field.default_value = value.value();
  }
  add(std::move(field));
  return *this;
}

Schema& Schema::integer(const std::string& key, Default<long> value, const std::string& help,
                        IntegerRange range) {
  Field field{.key = key, .kind = Kind::integer, .help = help, .presence = value.presence()};
  field.integer_range = range;
  if (range.min > range.max) declaration_error(key, "empty range " + range.describe());
  if (field.presence == Presence::defaulted) {
    if (!range.contains(value.value())) {
      declaration_error(
          key, "default " + std::to_string(value.value()) + " is outside " + range.describe());
    }
    field.default_value = value.value();
  }
  add(std::move(field));
  return *this;
}

Schema& Schema::boolean(const std::string& key, Default<bool> value, const std::string& help) {
  Field field{.key = key, .kind = Kind::boolean, .help = help, .presence = value.presence()};
  if (field.presence == Presence::defaulted) field.default_value = value.value();
  add(std::move(field));
  return *this;
}

Schema& Schema::string(const std::string& key, Default<std::string> value, const std::string& help,
                       std::vector<std::string> allowed) {
  Field field{.key = key, .kind = Kind::string, .help = help, .presence = value.presence()};
  field.allowed = std::move(allowed);
  if (field.presence == Presence::defaulted) {
    if (!field.allowed.empty() && std::find(field.allowed.begin(), field.allowed.end(),
                                            value.value()) == field.allowed.end()) {
      declaration_error(key, "default '" + value.value() + "' is not one of the allowed values");
    }
    field.default_value = value.value();
  }
  add(std::move(field));
  return *this;
}

Schema& Schema::real_vector(const std::string& key, Default<std::vector<double>> value, int length,
                            const std::string& unit, const std::string& help, Range range) {
  Field field{.key = key, .kind = Kind::real_vector, .help = help, .presence = value.presence()};
  field.unit = unit;
  field.range = range;
  field.length = length;
  if (length < -1 || length == 0) declaration_error(key, "length must be positive or -1 (any)");
  check_unit(field);
  check_range(field);
  if (field.presence == Presence::defaulted) {
    if (length != -1 && value.value().size() != static_cast<std::size_t>(length)) {
      declaration_error(key, "default has " + std::to_string(value.value().size()) +
                                 " values, the declared length is " + std::to_string(length));
    }
    for (double v : value.value()) check_real_default(field, v);
    field.default_value = value.value();
  }
  add(std::move(field));
  return *this;
}

Schema& Schema::string_list(const std::string& key, Default<std::vector<std::string>> value,
                            const std::string& help) {
  Field field{.key = key, .kind = Kind::string_list, .help = help, .presence = value.presence()};
  if (field.presence == Presence::defaulted) field.default_value = value.value();
  add(std::move(field));
  return *this;
}

Schema& Schema::section(const std::string& key, Schema sub, const std::string& help) {
  Field field{.key = key, .kind = Kind::section, .help = help};
  field.schema = std::make_shared<const Schema>(std::move(sub));
  add(std::move(field));
  return *this;
}

Schema& Schema::section(const std::string& key, Schema sub, const std::string& help, Required) {
  Field field{.key = key, .kind = Kind::section, .help = help, .presence = Presence::is_required};
  field.schema = std::make_shared<const Schema>(std::move(sub));
  add(std::move(field));
  return *this;
}

Schema& Schema::section(const std::string& key, Schema sub, const std::string& help, Optional) {
  Field field{.key = key, .kind = Kind::section, .help = help, .presence = Presence::is_optional};
  field.schema = std::make_shared<const Schema>(std::move(sub));
  add(std::move(field));
  return *this;
}

Schema& Schema::list(const std::string& key, Schema item, const std::string& help) {
  Field field{.key = key, .kind = Kind::list, .help = help};
  field.schema = std::make_shared<const Schema>(std::move(item));
  add(std::move(field));
  return *this;
}

Schema& Schema::list(const std::string& key, Schema item, const std::string& help, Required) {
  Field field{.key = key, .kind = Kind::list, .help = help, .presence = Presence::is_required};
  field.schema = std::make_shared<const Schema>(std::move(item));
  add(std::move(field));
  return *this;
}

Schema& Schema::one_of(const std::string& discriminator, const std::string& help,
                       std::map<std::string, Schema> alternatives) {
  if (one_of_) declaration_error(discriminator, "a section may hold only one one_of()");
  check_new_key(discriminator);
  if (help.empty()) declaration_error(discriminator, "a help text is required");
  if (alternatives.empty()) declaration_error(discriminator, "one_of() needs alternatives");

  OneOf part;
  part.discriminator = Field{
      .key = discriminator, .kind = Kind::string, .help = help, .presence = Presence::is_required};
  part.position = fields_.size();
  for (auto& [name, schema] : alternatives) {
    if (name.empty()) declaration_error(discriminator, "an alternative has an empty name");
    if (schema.one_of_) {
      declaration_error(discriminator,
                        "alternative '" + name + "' may not contain its own one_of()");
    }
    for (const Field& field : schema.fields_) {
      if (field.key == discriminator || find(field.key) != nullptr) {
        declaration_error(field.key,
                          "alternative '" + name + "' redeclares a key of the enclosing section");
      }
    }
    part.discriminator.allowed.push_back(name);
    part.alternatives.emplace_back(name, std::make_shared<const Schema>(std::move(schema)));
  }
  one_of_ = std::move(part);
  return *this;
}

// ---- queries --------------------------------------------------------------------------

const Field* Schema::find(const std::string& key) const {
  for (const Field& field : fields_) {
    if (field.key == key) return &field;
  }
  if (one_of_ && one_of_->discriminator.key == key) return &one_of_->discriminator;
  return nullptr;
}

std::vector<const Field*> Schema::ordered_fields(const std::string& alternative) const {
  std::vector<const Field*> out;
  const std::size_t split = one_of_ ? one_of_->position : fields_.size();
  for (std::size_t i = 0; i < split; ++i) out.push_back(&fields_[i]);
  if (one_of_) {
    out.push_back(&one_of_->discriminator);
    if (const Schema* selected = one_of_->find(alternative)) {
      for (const Field& field : selected->fields_) out.push_back(&field);
    }
  }
  for (std::size_t i = split; i < fields_.size(); ++i) out.push_back(&fields_[i]);
  return out;
}

bool Schema::declares(const std::string& key) const {
  if (find(key) != nullptr) return true;
  if (one_of_) {
    for (const auto& alternative : one_of_->alternatives) {
      if (alternative.second->find(key) != nullptr) return true;
    }
  }
  return false;
}

}  // namespace valvesim::config
