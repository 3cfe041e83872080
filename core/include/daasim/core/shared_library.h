#pragma once
// A shared library opened at run time rather than linked, so that a process that never
// needs it does not pay the dynamic loader for it at start: OpenCV's codecs (media/) and
// libOSMesa (render/). Opened with RTLD_NOW | RTLD_LOCAL and never closed by this code.

#include <string>

namespace daasim {

struct SharedLibrary {
  void* handle = nullptr;  // dlopen's handle; null when the library could not be opened
  std::string path;        // what was opened: $env_var when set and not empty, else the default
  std::string error;       // why not, when handle is null (dlerror less its leading path)
};

SharedLibrary OpenSharedLibrary(const char* env_var, const std::string& default_path);

}  // namespace daasim
