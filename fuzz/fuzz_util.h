#pragma once
// Shared by the libFuzzer harnesses: what counts as a clean rejection and what is a finding.

#include <cxxabi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <typeinfo>

#include "daasim/core/error.h"

namespace daasim::fuzz {

// A finding: prints why and aborts, so libFuzzer saves the input as a crash.
[[noreturn]] inline void Finding(const std::string& why) {
  std::fprintf(stderr, "daasim fuzz finding: %s\n", why.c_str());
  std::fflush(stderr);
  std::abort();
}

inline std::string TypeName(const std::type_info& t) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> s(abi::__cxa_demangle(t.name(), nullptr, nullptr, &status),
                                           std::free);
  return status == 0 && s ? s.get() : t.name();
}

// Runs `load`. daasim::Error is bad input rejected cleanly (false); any other exception
// is a finding: the command line would print something other than its one-line error.
template <class F>
bool LoadsOrRejects(F&& load) {
  try {
    load();
    return true;
  } catch (const Error&) {
    return false;
  } catch (const std::exception& e) {
    Finding("uncaught " + TypeName(typeid(e)) + " instead of daasim::Error: " + e.what());
  } catch (...) {
    Finding("uncaught non-std exception");
  }
}

// Runs `step` on input that was accepted: any exception at all is a finding.
template <class F>
void MustSucceed(const char* what, F&& step) {
  try {
    step();
  } catch (const std::exception& e) {
    Finding(std::string(what) + ": " + TypeName(typeid(e)) + ": " + e.what());
  } catch (...) {
    Finding(std::string(what) + ": non-std exception");
  }
}

}  // namespace daasim::fuzz
