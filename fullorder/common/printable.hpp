#pragma once
// Messages that quote what a user gave (a value, a path, a line of a file) must stay one
// readable line whatever the bytes: a binary file or a mistyped argument must not put raw
// control bytes or broken characters on the terminal, and a huge value must not flood it.
#include <cstddef>
#include <string>
#include <string_view>

namespace aqueous {

/// One printable line of at most max_chars (then "..."): line breaks and tabs become one
/// space; other control bytes, DEL and bytes that are not part of a well-formed UTF-8
/// character become \xNN; well-formed UTF-8 (µ, °, é) is kept.
std::string printable_line(std::string_view text, std::size_t max_chars = 240);

}  // namespace aqueous
