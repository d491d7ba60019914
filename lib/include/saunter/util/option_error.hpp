#pragma once
/// Bad user input about one option, as data: the option's field name, the value given, and why it
/// is refused. Front ends map fields to their own names (the CLI to its flags, Python to keyword
/// arguments) without parsing messages. A reason may refer to other options as "{field}"; they are
/// named the same way.
#include <functional>
#include <stdexcept>
#include <string>

namespace saunter {

class OptionError : public std::invalid_argument {
 public:
  /// `field`: the option (an options struct's member name, e.g. "slope_min"); `value`: what was
  /// given, as text ("" when not one value); `reason`: what is allowed ("must be in [1, 64]").
  OptionError(std::string field, std::string value, std::string reason);

  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& reason() const { return reason_; }

  /// "<name of field> <value>: <reason>" with every option named by `name_of`.
  std::string message(const std::function<std::string(const std::string&)>& name_of) const;

 private:
  std::string field_, value_, reason_;
};

/// Replaces each "{field}" of `text` by name_of(field) (how every front end names options in
/// messages and help texts).
std::string name_fields(const std::string& text, const std::function<std::string(const std::string&)>& name_of);

/// Throws OptionError(field, value, reason) unless `ok`.
inline void require_option(bool ok, const std::string& field, const std::string& value, const std::string& reason) {
  if (!ok) throw OptionError(field, value, reason);
}

}  // namespace saunter
