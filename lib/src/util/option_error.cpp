#include "saunter/util/option_error.hpp"

namespace saunter {

std::string name_fields(const std::string& text, const std::function<std::string(const std::string&)>& name_of) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t open = text.find('{', i);
    const std::size_t close = open == std::string::npos ? std::string::npos : text.find('}', open);
    if (close == std::string::npos) {
      out += text.substr(i);
      break;
    }
    out += text.substr(i, open - i);
    out += name_of(text.substr(open + 1, close - open - 1));
    i = close + 1;
  }
  return out;
}

namespace {

// The library's own wording: "slope_min = 0.3: must be ...".
std::string library_message(const std::string& field, const std::string& value, const std::string& reason) {
  const auto same = [](const std::string& f) { return f; };
  return field + (value.empty() ? "" : " = " + value) + ": " + name_fields(reason, same);
}

}  // namespace

OptionError::OptionError(std::string field, std::string value, std::string reason)
    : std::invalid_argument(library_message(field, value, reason)),
      field_(std::move(field)),
      value_(std::move(value)),
      reason_(std::move(reason)) {}

std::string OptionError::message(const std::function<std::string(const std::string&)>& name_of) const {
  return name_of(field_) + (value_.empty() ? "" : " " + value_) + ": " + name_fields(reason_, name_of);
}

}  // namespace saunter
