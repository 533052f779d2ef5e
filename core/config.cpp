#include "core/config.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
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

std::string excerpt(const std::string& text, size_t max) {
  return text.size() > max ? text.substr(0, max - 3) + "..." : text;
}

std::string input_file_refusal(const std::string& file, uintmax_t max_bytes) {
  const std::string expected =
      fmt::format("; expected a regular file of at most {} MiB", max_bytes >> 20);
  std::error_code error;
  const auto status = std::filesystem::status(file, error);
  if (error || !std::filesystem::exists(status)) return "";
  if (std::filesystem::is_directory(status)) return "a directory" + expected;
  if (!std::filesystem::is_regular_file(status)) {
    return "not a regular file (a device, a FIFO or a socket)" + expected;
  }
  const uintmax_t bytes = std::filesystem::file_size(file, error);
  if (!error && bytes > max_bytes) {
    return fmt::format("{:.1f} MiB{}", static_cast<double>(bytes) / (1 << 20), expected);
  }
  return "";
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    // The distance is at least the difference in length: a long name skips the quadratic count.
    const size_t length_difference =
        name.size() > c.size() ? name.size() - c.size() : c.size() - name.size();
    if (length_difference >= best_distance) continue;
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
    if (end == std::string::npos) {
      throw InputError(where + ": unterminated ${ in \"" + excerpt(text) + "\"");
    }
    out += text.substr(i, start - i);
    const std::string name = text.substr(start + 2, end - start - 2);
    const char* value = std::getenv(name.c_str());
    if (value == nullptr || *value == '\0') {
      throw InputError(
          fmt::format("{}: \"{}\" uses ${{{}}}, which is not set; set the environment "
                      "variable {} (e.g. export {}=/path/to/dir)",
                      where, excerpt(text), excerpt(name), excerpt(name), excerpt(name)));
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

std::string ConfigReader::show(const Json& value) const { return excerpt(value.dump(), 60); }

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

std::vector<ConfigReader> ConfigReader::children(const std::string& key, size_t min_size) {
  read_.insert(key);
  Json* list = const_cast<Json*>(find(key));
  const std::string expected = fmt::format("a list of at least {} JSON objects", min_size);
  if (list == nullptr) fail(key, "missing; expected " + expected);
  if (!list->is_array() || list->size() < min_size) fail(key, "expected " + expected);
  std::vector<ConfigReader> out;
  for (size_t i = 0; i < list->size(); ++i) {
    if (!(*list)[i].is_object())
      fail(key, fmt::format("item {} is not an object; expected {}", i, expected));
    out.emplace_back(&(*list)[i], fmt::format("{}.{}", key_path(key), i), origin_);
  }
  return out;
}

Json& ConfigReader::raw(const std::string& key) {
  read_.insert(key);
  return (*object_)[key];
}

void ConfigReader::done() const {
  std::vector<std::string> known;
  for (const auto& key : read_) known.push_back(excerpt(key));
  for (const auto& item : object_->items()) {
    if (read_.count(item.key())) continue;
    const std::string near = nearest_name(item.key(), {read_.begin(), read_.end()});
    throw InputError(fmt::format(
        "{}: {}: unknown key{}; accepted keys here: {}", origin_->source_of(key_path(item.key())),
        excerpt(key_path(item.key())),
        near.empty() ? "" : "; did you mean \"" + excerpt(key_path(near)) + "\"?", join(known)));
  }
}

ConfigReader ConfigDocument::reader(const std::string& key) {
  if (!root.contains(key) || root[key].is_null()) root[key] = Json::object();
  return ConfigReader(&root[key], key, origin);
}

ConfigReader ConfigDocument::top() { return ConfigReader(&root, "", origin); }

namespace {

// Refuses, as nlohmann parses, JSON nested deeper than kMaxJsonDepth and a key repeated in one
// object (which nlohmann would resolve silently to its last value), naming the JSON path.
class JsonInputCheck {
 public:
  explicit JsonInputCheck(const std::string& where) : where_(where) {}

  bool operator()(int /*depth*/, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    if (event == Event::object_start || event == Event::array_start) {
      if (frames_.size() >= kMaxJsonDepth) {
        fail(fmt::format("JSON nested more than {} levels deep", kMaxJsonDepth));
      }
      frames_.push_back({event == Event::object_start});
    } else if (event == Event::key) {
      Frame& object = frames_.back();
      object.label = parsed.get<std::string>();
      if (!object.keys.insert(object.label).second) fail("duplicate key");
    } else {
      if (event == Event::object_end || event == Event::array_end) frames_.pop_back();
      if (!frames_.empty() && !frames_.back().is_object) {
        frames_.back().label = std::to_string(++frames_.back().elements);
      }
    }
    return true;
  }

 private:
  struct Frame {
    bool is_object;
    std::string label = "0";  // the current key, or the current index of a list
    size_t elements = 0;
    std::set<std::string> keys = {};
  };

  [[noreturn]] void fail(const std::string& message) const {
    std::string path;
    for (const Frame& frame : frames_) path += (path.empty() ? "" : ".") + frame.label;
    throw InputError(
        fmt::format("{}: {}{}", where_, path.empty() ? "" : excerpt(path) + ": ", message));
  }

  const std::string& where_;
  std::vector<Frame> frames_;
};

// Parses `text` under JsonInputCheck: an InputError prefixed by `where` for what it refuses, a
// Json::exception for invalid JSON.
Json parse_checked(const std::string& where, const std::string& text) {
  JsonInputCheck check(where);
  return Json::parse(text, [&check](int depth, Json::parse_event_t event, Json& parsed) {
    return check(depth, event, parsed);
  });
}

// Parses `text`, read from `file`; nlohmann reports a syntax error's byte offset, which the
// message turns into line and column.
Json parse_json_text(const std::string& file, const std::string& text) {
  try {
    return parse_checked(file, text);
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

// The text of a JSON file of at most `max_bytes`; `cannot_open` says why when it cannot be opened.
std::string json_file_text(const std::string& file, uintmax_t max_bytes,
                           const std::string& cannot_open) {
  const std::string refusal = input_file_refusal(file, max_bytes);
  if (!refusal.empty()) throw InputError(file + ": " + refusal);
  std::ifstream in(file);
  if (!in) throw InputError(file + ": " + cannot_open);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

ConfigDocument load_config_file(const std::string& file, int depth) {
  ConfigDocument doc;
  doc.root =
      parse_json_text(file, json_file_text(file, kMaxConfigBytes, "cannot open config file"));
  if (!doc.root.is_object()) throw InputError(file + ": expected a JSON object at the top level");
  const size_t last_slash = file.find_last_of('/');
  const std::string file_directory =
      last_slash == std::string::npos ? "." : file.substr(0, last_slash);
  if (doc.root.contains("extends")) {
    const Json& base_name = doc.root["extends"];
    if (!base_name.is_string() || base_name.get<std::string>().empty()) {
      throw InputError(fmt::format("{}: extends = {}: expected the path of a base config", file,
                                   excerpt(base_name.dump())));
    }
    if (depth >= 8)
      throw InputError(fmt::format("{}: extends: more than 8 levels (a cycle?)", file));
    std::string base_file = expand_environment(base_name.get<std::string>(), file + ": extends");
    if (base_file.front() != '/') base_file = file_directory + "/" + base_file;
    const std::string refusal = input_file_refusal(base_file, kMaxConfigBytes);
    if (!refusal.empty()) {
      throw InputError(fmt::format("{}: extends = {}: {}: {}", file, excerpt(base_name.dump()),
                                   excerpt(base_file), refusal));
    }
    if (!std::ifstream(base_file)) {
      throw InputError(fmt::format("{}: extends = {}: cannot open {}", file,
                                   excerpt(base_name.dump()), excerpt(base_file)));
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
  return parse_json_text(file, json_file_text(file, kMaxJsonFileBytes, "cannot open"));
}

ConfigDocument load_config(const std::string& file) { return load_config_file(file, 0); }

void set_at_path(Json& root, const std::string& path, Json value, const std::string& where) {
  Json* node = &root;
  std::stringstream segments(path);
  std::string segment, walked;
  std::vector<std::string> parts;
  while (std::getline(segments, segment, '.')) parts.push_back(segment);
  if (parts.empty() || path.back() == '.') {
    throw InputError(fmt::format("{}: empty path segment in '{}'", where, excerpt(path)));
  }
  if (parts.size() > kMaxJsonDepth) {
    throw InputError(fmt::format("{}: '{}' is {} levels deep; expected at most {}", where,
                                 excerpt(path), parts.size(), kMaxJsonDepth));
  }
  for (const std::string& part : parts) {
    walked += (walked.empty() ? "" : ".") + part;
    if (part.empty()) {
      throw InputError(fmt::format("{}: empty path segment in '{}'", where, excerpt(path)));
    }
    if (node->is_array()) {
      char* end = nullptr;
      const long index = std::strtol(part.c_str(), &end, 10);
      if (*end != '\0' || index < 0 || static_cast<size_t>(index) >= node->size()) {
        throw InputError(fmt::format("{}: {} is a list of {} items; expected an index", where,
                                     excerpt(walked), node->size()));
      }
      node = &(*node)[static_cast<size_t>(index)];
    } else {
      if (node->is_null()) *node = Json::object();
      if (!node->is_object()) {
        throw InputError(fmt::format("{}: {} is not an object", where, excerpt(walked)));
      }
      node = &(*node)[part];
    }
  }
  *node = std::move(value);
}

Json parse_value(const std::string& text, const std::string& where) {
  try {
    return parse_checked(where, text);
  } catch (const Json::exception&) {
    return text;  // bare words are strings: --set agent.type=sac (and 1e999 is no number)
  }
}

void apply_override(Json& root, const std::string& assignment, const std::string& flag) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(fmt::format("{} {}: expected path.to.key=VALUE (VALUE as JSON)", flag,
                                 excerpt(assignment)));
  }
  const std::string where = flag + " " + excerpt(assignment);
  set_at_path(root, assignment.substr(0, eq), parse_value(assignment.substr(eq + 1), where), where);
}

void apply_overrides(ConfigDocument& doc, const std::vector<std::string>& assignments,
                     const std::string& flag) {
  auto origin = std::make_shared<ConfigOrigin>(*doc.origin);
  for (const auto& assignment : assignments) {
    apply_override(doc.root, assignment, flag);
    origin->overrides.emplace_back(assignment.substr(0, assignment.find('=')),
                                   flag + " " + excerpt(assignment));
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
