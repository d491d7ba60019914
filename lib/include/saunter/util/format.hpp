#pragma once
/// Numbers as text, the same way everywhere: in messages (10 significant digits) and in files
/// (17, so that a double read back is the double written).
#include <string>

namespace saunter {

/// printf "%.<digits>g" of `v` (digits in [1, 17]).
std::string format_g(double v, int digits = 10);
/// "%.17g": round-trips exactly.
inline std::string format_exact(double v) { return format_g(v, 17); }

}  // namespace saunter
