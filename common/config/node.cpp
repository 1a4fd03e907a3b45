#include "common/config/node.hpp"

#include <stdexcept>

#include "common/config/detail/resolved.hpp"

namespace valvesim::config {

namespace detail {

const Field* find_field(const Schema& schema, const std::string& alternative,
                        const std::string& key) {
  if (const Field* field = schema.find(key)) return field;
  if (const OneOf* part = schema.alternatives()) {
    if (const Schema* selected = part->find(alternative)) return selected->find(key);
  }
  return nullptr;
}

}  // namespace detail

namespace {

std::string section_label(const std::string& path) {
  return path.empty() ? "the top level" : "section '" + path + "'";
}

}  // namespace

Node::Node(std::shared_ptr<const detail::MapData> data) : data_(std::move(data)) {}

const detail::Entry& Node::entry(const std::string& key, Kind kind) const {
  const detail::MapData& map = *data_;
  const Field* field = detail::find_field(*map.schema, map.alternative, key);
  if (field == nullptr) {
    if (map.schema->declares(key)) {
      throw std::logic_error("config: key '" + key + "' of " + section_label(map.path) +
                             " belongs to another alternative than the selected '" +
                             map.alternative + "'; check has() first");
    }
    throw std::logic_error("config: key '" + key + "' is not declared in " +
                           section_label(map.path));
  }
  if (field->kind != kind) {
    throw std::logic_error("config: key '" + path(key) + "' is declared as " +
                           kind_name(field->kind) + ", not as " + kind_name(kind));
  }
  const auto it = map.entries.find(key);
  if (it == map.entries.end()) {
    throw std::logic_error("config: optional key '" + path(key) +
                           "' was not given; check has() first");
  }
  return it->second;
}

double Node::real(const std::string& key) const {
  return std::get<double>(entry(key, Kind::real).value);
}

long Node::integer(const std::string& key) const {
  return std::get<long>(entry(key, Kind::integer).value);
}

bool Node::boolean(const std::string& key) const {
  return std::get<bool>(entry(key, Kind::boolean).value);
}

const std::string& Node::string(const std::string& key) const {
  return std::get<std::string>(entry(key, Kind::string).value);
}

std::filesystem::path Node::input_file(const std::string& key) const {
  std::filesystem::path path(string(key));
  if (path.is_relative() && !file().empty()) {
    path = std::filesystem::path(file()).parent_path() / path;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    const bool exists = std::filesystem::exists(path, ec);
    throw Error(exists ? "'" + path.string() + "' is not a regular file"
                       : "the file '" + path.string() + "' does not exist",
                where(key),
                "check the path; a relative path is taken from the folder of " +
                    (file().empty() ? std::string("the input file") : "'" + file() + "'"));
  }
  return path;
}

const std::vector<double>& Node::real_vector(const std::string& key) const {
  return std::get<std::vector<double>>(entry(key, Kind::real_vector).value);
}

const std::vector<std::string>& Node::string_list(const std::string& key) const {
  return std::get<std::vector<std::string>>(entry(key, Kind::string_list).value);
}

Node Node::section(const std::string& key) const { return Node(entry(key, Kind::section).section); }

std::vector<Node> Node::list(const std::string& key) const {
  std::vector<Node> out;
  for (const auto& item : entry(key, Kind::list).items) out.push_back(Node(item));
  return out;
}

bool Node::has(const std::string& key) const {
  const detail::MapData& map = *data_;
  if (!map.schema->declares(key)) {
    throw std::logic_error("config: key '" + key + "' is not declared in " +
                           section_label(map.path));
  }
  return map.entries.count(key) != 0;
}

bool Node::given(const std::string& key) const {
  if (!has(key)) return false;
  return data_->entries.at(key).given;
}

const std::string& Node::path() const { return data_->path; }

std::string Node::path(const std::string& key) const {
  return data_->path.empty() ? key : data_->path + "." + key;
}

const std::string& Node::file() const { return data_->file; }

int Node::line() const { return data_->line; }

const std::string& Node::alternative() const { return data_->alternative; }

const Schema& Node::schema() const { return *data_->schema; }

ErrorContext Node::where(const std::string& key) const {
  ErrorContext context{.file = data_->file, .line = data_->line, .field = path(key), .value = {}};
  if (!data_->schema->declares(key)) {
    throw std::logic_error("config: key '" + key + "' is not declared in " +
                           section_label(data_->path));
  }
  const auto it = data_->entries.find(key);
  if (it != data_->entries.end()) {
    context.line = it->second.line;
    context.value = it->second.text;
  }
  return context;
}

ErrorContext Node::where() const {
  return ErrorContext{.file = data_->file, .line = data_->line, .field = data_->path, .value = {}};
}

}  // namespace valvesim::config
