// tinygltf's implementation for gltf_fuzz, compiled with the fuzzer's instrumentation
// (fuzz/CMakeLists.txt says why). The same header the system library is built from.

#include <cstddef>

// The stb_image entry points tinygltf calls, as libstb.so.0 exports them (stb_image.h
// and stb_image_write.h are not installed).
extern "C" {
typedef unsigned char stbi_uc;
typedef unsigned short stbi_us;
typedef void stbi_write_func(void* context, void* data, int size);
stbi_uc* stbi_load_from_memory(const stbi_uc* buffer, int len, int* x, int* y,
                               int* channels_in_file, int desired_channels);
stbi_us* stbi_load_16_from_memory(const stbi_uc* buffer, int len, int* x, int* y,
                                  int* channels_in_file, int desired_channels);
int stbi_is_16_bit_from_memory(const stbi_uc* buffer, int len);
void stbi_image_free(void* retval_from_stbi_load);
int stbi_write_png_to_func(stbi_write_func* func, void* context, int w, int h, int comp,
                           const void* data, int stride_in_bytes);
int stbi_write_jpg_to_func(stbi_write_func* func, void* context, int x, int y, int comp,
                           const void* data, int quality);
int stbi_write_bmp_to_func(stbi_write_func* func, void* context, int w, int h, int comp,
                           const void* data);
}

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#include <tiny_gltf.h>
