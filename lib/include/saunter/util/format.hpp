#pragma once
/// Numbers as text, the same way everywhere: in messages (10 significant digits) and in files
/// (the shortest text that reads back as the same double: 0.37149, not 0.37148999999999999).
#include <cstddef>
#include <string>

namespace saunter {

/// printf "%.<digits>g" of `v` (digits in [1, 17]).
std::string format_g(double v, int digits = 10);
/// The shortest decimal that reads back (strtod, Python's float, pandas) as exactly v
/// (std::to_chars without a precision: Ryu-like, several times faster than "%.17g"); "inf",
/// "-inf" and "nan" for the others.
std::string format_exact(double v);
/// The same into buf (32 bytes hold any double); returns the characters written, 0 if size is
/// too small. For writers that format millions of numbers without a string each.
std::size_t write_shortest(double v, char* buf, std::size_t size);

}  // namespace saunter
