#include "daasim/media/codecs.h"

#include <dlfcn.h>

#include <atomic>
#include <mutex>

#include "codecs_module.h"
#include "daasim/core/error.h"
#include "daasim/core/shared_library.h"

namespace daasim::media {
namespace {

// Set once by Module(); null until the module has loaded (or when it could not be).
std::once_flag load_once;
std::atomic<const internal::CodecsModule*> module{nullptr};
std::string load_error, module_path;

// Opened once; never closed (OpenCV's codecs keep threads and static state).
const internal::CodecsModule& Module() {
  std::call_once(load_once, [] {
    const SharedLibrary lib = OpenSharedLibrary("DAASIM_MEDIA_MODULE", DAASIM_MEDIA_MODULE_PATH);
    module_path = lib.path;
    if (lib.handle == nullptr) {
      load_error = lib.error;
      return;
    }
    using Entry = const internal::CodecsModule* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(lib.handle, "daasim_media_codecs_module"));
    if (entry == nullptr) {
      load_error = "no daasim_media_codecs_module symbol";
      return;
    }
    const internal::CodecsModule* m = entry();
    if (m == nullptr || m->version != internal::kCodecsModuleVersion) {
      load_error = "module version " + ToText(m == nullptr ? -1 : m->version) + ", expected " +
                   ToText(internal::kCodecsModuleVersion) + " (a module from another build?)";
      return;
    }
    module = m;
  });
  const internal::CodecsModule* m = module;
  if (m == nullptr) {
    throw Error(
        "cannot load daasim's image and video codecs (set DAASIM_MEDIA_MODULE to "
        "libdaasim_media_codecs.so of this build): " +
            load_error,
        "", module_path);
  }
  return *m;
}

}  // namespace

cv::Mat ReadImage(const std::string& path) { return Module().read_image(path); }

bool WriteImage(const std::string& path, const cv::Mat& image) {
  return Module().write_image(path, image);
}

bool EncodePng(const cv::Mat& image, std::vector<uint8_t>* png) {
  return Module().encode_png(image, png);
}

std::unique_ptr<VideoReader> OpenVideo(const std::string& path) {
  return Module().open_video(path);
}

std::unique_ptr<VideoWriter> CreateVideo(const std::string& path, const std::string& fourcc,
                                         double fps, int width, int height) {
  return Module().create_video(path, fourcc, fps, width, height);
}

bool CodecsLoaded() { return module != nullptr; }

}  // namespace daasim::media
