// Reading JSON input with errors that name the JSON path of the problem ("source.decomposition[2]
// .normal: expected an array of 3 numbers"). Used by the project loader and the CLI inputs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mm {

// A JSON library exception in plain words, without the library's "[json.exception...]" tag: where
// the text stops making sense, and for a file that ends too early, that it is truncated (issue 21).
// `file` names the input, e.g. "T-U.mmproj".
std::string json_error_text(const nlohmann::json::exception& e, const std::string& file);

class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string file, std::string path = {})
      : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }

  // Throws mm::Error "<file>: <path>: <message>".
  [[noreturn]] void fail(const std::string& message) const;

  void expect_object() const;
  void expect_array() const;
  // Refuses keys other than `allowed` (catches typos such as "constraint" for "constraints").
  void keys(std::initializer_list<const char*> allowed) const;
  // A required member of an object.
  JsonReader at(const char* key) const;
  std::optional<JsonReader> optional(const char* key) const;
  // Element of an array.
  JsonReader index(size_t i) const;
  size_t size() const;  // of an array

  std::string string() const;
  double number() const;  // finite
  int integer() const;
  bool boolean() const;
  Eigen::Vector3d vector3() const;
  // An array [w, x, y, z] as written (not normalised), else "expected a rotation quaternion [w, x, y, z]".
  Eigen::Quaterniond quaternion() const;
  std::vector<std::string> string_list() const;
  std::vector<int> int_list() const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

}  // namespace mm
