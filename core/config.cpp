#include "core/config.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace guidedrl {

namespace {

std::string format_number(double v) { return fmt::format("{}", v); }

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& items) {
  return fmt::format("{}", fmt::join(items, ", "));
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min && (min_open ? v <= *min : v < *min)) return false;
  if (max && (max_open ? v >= *max : v > *max)) return false;
  return true;
}

std::string Range::describe() const {
  if (min && max) {
    return fmt::format("in {}{}, {}{}", min_open ? "(" : "[", format_number(*min),
                       format_number(*max), max_open ? ")" : "]");
  }
  if (min) return fmt::format("{} {}", min_open ? ">" : ">=", format_number(*min));
  if (max) return fmt::format("{} {}", max_open ? "<" : "<=", format_number(*max));
  return "";
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    const size_t d = edit_distance(name, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  return best;
}

std::string expected_one_of(const std::string& value, const std::vector<std::string>& allowed) {
  const std::string near = nearest_name(value, allowed);
  return (near.empty() ? "" : "did you mean \"" + near + "\"? ") + "expected one of " +
         join(allowed);
}

std::string expand_environment(const std::string& text, const std::string& where) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const size_t start = text.find("${", i);
    if (start == std::string::npos) {
      out += text.substr(i);
      break;
    }
    const size_t end = text.find('}', start);
    if (end == std::string::npos) throw InputError(where + ": unterminated ${ in \"" + text + "\"");
    out += text.substr(i, start - i);
    const std::string name = text.substr(start + 2, end - start - 2);
    const char* value = std::getenv(name.c_str());
    if (value == nullptr || *value == '\0') {
      throw InputError(
          fmt::format("{}: \"{}\" uses ${{{}}}, which is not set; set the environment "
                      "variable {} (e.g. export {}=/path/to/dir)",
                      where, text, name, name, name));
    }
    out += value;
    i = end + 1;
  }
  return out;
}

ConfigReader::ConfigReader(Json* object, std::string path,
                           std::shared_ptr<const ConfigOrigin> origin)
    : object_(object), path_(std::move(path)), origin_(std::move(origin)) {
  if (!object_->is_object()) {
    throw InputError(fmt::format("{}: {} = {}: expected a JSON object", origin_->source_of(path_),
                                 path_.empty() ? "(top level)" : path_, show(*object_)));
  }
}

std::string ConfigReader::key_path(const std::string& key) const {
  const auto located = located_.find(key);
  if (located != located_.end()) return located->second;
  return path_.empty() ? key : path_ + "." + key;
}

bool ConfigReader::has(const std::string& key) const { return find(key) != nullptr; }

const Json* ConfigReader::find(const std::string& key) const {
  auto it = object_->find(key);
  return it == object_->end() || it->is_null() ? nullptr : &*it;
}

std::string ConfigReader::show(const Json& value) const {
  std::string text = value.dump();
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

void ConfigReader::fail(const std::string& key, const std::string& message) const {
  const Json* value = find(key);
  throw InputError(fmt::format("{}: {}{}: {}", origin_->source_of(key_path(key)), key_path(key),
                               value ? " = " + show(*value) : "", message));
}

double ConfigReader::number(const std::string& key, std::optional<double> fallback, Range range) {
  read_.insert(key);
  const Json* value = find(key);
  const std::string expected =
      range.min || range.max ? "a number " + range.describe() : "a finite number";
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected " + expected);
    (*object_)[key] = *fallback;
    return *fallback;
  }
  if (!value->is_number()) fail(key, "expected " + expected);
  const double v = value->get<double>();
  if (!range.contains(v)) fail(key, "expected " + expected);
  return v;
}

long long ConfigReader::integer(const std::string& key, std::optional<long long> fallback,
                                Range range) {
  read_.insert(key);
  const Json* value = find(key);
  const std::string expected =
      "an integer" + (range.min || range.max ? " (" + range.describe() + ")" : "");
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected " + expected);
    (*object_)[key] = *fallback;
    return *fallback;
  }
  const bool integral =
      value->is_number_integer() ||
      (value->is_number_float() && std::floor(value->get<double>()) == value->get<double>());
  if (!integral) fail(key, "expected " + expected);
  const double v = value->get<double>();
  if (!range.contains(v)) fail(key, "expected " + expected);
  // A key without an upper bound of its own is read into int: beyond that it would wrap around.
  constexpr double kLargest = std::numeric_limits<int>::max();
  if (!range.max && std::abs(v) > kLargest) {
    fail(key, fmt::format("expected {}, at most {}", expected, kLargest));
  }
  return static_cast<long long>(v);
}

bool ConfigReader::boolean(const std::string& key, std::optional<bool> fallback) {
  read_.insert(key);
  const Json* value = find(key);
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected true or false");
    (*object_)[key] = *fallback;
    return *fallback;
  }
  if (!value->is_boolean()) fail(key, "expected true or false");
  return value->get<bool>();
}

std::string ConfigReader::string(const std::string& key, std::optional<std::string> fallback,
                                 const std::vector<std::string>& allowed) {
  read_.insert(key);
  const Json* value = find(key);
  const std::string expected = allowed.empty() ? "a string" : "one of " + join(allowed);
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected " + expected);
    (*object_)[key] = *fallback;
    return *fallback;
  }
  if (!value->is_string()) fail(key, "expected " + expected);
  const std::string v = value->get<std::string>();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    fail(key, expected_one_of(v, allowed));
  }
  return v;
}

std::vector<double> ConfigReader::numbers(const std::string& key,
                                          std::optional<std::vector<double>> fallback,
                                          std::optional<size_t> size, Range range) {
  read_.insert(key);
  const Json* value = find(key);
  const std::string expected =
      (size ? fmt::format("a list of {} numbers", *size) : std::string("a list of numbers")) +
      (range.min || range.max ? ", each " + range.describe() : "");
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected " + expected);
    (*object_)[key] = *fallback;
    return *fallback;
  }
  if (!value->is_array()) fail(key, "expected " + expected);
  std::vector<double> out;
  for (const auto& item : *value) {
    if (!item.is_number() || !range.contains(item.get<double>())) fail(key, "expected " + expected);
    out.push_back(item.get<double>());
  }
  if (size && out.size() != *size) fail(key, "expected " + expected);
  return out;
}

std::vector<std::string> ConfigReader::strings(const std::string& key,
                                               std::optional<std::vector<std::string>> fallback) {
  read_.insert(key);
  const Json* value = find(key);
  if (value == nullptr) {
    if (!fallback) fail(key, "missing; expected a list of strings");
    (*object_)[key] = *fallback;
    return *fallback;
  }
  if (!value->is_array()) fail(key, "expected a list of strings");
  std::vector<std::string> out;
  for (const auto& item : *value) {
    if (!item.is_string()) fail(key, "expected a list of strings");
    out.push_back(item.get<std::string>());
  }
  return out;
}

std::vector<std::vector<double>> ConfigReader::matrix(const std::string& key) {
  read_.insert(key);
  const Json* value = find(key);
  const std::string expected = "a matrix as a list of rows of numbers, e.g. [[1, 0], [0, 1]]";
  if (value == nullptr) fail(key, "missing; expected " + expected);
  if (!value->is_array() || value->empty()) fail(key, "expected " + expected);
  std::vector<std::vector<double>> rows;
  for (const auto& row : *value) {
    if (!row.is_array() || row.empty()) fail(key, "expected " + expected);
    std::vector<double> r;
    for (const auto& item : row) {
      if (!item.is_number() || !std::isfinite(item.get<double>()))
        fail(key, "expected " + expected);
      r.push_back(item.get<double>());
    }
    if (!rows.empty() && r.size() != rows.front().size()) {
      fail(key, "rows have different lengths; expected " + expected);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string ConfigReader::path_value(const std::string& key, std::optional<std::string> fallback) {
  const std::string raw_value = string(key, fallback);
  if (raw_value.rfind("builtin:", 0) == 0) return raw_value;
  std::string expanded =
      expand_environment(raw_value, origin_->source_of(key_path(key)) + ": " + key_path(key));
  if (!expanded.empty() && expanded.front() != '/' && !origin_->directory.empty()) {
    expanded = origin_->directory + "/" + expanded;
  }
  return expanded;
}

ConfigReader ConfigReader::child(const std::string& key, bool create) {
  read_.insert(key);
  auto it = object_->find(key);
  if (it == object_->end() || it->is_null()) {
    if (!create) fail(key, "missing; expected a JSON object");
    (*object_)[key] = Json::object();
    it = object_->find(key);
  }
  if (!it->is_object()) fail(key, "expected a JSON object");
  return ConfigReader(&*it, key_path(key), origin_);
}

Json& ConfigReader::raw(const std::string& key) {
  read_.insert(key);
  return (*object_)[key];
}

void ConfigReader::done() const {
  std::vector<std::string> known(read_.begin(), read_.end());
  for (const auto& item : object_->items()) {
    if (read_.count(item.key())) continue;
    const std::string near = nearest_name(item.key(), known);
    throw InputError(fmt::format("{}: {}: unknown key{}; accepted keys here: {}",
                                 origin_->source_of(key_path(item.key())), key_path(item.key()),
                                 near.empty() ? "" : "; did you mean \"" + key_path(near) + "\"?",
                                 join(known)));
  }
}

ConfigReader ConfigDocument::reader(const std::string& key) {
  if (!root.contains(key) || root[key].is_null()) root[key] = Json::object();
  return ConfigReader(&root[key], key, origin);
}

ConfigReader ConfigDocument::top() { return ConfigReader(&root, "", origin); }

namespace {

// Parses `text`, read from `file`; nlohmann reports a syntax error's byte offset, which the
// message turns into line and column.
Json parse_json_text(const std::string& file, const std::string& text) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const size_t offset = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const size_t line = 1 + std::count(text.begin(), text.begin() + offset, '\n');
    const size_t line_start = text.rfind('\n', offset == 0 ? 0 : offset - 1);
    const size_t column = offset - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
    throw InputError(fmt::format("{}:{}:{}: invalid JSON", file, line, column));
  } catch (const Json::exception& e) {  // e.g. "number overflow parsing '1e999'"
    const std::string what = e.what();
    throw InputError(fmt::format("{}: invalid JSON: {}", file, what.substr(what.find(']') + 2)));
  }
}

std::string file_text(const std::ifstream& in) {
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

ConfigDocument load_config_file(const std::string& file, int depth) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open config file");
  ConfigDocument doc;
  doc.root = parse_json_text(file, file_text(in));
  if (!doc.root.is_object()) throw InputError(file + ": expected a JSON object at the top level");
  const size_t last_slash = file.find_last_of('/');
  const std::string file_directory =
      last_slash == std::string::npos ? "." : file.substr(0, last_slash);
  if (doc.root.contains("extends")) {
    const Json& base_name = doc.root["extends"];
    if (!base_name.is_string() || base_name.get<std::string>().empty()) {
      throw InputError(fmt::format("{}: extends = {}: expected the path of a base config", file,
                                   base_name.dump()));
    }
    if (depth >= 8)
      throw InputError(fmt::format("{}: extends: more than 8 levels (a cycle?)", file));
    std::string base_file = expand_environment(base_name.get<std::string>(), file + ": extends");
    if (base_file.front() != '/') base_file = file_directory + "/" + base_file;
    if (!std::ifstream(base_file)) {
      throw InputError(
          fmt::format("{}: extends = {}: cannot open {}", file, base_name.dump(), base_file));
    }
    Json merged = load_config_file(base_file, depth + 1).root;
    doc.root.erase("extends");
    merged.merge_patch(doc.root);  // objects merge key by key; lists and values replace
    doc.root = std::move(merged);
  }
  auto origin = std::make_shared<ConfigOrigin>();
  origin->file = file;
  origin->directory = file_directory;
  // A written config (a run's or a sweep point's) carries the directory its relative paths were
  // written against; the rest of that block describes the writer and is not input.
  if (doc.root.contains("guidedrl")) {
    const Json meta = doc.root["guidedrl"];
    if (meta.is_object() && meta.contains("config_directory") &&
        meta["config_directory"].is_string()) {
      origin->directory = meta["config_directory"].get<std::string>();
    }
    doc.root.erase("guidedrl");
  }
  doc.origin = origin;
  return doc;
}

}  // namespace

Json read_json_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open");
  return parse_json_text(file, file_text(in));
}

ConfigDocument load_config(const std::string& file) { return load_config_file(file, 0); }

void set_at_path(Json& root, const std::string& path, Json value, const std::string& where) {
  Json* node = &root;
  std::stringstream segments(path);
  std::string segment, walked;
  std::vector<std::string> parts;
  while (std::getline(segments, segment, '.')) parts.push_back(segment);
  if (parts.empty() || path.back() == '.') {
    throw InputError(fmt::format("{}: empty path segment in '{}'", where, path));
  }
  for (const std::string& part : parts) {
    walked += (walked.empty() ? "" : ".") + part;
    if (part.empty()) throw InputError(fmt::format("{}: empty path segment in '{}'", where, path));
    if (node->is_array()) {
      char* end = nullptr;
      const long index = std::strtol(part.c_str(), &end, 10);
      if (*end != '\0' || index < 0 || static_cast<size_t>(index) >= node->size()) {
        throw InputError(fmt::format("{}: {} is a list of {} items; expected an index", where,
                                     walked, node->size()));
      }
      node = &(*node)[static_cast<size_t>(index)];
    } else {
      if (node->is_null()) *node = Json::object();
      if (!node->is_object()) {
        throw InputError(fmt::format("{}: {} is not an object", where, walked));
      }
      node = &(*node)[part];
    }
  }
  *node = std::move(value);
}

Json parse_value(const std::string& text) {
  try {
    return Json::parse(text);
  } catch (const Json::exception&) {
    return text;  // bare words are strings: --set agent.type=sac (and 1e999 is no number)
  }
}

void apply_override(Json& root, const std::string& assignment, const std::string& flag) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(
        fmt::format("{} {}: expected path.to.key=VALUE (VALUE as JSON)", flag, assignment));
  }
  set_at_path(root, assignment.substr(0, eq), parse_value(assignment.substr(eq + 1)),
              flag + " " + assignment);
}

void apply_overrides(ConfigDocument& doc, const std::vector<std::string>& assignments,
                     const std::string& flag) {
  auto origin = std::make_shared<ConfigOrigin>(*doc.origin);
  for (const auto& assignment : assignments) {
    apply_override(doc.root, assignment, flag);
    origin->overrides.emplace_back(assignment.substr(0, assignment.find('=')),
                                   flag + " " + assignment);
  }
  doc.origin = origin;
}

std::string ConfigOrigin::source_of(const std::string& path) const {
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
    const std::string& set = it->first;
    // The override set this value, or something inside it (a typo'd section: --set trian.x=1).
    if (path == set || path.rfind(set + ".", 0) == 0 || set.rfind(path + ".", 0) == 0) {
      return it->second;
    }
  }
  return file;
}

}  // namespace guidedrl
