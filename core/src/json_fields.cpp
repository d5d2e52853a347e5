#include "phasebench/core/json_fields.h"

#include <cmath>
#include <sstream>

#include "phasebench/core/atomic_file.h"

namespace phasebench {
using nlohmann::json;

void config_fail(const std::string& field, const std::string& what) { throw ConfigError(field + ": " + what); }

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

JsonFields::JsonFields(const json& obj, std::string path, Naming naming) : obj_(obj), path_(std::move(path)), naming_(naming) {
  if (!obj_.is_object()) config_fail(path_.empty() ? "(root)" : path_, "must be a JSON object");
}

std::string JsonFields::field_path(const std::string& key) const {
  if (naming_ == Naming::CliFlags) {
    std::string flag = "--" + key;
    for (char& c : flag)
      if (c == '_') c = '-';
    return path_.empty() ? flag : path_ + " " + flag;
  }
  return path_.empty() ? key : path_ + "." + key;
}

std::uint64_t JsonFields::unsigned_integer(const std::string& key, std::optional<std::uint64_t> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (v->is_number_unsigned()) return v->get<std::uint64_t>();
  if (v->is_number_integer() && v->get<std::int64_t>() >= 0) return std::uint64_t(v->get<std::int64_t>());  // built in C++
  if (v->is_number_integer()) config_fail(field_path(key), v->dump() + " is negative (expected 0 ... 18446744073709551615)");
  if (v->is_number_float())
    config_fail(field_path(key), v->dump() + " is not a whole number in 0 ... 18446744073709551615 (write it without a fraction or exponent)");
  config_fail(field_path(key), "must be a whole number, got " + v->dump());
}

std::vector<double> JsonFields::grid(const std::string& key, double lo, double hi, std::optional<std::vector<double>> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  std::vector<double> out;
  if (v->is_string()) {
    out = parse_number_grid(v->get<std::string>(), field_path(key));
  } else if (v->is_array()) {
    out = numbers(key, lo, hi);
  } else {
    config_fail(field_path(key), "must be an array of numbers or a string like \"0,4,8\" or \"-4:10:1\", got " + v->dump());
  }
  if (out.empty()) config_fail(field_path(key), "must hold at least one value");
  for (double x : out)
    if (x < lo || x > hi)
      config_fail(field_path(key), format_number(x) + " is out of range [" + format_number(lo) + " ... " + format_number(hi) + "]");
  return out;
}

std::vector<double> parse_number_grid(const std::string& s, const std::string& field) {
  std::vector<double> v;
  auto bad = [&](const std::string& why) {
    return ConfigError(field + ": expected A:B:STEP or a comma list like 0,4,8, got \"" + s + "\"" + (why.empty() ? "" : " (" + why + ")"));
  };
  auto number = [&](const std::string& tok) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      throw bad("");
    }
    while (used < tok.size() && std::isspace(static_cast<unsigned char>(tok[used]))) ++used;
    if (used != tok.size()) throw bad("");
    if (!std::isfinite(x)) throw bad("not a finite number");
    return x;
  };
  if (s.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(s);
    std::string tok;
    while (std::getline(ss, tok, ':')) parts.push_back(tok);
    if (parts.size() != 3) throw bad("");
    const double a = number(parts[0]), b = number(parts[1]), step = number(parts[2]);
    if (step <= 0) throw bad("STEP must be > 0");
    if (b < a) throw bad("B must be >= A");
    if ((b - a) / step > 1e6) throw bad("more than a million values");
    for (int k = 0; a + k * step <= b + 1e-9; ++k) v.push_back(std::round((a + k * step) * 1e9) / 1e9);
  } else {
    std::stringstream ss(s);
    std::string tok;
    while (std::getline(ss, tok, ',')) v.push_back(number(tok));
  }
  if (v.empty()) throw bad("");
  return v;
}

bool JsonFields::has(const std::string& key) const { return obj_.contains(key); }

const json* JsonFields::raw(const std::string& key) {
  used_.insert(key);
  auto it = obj_.find(key);
  return it == obj_.end() ? nullptr : &*it;
}

double JsonFields::number(const std::string& key, double lo, double hi, std::optional<double> def, bool open_min) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (!v->is_number()) config_fail(field_path(key), "must be a number, got " + v->dump());
  double x = v->get<double>();
  if (!std::isfinite(x) || x > hi || (open_min ? x <= lo : x < lo))
    config_fail(field_path(key), format_number(x) + " is out of range " + (open_min ? "(" : "[") + format_number(lo) +
                                     " ... " + format_number(hi) + "]");
  return x;
}

int JsonFields::integer(const std::string& key, int lo, int hi, std::optional<int> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (!v->is_number_integer()) config_fail(field_path(key), "must be an integer, got " + v->dump());
  long long x = v->get<long long>();
  if (x < lo || x > hi)
    config_fail(field_path(key), std::to_string(x) + " is out of range [" + std::to_string(lo) + " ... " +
                                     std::to_string(hi) + "]");
  return static_cast<int>(x);
}

bool JsonFields::boolean(const std::string& key, std::optional<bool> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (!v->is_boolean()) config_fail(field_path(key), "must be true or false, got " + v->dump());
  return v->get<bool>();
}

std::string JsonFields::string(const std::string& key, const std::vector<std::string>& allowed,
                               std::optional<std::string> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (!v->is_string()) config_fail(field_path(key), "must be a string, got " + v->dump());
  std::string s = v->get<std::string>();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (auto& a : allowed) {
      ok |= a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) config_fail(field_path(key), "\"" + s + "\" is not one of " + list);
  }
  return s;
}

std::vector<double> JsonFields::numbers(const std::string& key, double lo, double hi,
                                        std::optional<std::vector<double>> def) {
  const json* v = raw(key);
  if (!v) {
    if (def) return *def;
    config_fail(field_path(key), "is required");
  }
  if (!v->is_array()) config_fail(field_path(key), "must be an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    const json& e = (*v)[i];
    std::string f = field_path(key) + "[" + std::to_string(i) + "]";
    if (!e.is_number()) config_fail(f, "must be a number, got " + e.dump());
    double x = e.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      config_fail(f, format_number(x) + " is out of range [" + format_number(lo) + " ... " + format_number(hi) + "]");
    out.push_back(x);
  }
  return out;
}

std::optional<JsonFields> JsonFields::object(const std::string& key, bool required) {
  const json* v = raw(key);
  if (!v) {
    if (required) config_fail(field_path(key), "is required");
    return std::nullopt;
  }
  return JsonFields(*v, field_path(key));
}

void JsonFields::finish() const {
  for (auto it = obj_.begin(); it != obj_.end(); ++it)
    if (!used_.count(it.key())) config_fail(field_path(it.key()), "unknown field (check its spelling and units suffix)");
}

json parse_json(const std::string& text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw ConfigError(source + ": the file is empty (expected a JSON object)");
  if (text.find('\0') != std::string::npos || (static_cast<unsigned char>(text[0]) >= 0x80 && text.rfind("\xEF\xBB\xBF", 0) != 0))
    throw ConfigError(source + ": not a JSON text file (it holds binary data; an image given where a JSON file belongs?)");
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();  // "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    if (const auto p = what.find("] "); what.rfind("[json.exception", 0) == 0 && p != std::string::npos) what = what.substr(p + 2);
    if (const auto p = what.find("; last read:"); p != std::string::npos) what.resize(p);  // may echo raw bytes
    throw ConfigError(source + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + what);
  }
}

json load_json_file(const std::string& path) { return parse_json(read_text_file(path), path); }

}  // namespace phasebench
