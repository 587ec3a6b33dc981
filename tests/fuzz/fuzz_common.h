// What the fuzz targets accept of a loader: success, or sag::InputError with a message that names the place
// (FILE:LINE or the --set argument). Anything else aborts, so that libFuzzer (or the corpus replay) reports it:
// another exception type, an empty message or one that names no place ("an unclear rejection"), a crash, UB,
// a hang (libFuzzer's -timeout).
#pragma once

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace sag::fuzz {

[[noreturn]] inline void report(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

// `message` holds "PLACE:<digits>".
inline bool namesLine(const std::string& message, const std::string& place) {
  const std::string p = place + ":";
  for (size_t at = message.find(p); at != std::string::npos; at = message.find(p, at + 1)) {
    const size_t d = at + p.size();
    if (d < message.size() && std::isdigit(static_cast<unsigned char>(message[d]))) return true;
  }
  return false;
}

// An InputError message is clear if it is not empty and names one of `places` with a line, or a --set argument.
inline void checkRejection(const std::string& message, const std::vector<std::string>& places, bool sets = false) {
  if (message.empty()) report("unclear rejection", "an InputError with an empty message");
  if (sets && message.find("--set ") != std::string::npos) return;
  for (const auto& p : places) {
    if (namesLine(message, p)) return;
  }
  report("unclear rejection (names no FILE:LINE" + std::string(sets ? " and no --set" : "") + ")", message);
}

// Runs `f`; any exception but sag::InputError aborts with its message.
template <class F, class OnInputError>
void guarded(F&& f, OnInputError&& on_input_error) {
  try {
    f();
  } catch (const InputError& e) {
    on_input_error(std::string(e.what()));
  } catch (const std::exception& e) {
    report("unexpected exception (not sag::InputError)", e.what());
  } catch (...) {
    report("unexpected exception", "not a std::exception");
  }
}

}  // namespace sag::fuzz
