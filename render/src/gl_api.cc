#include "gl_api.h"

#include <dlfcn.h>

#include <mutex>
#include <string>
#include <type_traits>

#include "daasim/core/error.h"
#include "daasim/core/shared_library.h"

namespace daasim::render::internal {

GlApi gl_api;

namespace {

// Fills gl_api from lib; returns what went wrong, or "" when every entry point resolved.
std::string Load(const SharedLibrary& lib) {
  // Never closed once loaded: Mesa keeps its screen, LLVM and their threads for the process.
  if (lib.handle == nullptr) return lib.error;
  GlApi api;
  std::string first_missing;
  int missing = 0;
  ForEachGlFunction(api, [&](const char* name, auto& slot) {
    slot = reinterpret_cast<std::remove_reference_t<decltype(slot)>>(::dlsym(lib.handle, name));
    if (slot == nullptr && missing++ == 0) first_missing = name;
  });
  if (missing > 0) {
    ::dlclose(lib.handle);  // not Mesa, or not all of it: nothing of it is used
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
    const SharedLibrary lib =
        OpenSharedLibrary("DAASIM_OSMESA_LIBRARY", DAASIM_OSMESA_LIBRARY_PATH);
    path = lib.path;
    error = Load(lib);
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
