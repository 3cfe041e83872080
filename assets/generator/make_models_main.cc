// daasim_make_models OUT_DIR: writes the project's aircraft models (.glb) into OUT_DIR.
#include <cstdio>
#include <exception>

#include "aircraft_models.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    for (const auto& p : daasim::assets::WriteAllModels(argv[1])) std::printf("%s\n", p.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daasim_make_models: %s\n", e.what());
    return 1;
  }
  return 0;
}
