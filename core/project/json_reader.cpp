#include "core/project/json_reader.h"

#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace mm {

std::string json_error_text(const nlohmann::json::exception& e, const std::string& file) {
  std::string what = e.what();
  // "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error while parsing
  // object - unexpected end of input; expected string literal"
  if (const auto tag = what.find("] "); what.rfind("[json.exception.", 0) == 0 && tag != std::string::npos)
    what = what.substr(tag + 2);
  std::string where;
  if (const auto at = what.find(" at line "); at != std::string::npos) {
    const auto colon = what.find(':', at);
    where = what.substr(at + 1, colon == std::string::npos ? std::string::npos : colon - at - 1);
  }
  if (what.find("unexpected end of input") != std::string::npos)
    return cat(file, ": not valid JSON: the text ends too early", where.empty() ? "" : cat(" (", where, ")"),
               ": the file is empty, truncated or was not saved completely; restore it from a backup or its "
               ".autosave file");
  if (dynamic_cast<const nlohmann::json::parse_error*>(&e)) {
    std::string detail = what;
    if (const auto dash = what.rfind(" - "); dash != std::string::npos) detail = what.substr(dash + 3);
    return cat(file, ": not valid JSON", where.empty() ? "" : cat(" ", where), ": ", detail,
               "; fix the text there or restore the file from a backup");
  }
  if (dynamic_cast<const nlohmann::json::out_of_range*>(&e))
    return cat(file, ": a number is too large (", what, "); numbers must fit a double");
  return cat(file, ": not valid JSON (", what, ")");
}

namespace {
const char* type_name(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}
}  // namespace

void JsonReader::fail(const std::string& message) const {
  throw Error(cat(file_, ": ", path_.empty() ? std::string("top level") : path_, ": ", message));
}

void JsonReader::expect_object() const {
  if (!value_->is_object()) fail(cat("expected an object, found ", type_name(*value_)));
}

void JsonReader::expect_array() const {
  if (!value_->is_array()) fail(cat("expected an array, found ", type_name(*value_)));
}

void JsonReader::keys(std::initializer_list<const char*> allowed) const {
  expect_object();
  for (const auto& [key, v] : value_->items()) {
    bool known = false;
    for (const char* a : allowed) known |= key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += cat(list.empty() ? "" : ", ", a);
      fail(cat("unknown key `", key, "` (expected: ", list, ")"));
    }
  }
}

JsonReader JsonReader::at(const char* key) const {
  expect_object();
  auto it = value_->find(key);
  if (it == value_->end()) fail(cat("missing required key `", key, "`"));
  return JsonReader(*it, file_, path_.empty() ? std::string(key) : path_ + "." + key);
}

std::optional<JsonReader> JsonReader::optional(const char* key) const {
  expect_object();
  auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return std::nullopt;
  return JsonReader(*it, file_, path_.empty() ? std::string(key) : path_ + "." + key);
}

JsonReader JsonReader::index(size_t i) const {
  expect_array();
  if (i >= value_->size()) fail(cat("index ", i, " out of range"));
  return JsonReader((*value_)[i], file_, cat(path_, "[", i, "]"));
}

size_t JsonReader::size() const {
  expect_array();
  return value_->size();
}

std::string JsonReader::string() const {
  if (!value_->is_string()) fail(cat("expected a string, found ", type_name(*value_)));
  return value_->get<std::string>();
}

double JsonReader::number() const {
  if (!value_->is_number()) fail(cat("expected a number, found ", type_name(*value_)));
  const double d = value_->get<double>();
  if (!std::isfinite(d)) fail("expected a finite number");
  return d;
}

int JsonReader::integer() const {
  if (!value_->is_number_integer()) fail(cat("expected an integer, found ", type_name(*value_)));
  const auto v = value_->get<long long>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) fail("integer out of range");
  return static_cast<int>(v);
}

bool JsonReader::boolean() const {
  if (!value_->is_boolean()) fail(cat("expected true or false, found ", type_name(*value_)));
  return value_->get<bool>();
}

Eigen::Vector3d JsonReader::vector3() const {
  if (!value_->is_array() || value_->size() != 3) fail("expected an array of 3 numbers");
  return {index(0).number(), index(1).number(), index(2).number()};
}

Eigen::Quaterniond JsonReader::quaternion() const {
  expect_array();
  if (size() != 4) fail("expected a rotation quaternion [w, x, y, z]");
  return {index(0).number(), index(1).number(), index(2).number(), index(3).number()};
}

std::vector<std::string> JsonReader::string_list() const {
  expect_array();
  std::vector<std::string> out;
  for (size_t i = 0; i < value_->size(); ++i) out.push_back(index(i).string());
  return out;
}

std::vector<int> JsonReader::int_list() const {
  expect_array();
  std::vector<int> out;
  for (size_t i = 0; i < value_->size(); ++i) out.push_back(index(i).integer());
  return out;
}

}  // namespace mm
