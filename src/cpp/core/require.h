// Invariant checks that stay on in release builds: a backstop behind the Python validation,
// never an assert (bad input must raise, not crash).
#pragma once
#include <sstream>
#include <stdexcept>

#define GEODESIA_REQUIRE(cond, msg)                                    \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::ostringstream geodesia_require_stream_;                     \
      geodesia_require_stream_ << msg;                                 \
      throw std::invalid_argument(geodesia_require_stream_.str());     \
    }                                                                  \
  } while (0)
