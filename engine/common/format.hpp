// Numbers in messages: the shortest faithful text at a given precision ("0.3", "1e-06").
#pragma once

#include <cstdio>
#include <sstream>
#include <string>

namespace hopperflow {

inline std::string format_number(double v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// Fixed-point number for tables: `digits` decimals.
inline std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace hopperflow
