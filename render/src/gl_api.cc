#include "gl_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <type_traits>

#include "daasim/core/error.h"

namespace daasim::render::internal {

GlApi gl_api;

namespace {

std::string LibraryPath() {
  const char* env = std::getenv("DAASIM_OSMESA_LIBRARY");
  return env != nullptr && *env != '\0' ? env : DAASIM_OSMESA_LIBRARY_PATH;
}

// Fills gl_api; returns what went wrong, or "" when every entry point resolved.
std::string Load(const std::string& path) {
  // Never closed: Mesa keeps its screen, LLVM and their threads for the process.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    std::string text = why != nullptr ? why : "dlopen failed";
    // dlerror starts with the path, which the error names already.
    if (text.rfind(path + ": ", 0) == 0) text.erase(0, path.size() + 2);
    return text;
  }
  GlApi api;
  std::string first_missing;
  int missing = 0;
  ForEachGlFunction(api, [&](const char* name, auto& slot) {
    slot = reinterpret_cast<std::remove_reference_t<decltype(slot)>>(::dlsym(handle, name));
    if (slot == nullptr && missing++ == 0) first_missing = name;
  });
  if (missing > 0) {
    ::dlclose(handle);  // not Mesa, or not all of it: nothing of it is used
    return "it lacks " + first_missing +
           (missing > 1 ? " and " + std::to_string(missing - 1) + " more entry points" : "");
  }
  gl_api = api;
  return "";
}

}  // namespace

void LoadGlApi() {
  static std::once_flag once;
  static std::string path, error;
  std::call_once(once, [] {
    path = LibraryPath();
    error = Load(path);
  });
  if (!error.empty()) {
    throw Error(
        "cannot load OSMesa for rendering (install libosmesa6, or set "
        "DAASIM_OSMESA_LIBRARY to libOSMesa.so): " +
            error,
        "", path);
  }
}

}  // namespace daasim::render::internal
