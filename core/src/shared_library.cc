#include "daasim/core/shared_library.h"

#include <dlfcn.h>

#include <cstdlib>

namespace daasim {

SharedLibrary OpenSharedLibrary(const char* env_var, const std::string& default_path) {
  SharedLibrary lib;
  const char* env = std::getenv(env_var);
  lib.path = env != nullptr && *env != '\0' ? env : default_path;
  lib.handle = ::dlopen(lib.path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib.handle == nullptr) {
    const char* why = ::dlerror();
    lib.error = why != nullptr ? why : "dlopen failed";
    // dlerror starts with the path, which the caller's error names already.
    if (lib.error.rfind(lib.path + ": ", 0) == 0) lib.error.erase(0, lib.path.size() + 2);
  }
  return lib;
}

}  // namespace daasim
