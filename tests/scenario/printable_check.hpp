#pragma once
// The scenario tests' check of a message: one line without control bytes, in well-formed
// UTF-8. A loose check on purpose (lead byte and continuation bytes only), written apart from
// common/printable.hpp, the strict one it checks.
#include <cstddef>
#include <string>

namespace aqueous::test {

inline bool printable_one_line(const std::string& m) {
  for (std::size_t i = 0; i < m.size();) {
    const unsigned char c = static_cast<unsigned char>(m[i]);
    const std::size_t n = c < 0x80 ? 1 : c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7f)) || i + n > m.size()) return false;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(m[i + k]) & 0xc0) != 0x80) return false;
    i += n;
  }
  return true;
}

}  // namespace aqueous::test
