#pragma once
// The message of the InputError a call throws, or "(no InputError)" when it throws none, so a failed
// comparison shows both.
#include <functional>
#include <string>

#include "pneushield/core/error.hpp"

namespace pneushield::testing {

inline std::string InputErrorMessage(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no InputError)";
}

}  // namespace pneushield::testing
