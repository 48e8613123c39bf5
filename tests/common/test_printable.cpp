// printable_line: one readable line from any bytes (common/printable.hpp).
#include "aqueous/common/printable.hpp"

#include <gtest/gtest.h>

#include <string>

using aqueous::printable_line;

TEST(PrintableLine, KeepsTextAndWellFormedUtf8) {
  EXPECT_EQ(printable_line("--location 30: expected an angle in [-180, 180] deg"),
            "--location 30: expected an angle in [-180, 180] deg");
  EXPECT_EQ(printable_line("25 \u00b5m, 6\u00b0, caf\u00e9, \u4e2d, \U0001F441"), "25 \u00b5m, 6\u00b0, caf\u00e9, \u4e2d, \U0001F441");
}

TEST(PrintableLine, LineBreaksBecomeOneSpaceAndControlBytesAreEscaped) {
  EXPECT_EQ(printable_line("a\nb\r\n\tc"), "a b c");
  EXPECT_EQ(printable_line(std::string("a\x01\x1b[31mb\x7f", 9)), "a\\x01\\x1b[31mb\\x7f");
  EXPECT_EQ(printable_line(std::string("nul\0byte", 8)), "nul\\x00byte");
}

TEST(PrintableLine, MalformedUtf8IsEscapedByteByByte) {
  EXPECT_EQ(printable_line("\xff\xfe"), "\\xff\\xfe");          // not UTF-8 at all
  EXPECT_EQ(printable_line("\xc3\x28"), "\\xc3(");              // a lead byte without its continuation
  EXPECT_EQ(printable_line("\x80z"), "\\x80z");                 // a stray continuation byte
  EXPECT_EQ(printable_line("\xc0\xaf"), "\\xc0\\xaf");          // overlong '/'
  EXPECT_EQ(printable_line("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate
  EXPECT_EQ(printable_line("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // beyond U+10FFFF
  EXPECT_EQ(printable_line("ab\xe2\x82"), "ab\\xe2\\x82");      // truncated at the end
}

TEST(PrintableLine, LongTextIsCut) {
  const std::string cut = printable_line(std::string(5000, 'x'), 80);
  EXPECT_EQ(cut, std::string(80, 'x') + "...");
  EXPECT_EQ(printable_line("short", 80), "short");
}
