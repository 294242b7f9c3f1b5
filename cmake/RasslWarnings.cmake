# Warnings and sanitizers as INTERFACE targets, linked by every rassl target,
# instead of global flags (so third-party headers are not held to them).
add_library(rassl_warnings INTERFACE)
add_library(rassl::warnings ALIAS rassl_warnings)
target_compile_options(rassl_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion-null
  -Wno-sign-compare)

add_library(rassl_sanitizers INTERFACE)
add_library(rassl::sanitizers ALIAS rassl_sanitizers)
# -O1, as AddressSanitizer's documentation advises: at the Debug default (no
# optimisation) Eigen's expression templates and the particle filter's
# kernels ran the sanitizer suite at 818 s, most of CI's 40-minute budget.
if(RASSL_SANITIZE)
  target_compile_options(rassl_sanitizers INTERFACE
    -O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rassl_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
# With RASSL_FUZZ (clang), every rassl target, not only the harnesses, is
# built with libFuzzer's coverage instrumentation and ASan + UBSan, so the
# fuzzer sees the branches inside core/, formats and sim/; only the
# harnesses link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(RASSL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RASSL_FUZZ needs clang (the fuzz preset sets it)")
  endif()
  target_compile_options(rassl_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(rassl_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
target_link_libraries(rassl_warnings INTERFACE rassl_sanitizers)
