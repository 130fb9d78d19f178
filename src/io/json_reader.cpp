#include "io/json_reader.hpp"

#include <climits>
#include <cmath>

namespace dockmpc::internal {
namespace {

using nlohmann::json;

// Where the parser is: one frame per open object (its last key) or array (its next index).
class ParsePosition {
 public:
  bool observe(int /*depth*/, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: frames_.push_back({false, "", 0}); break;
      case json::parse_event_t::array_start: frames_.push_back({true, "", 0}); break;
      case json::parse_event_t::key:
        if (!frames_.empty() && parsed.is_string()) frames_.back().key = parsed.get<std::string>();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        next_element();
        break;
      case json::parse_event_t::value: next_element(); break;
    }
    return true;
  }
  std::string path() const {
    std::string text;
    for (const Frame& frame : frames_) {
      if (frame.array) text += "[" + std::to_string(frame.index) + "]";
      else if (!frame.key.empty()) text += (text.empty() ? "" : ".") + frame.key;
    }
    return text.empty() ? "(top level)" : text;
  }

 private:
  struct Frame {
    bool array;
    std::string key;
    int index;
  };
  void next_element() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::vector<Frame> frames_;
};

// nlohmann's message without its "[json.exception.NAME.ID] " prefix.
std::string reason(const json::exception& e) {
  const std::string text = e.what();
  const std::size_t end = text.find("] ");
  return end == std::string::npos ? text : text.substr(end + 2);
}

}  // namespace

json parse_json(const std::string& text, const std::string& source) {
  ParsePosition position;
  try {
    return json::parse(text, [&](int depth, json::parse_event_t event, json& parsed) {
      return position.observe(depth, event, parsed);
    });
  } catch (const json::out_of_range& e) {
    throw std::invalid_argument(source + ": " + position.path() + ": " + reason(e));
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": not valid JSON (in " + position.path() + "): " + reason(e));
  }
}

std::string excerpt(const json& value) {
  std::string text = value.dump();
  constexpr std::size_t kLongest = 120;
  if (text.size() > kLongest) text = text.substr(0, kLongest) + "...";
  return text;
}

ObjectReader::ObjectReader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
  if (!object_.is_object())
    throw_field_error(path_.empty() ? "(top level)" : path_, "must be an object, got " + excerpt(object_));
}

const json& ObjectReader::at(const std::string& key) {
  used_.insert(key);
  if (!object_.contains(key)) throw_field_error(field(key), "is missing");
  return object_.at(key);
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : object_.items())
    if (!used_.count(key)) throw_field_error(field(key), "is not a known field");
}

double ObjectReader::number(const std::string& key, double fallback) {
  used_.insert(key);
  return has(key) ? number(key) : fallback;
}

double ObjectReader::number(const std::string& key) {
  const json& value = at(key);
  if (!value.is_number()) throw_field_error(field(key), "must be a number, got " + excerpt(value));
  const double result = value.get<double>();
  if (!std::isfinite(result)) throw_field_error(field(key), "must be finite, got " + excerpt(value));
  return result;
}

int ObjectReader::integer(const std::string& key, int fallback) {
  used_.insert(key);
  if (!has(key)) return fallback;
  const json& value = at(key);
  if (!value.is_number_integer()) throw_field_error(field(key), "must be an integer, got " + excerpt(value));
  // Unsigned values above INT_MAX and signed ones outside int would wrap in get<int>().
  const bool fits = value.is_number_unsigned() ? value.get<unsigned long long>() <= static_cast<unsigned long long>(INT_MAX)
                                               : value.get<long long>() >= INT_MIN && value.get<long long>() <= INT_MAX;
  if (!fits) throw_field_error(field(key), "must be an integer within +-2147483647, got " + excerpt(value));
  return value.get<int>();
}

bool ObjectReader::boolean(const std::string& key, bool fallback) {
  used_.insert(key);
  if (!has(key)) return fallback;
  const json& value = at(key);
  if (!value.is_boolean()) throw_field_error(field(key), "must be true or false, got " + excerpt(value));
  return value.get<bool>();
}

std::string ObjectReader::text(const std::string& key, const std::string& fallback) {
  used_.insert(key);
  if (!has(key)) return fallback;
  const json& value = at(key);
  if (!value.is_string()) throw_field_error(field(key), "must be a string, got " + excerpt(value));
  return value.get<std::string>();
}

Eigen::VectorXd ObjectReader::vector(const std::string& key, int expected_size) {
  return to_vector(at(key), field(key), expected_size);
}

Eigen::VectorXd ObjectReader::to_vector(const json& value, const std::string& where, int expected_size) {
  if (!value.is_array()) throw_field_error(where, "must be an array of numbers, got " + excerpt(value));
  if (expected_size >= 0 && static_cast<int>(value.size()) != expected_size)
    throw_field_error(where, "must have " + std::to_string(expected_size) + " numbers, got " + excerpt(value));
  Eigen::VectorXd result(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>()))
      throw_field_error(where + "[" + std::to_string(i) + "]", "must be a finite number, got " + excerpt(value[i]));
    result(i) = value[i].get<double>();
  }
  return result;
}

std::vector<Eigen::Vector2d> ObjectReader::points(const std::string& key) {
  const json& value = at(key);
  if (!value.is_array()) throw_field_error(field(key), "must be an array of [x, y] points, got " + excerpt(value));
  std::vector<Eigen::Vector2d> result;
  result.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i)
    result.push_back(to_vector(value[i], field(key) + "[" + std::to_string(i) + "]", 2));
  return result;
}

}  // namespace dockmpc::internal
