// The message of the InputError a callable throws ("" if it throws none), for tests of bad input.
#pragma once

#include <string>

#include "common/config.h"

namespace sag::test {

template <class F>
std::string inputErrorOf(F&& f) {
  try {
    f();
  } catch (const sag::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace sag::test
