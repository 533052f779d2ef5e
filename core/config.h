#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace guidedrl {

using Json = nlohmann::json;

// JSON deeper than this is refused: nothing the program reads nests more than a few levels, and
// nlohmann's recursive copy, dump and merge would overflow the stack on a deep hostile document.
constexpr size_t kMaxJsonDepth = 64;
// The largest config the program reads, and the largest JSON file it wrote itself (a run's
// trainer.json keeps some 150 bytes per episode: 1e6 episodes fit).
constexpr uintmax_t kMaxConfigBytes = uintmax_t{16} << 20;
constexpr uintmax_t kMaxJsonFileBytes = uintmax_t{256} << 20;

// At most `max` characters of `text` (ending in "..." when cut), for quoting user text in a
// one-line message.
std::string excerpt(const std::string& text, size_t max = 80);

// Why `file` is refused as an input of at most `max_bytes`, or "" when it is not: a directory, a
// device or a FIFO (a read of which may never end) or a file larger than the cap. A missing file
// is left to the caller's open, which names it in its own words.
std::string input_file_refusal(const std::string& file, uintmax_t max_bytes);

// Where a config came from: its file (for messages and relative paths).
struct ConfigOrigin {
  std::string file;       // as given by the user; used in messages
  std::string directory;  // paths inside the config are relative to it
  // Command-line overrides applied to the document: (dotted path, the flag as typed).
  std::vector<std::pair<std::string, std::string>> overrides = {};

  // What a message about the value at `path` names: the override that set it (or one of its
  // parents), else the file.
  std::string source_of(const std::string& path) const;
};

// Accepted interval for a number; bounds are inclusive unless marked open.
struct Range {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;

  static Range positive() { return {0.0, std::nullopt, true, false}; }
  static Range non_negative() { return {0.0, std::nullopt, false, false}; }
  static Range at_least(double v) { return {v, std::nullopt, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  // [0, 2^53]: any integer a double holds exactly, for seeds (the program echoes the seeds it
  // draws) and 64-bit counts; a key without an upper bound is read into int.
  static Range exact_non_negative() { return {0.0, 9007199254740992.0, false, false}; }

  bool contains(double v) const;
  std::string describe() const;  // the bounds, e.g. "> 0", "in [0, 1]"; "" when unbounded
};

// Typed, path-aware access to one JSON object of a config. Defaults that are used are written
// back into the object, so the resolved config echoes every value a run used. Call done() after
// reading a block: keys that were never read are rejected, with the nearest valid key suggested.
// Every error is an InputError naming the file, the JSON path, the value and what is accepted.
class ConfigReader {
 public:
  ConfigReader(Json* object, std::string path, std::shared_ptr<const ConfigOrigin> origin);

  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const;
  const ConfigOrigin& origin() const { return *origin_; }
  bool has(const std::string& key) const;

  double number(const std::string& key, std::optional<double> fallback = std::nullopt,
                Range range = {});
  long long integer(const std::string& key, std::optional<long long> fallback = std::nullopt,
                    Range range = {});
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt,
                     const std::vector<std::string>& allowed = {});
  // A list of numbers; `size` (when given) is the required length.
  std::vector<double> numbers(const std::string& key,
                              std::optional<std::vector<double>> fallback = std::nullopt,
                              std::optional<size_t> size = std::nullopt, Range range = {});
  // A list of strings.
  std::vector<std::string> strings(const std::string& key,
                                   std::optional<std::vector<std::string>> fallback = std::nullopt);
  // A matrix as a list of rows.
  std::vector<std::vector<double>> matrix(const std::string& key);
  // A file path: ${VAR} expanded, relative paths resolved against the config's directory.
  // Values starting with "builtin:" are returned unchanged.
  std::string path_value(const std::string& key,
                         std::optional<std::string> fallback = std::nullopt);

  // A nested object (created empty when absent and `create` is set).
  ConfigReader child(const std::string& key, bool create = true);
  // The objects of a list (e.g. a shear chain's storeys), each a reader at "key.i"; `min_size`
  // is the shortest list accepted.
  std::vector<ConfigReader> children(const std::string& key, size_t min_size = 1);
  // Names `key` by `path` in messages: a block copied in from elsewhere in the config (an eval
  // record's ground motion into the env block) is reported where it was set.
  void locate(const std::string& key, std::string path) { located_[key] = std::move(path); }
  // The raw JSON of a key, marked as read (for blocks handed to another reader).
  Json& raw(const std::string& key);
  // Marks a key as read without interpreting it.
  void accept(const std::string& key) { read_.insert(key); }

  // Rejects every key that was not read.
  void done() const;

  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const Json* find(const std::string& key) const;
  std::string show(const Json& value) const;

  Json* object_;
  std::string path_;
  std::shared_ptr<const ConfigOrigin> origin_;
  std::set<std::string> read_;
  std::map<std::string, std::string> located_;
};

// Expands ${VAR} references; an unset variable is an InputError naming `where` and the variable.
std::string expand_environment(const std::string& text, const std::string& where);

// Closest candidate by edit distance, or "" when none is reasonably close.
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);
// What a message about `value`, not one of `allowed`, says: "did you mean \"<nearest>\"? " when
// one is close, then "expected one of a, b, c".
std::string expected_one_of(const std::string& value, const std::vector<std::string>& allowed);

// Loaded top-level config: the JSON document with overrides applied, and its origin.
struct ConfigDocument {
  Json root;
  std::shared_ptr<const ConfigOrigin> origin;

  ConfigReader reader(const std::string& key);  // reader over root[key] (created if absent)
  ConfigReader top();                           // reader over the whole document
};

// Reads a JSON file (InputError with line/column on a syntax error). A top-level "guidedrl" block
// (written by runs and sweeps) is removed; its "config_directory" replaces the file's directory
// as the base of relative paths. A top-level "extends": "base.json" (relative to this file) loads
// that config first and merges this one over it (JSON merge patch: objects merge key by key,
// lists and values replace, null deletes).
ConfigDocument load_config(const std::string& file);

// Reads a JSON file: InputError "FILE: cannot open", or "FILE:LINE:COLUMN: invalid JSON", or
// "FILE: PATH: duplicate key", or a refusal of a file that is not regular, is larger than
// kMaxJsonFileBytes or nests deeper than kMaxJsonDepth.
Json read_json_file(const std::string& file);

// Sets the value at a dotted path ("agent.hidden.0"), creating objects on the way. `where`
// prefixes error messages (e.g. the flag and its argument).
void set_at_path(Json& root, const std::string& path, Json value, const std::string& where);

// A command-line value: JSON when it parses as JSON, else the text as a string. JSON nested deeper
// than kMaxJsonDepth or with a duplicate key is an InputError prefixed by `where`.
Json parse_value(const std::string& text, const std::string& where = "command-line value");

// Applies one "--set path.to.key=JSON" override (the value parses as JSON, or is taken as a
// string when it does not). `flag` names the flag in messages.
void apply_override(Json& root, const std::string& assignment, const std::string& flag = "--set");
// Applies overrides in order and records them in the document's origin, so that a bad value
// they set is reported against the flag rather than the file.
void apply_overrides(ConfigDocument& doc, const std::vector<std::string>& assignments,
                     const std::string& flag = "--set");

}  // namespace guidedrl
