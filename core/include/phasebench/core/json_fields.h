#pragma once
// Strict reading of JSON configs: every field is looked up by name, checked against its range, and
// any field nobody asked for is an error. Messages name the full path of the field, e.g.
//   lens.f_number: 0 is out of range (0.5 ... 64)
#include <nlohmann/json.hpp>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "phasebench/core/error.h"

namespace phasebench {

struct ConfigError : UsageError {
  using UsageError::UsageError;
};

class JsonFields {
 public:
  // How fields are named in messages: "path.key" (JSON files), or "--key" with '_' written '-'
  // (command-line options gathered into an object; `path` is then the command, e.g. "restore").
  enum class Naming { Dotted, CliFlags };
  // `path` is the dotted prefix used in messages ("" for the root).
  JsonFields(const nlohmann::json& obj, std::string path, Naming naming = Naming::Dotted);

  bool has(const std::string& key) const;
  // Numbers with an inclusive range; `open_min` makes the lower bound exclusive.
  double number(const std::string& key, double lo, double hi, std::optional<double> def = std::nullopt,
                bool open_min = false);
  int integer(const std::string& key, int lo, int hi, std::optional<int> def = std::nullopt);
  // A whole number in [0, 2^64 - 1] exactly (seeds): fractions, negatives and larger values are errors.
  std::uint64_t unsigned_integer(const std::string& key, std::optional<std::uint64_t> def = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> def = std::nullopt);
  std::string string(const std::string& key, const std::vector<std::string>& allowed = {},
                     std::optional<std::string> def = std::nullopt);
  std::vector<double> numbers(const std::string& key, double lo, double hi,
                              std::optional<std::vector<double>> def = std::nullopt);
  // A list of values: an array of numbers, or a string "A:B:STEP" (A, A+STEP, ..., B) or "a,b,c"
  // (parse_number_grid); non-empty, every value in [lo, hi].
  std::vector<double> grid(const std::string& key, double lo, double hi, std::optional<std::vector<double>> def = std::nullopt);
  // A nested object (throws if missing and not optional).
  std::optional<JsonFields> object(const std::string& key, bool required = false);
  const nlohmann::json* raw(const std::string& key);  // marks used; nullptr if absent

  std::string field_path(const std::string& key) const;
  // Throws ConfigError naming the first field nobody read.
  void finish() const;
  // The fields read so far (asked for, present or not).
  const std::set<std::string>& used() const { return used_; }
  const nlohmann::json& source() const { return obj_; }

 private:
  const nlohmann::json& obj_;
  std::string path_;
  Naming naming_ = Naming::Dotted;
  std::set<std::string> used_;
};

// "A:B:STEP" (A, A+STEP, ... up to B, values rounded to 1e-9) or "a,b,c"; `field` names the option
// in messages. Non-finite values, an empty list, STEP <= 0 or B < A are errors.
std::vector<double> parse_number_grid(const std::string& text, const std::string& field);

[[noreturn]] void config_fail(const std::string& field, const std::string& what);
std::string format_number(double v);

// Parses JSON text; syntax errors become ConfigError with the source name and position.
nlohmann::json parse_json(const std::string& text, const std::string& source);
nlohmann::json load_json_file(const std::string& path);

}  // namespace phasebench
