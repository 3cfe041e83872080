#include "daasim/core/shared_library.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <stdlib.h>

namespace daasim {
namespace {

// The environment variable, when set and not empty, wins over the default; an empty one
// does not count.
TEST(SharedLibraryTest, TheEnvironmentNamesTheLibraryElseTheDefault) {
  ::unsetenv("DAASIM_TEST_LIBRARY");
  SharedLibrary lib = OpenSharedLibrary("DAASIM_TEST_LIBRARY", "libz.so.1");
  EXPECT_EQ(lib.path, "libz.so.1");
  ASSERT_NE(lib.handle, nullptr) << lib.error;
  EXPECT_NE(::dlsym(lib.handle, "inflate"), nullptr);
  EXPECT_TRUE(lib.error.empty());

  ::setenv("DAASIM_TEST_LIBRARY", "", 1);
  EXPECT_EQ(OpenSharedLibrary("DAASIM_TEST_LIBRARY", "libz.so.1").path, "libz.so.1");

  ::setenv("DAASIM_TEST_LIBRARY", "/nonexistent/libnothing.so", 1);
  lib = OpenSharedLibrary("DAASIM_TEST_LIBRARY", "libz.so.1");
  ::unsetenv("DAASIM_TEST_LIBRARY");
  EXPECT_EQ(lib.path, "/nonexistent/libnothing.so");
  EXPECT_EQ(lib.handle, nullptr);
}

// dlerror's text without the path it starts with: the caller's error names the path once.
TEST(SharedLibraryTest, AFailureSaysWhyWithoutRepeatingThePath) {
  const SharedLibrary lib = OpenSharedLibrary("DAASIM_TEST_UNSET_VARIABLE", "/nonexistent/x.so");
  EXPECT_EQ(lib.handle, nullptr);
  EXPECT_EQ(lib.error, "cannot open shared object file: No such file or directory");
}

}  // namespace
}  // namespace daasim
