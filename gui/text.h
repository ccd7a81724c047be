// Small text helpers of the UI.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace mm::gui {

// "1 component", "2 components", "0 components"; `plural` defaults to `singular` + "s"
// ("1 vertex", "3 vertices" need it: count(n, "vertex", "vertices")).
inline std::string count(long long n, std::string_view singular, std::string_view plural = {}) {
  std::string out = std::to_string(n);
  out += ' ';
  if (n == 1) {
    out += singular;
  } else if (plural.empty()) {
    out += singular;
    out += 's';
  } else {
    out += plural;
  }
  return out;
}

// `value` with `decimals` digits after the point ("12.3").
inline std::string format_fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace mm::gui
