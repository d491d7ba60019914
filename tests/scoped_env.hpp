#pragma once
// An environment variable set (or unset) for one scope.
#include <cstdlib>
#include <optional>
#include <string>

namespace saunter::test {

/// Sets an environment variable (nullopt: unsets it) for one scope, and restores it after (the
/// tests run one per process under ctest, but not when saunter_tests is run by hand).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::optional<std::string>& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value->c_str(), 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace saunter::test
