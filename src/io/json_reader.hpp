// Reading JSON input files (scenarios, campaign specs) so that every rejection names the
// field and the value.
//
// parse_json() turns text into a document; its errors (syntax, a number out of range) name the
// source and the field being read. ObjectReader reads one object: typed getters that throw
// std::invalid_argument("field: message, got VALUE"), and finish(), which rejects any key that
// was not read, so that a misspelt field is an error instead of being ignored silently.
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dockmpc/model/field_error.hpp"

namespace dockmpc::internal {

// Parses `text`; throws std::invalid_argument "SOURCE: not valid JSON ..." or
// "SOURCE: FIELD: number out of range ..." (FIELD the dotted path of the value being read).
nlohmann::json parse_json(const std::string& text, const std::string& source);

class ObjectReader {
 public:
  // `path` is the object's dotted field name ("" for the document itself).
  ObjectReader(const nlohmann::json& object, std::string path);

  bool has(const std::string& key) const { return object_.contains(key) && !object_.at(key).is_null(); }
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const nlohmann::json& at(const std::string& key);
  void mark_used(const std::string& key) { used_.insert(key); }
  // Throws for the first key that no getter read.
  void finish() const;

  double number(const std::string& key);
  double number(const std::string& key, double fallback);
  int integer(const std::string& key, int fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback);
  Eigen::VectorXd vector(const std::string& key, int expected_size = -1);
  std::vector<Eigen::Vector2d> points(const std::string& key);
  // Replaces `target` by the array at `key` when the key is present.
  template <class Target>
  void optional_vector(const std::string& key, int expected_size, Target& target) {
    used_.insert(key);
    if (has(key)) target = vector(key, expected_size);
  }
  // One of the named values `choices`, e.g. {{"cold", WarmStart::kCold}, ...}; `fallback` when absent.
  template <class Value>
  Value choice(const std::string& key, const char* fallback,
               std::initializer_list<std::pair<const char*, Value>> choices) {
    const std::string name = text(key, fallback);
    std::string allowed;
    int index = 0;
    for (const auto& [candidate, value] : choices) {
      if (name == candidate) return value;
      allowed += std::string(index == 0 ? "" : index + 1 == static_cast<int>(choices.size()) ? " or " : ", ") +
                 "\"" + candidate + "\"";
      ++index;
    }
    throw_field_error(field(key), "must be " + allowed + ", got \"" + name + "\"");
  }

  static Eigen::VectorXd to_vector(const nlohmann::json& value, const std::string& where, int expected_size);

 private:
  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> used_;
};

// A JSON value shortened for a message (long arrays and objects are cut).
std::string excerpt(const nlohmann::json& value);

}  // namespace dockmpc::internal
