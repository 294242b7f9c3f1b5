# Warnings and sanitizers as INTERFACE targets, linked by every rassl target,
# instead of global flags (so third-party headers are not held to them).
add_library(rassl_warnings INTERFACE)
add_library(rassl::warnings ALIAS rassl_warnings)
target_compile_options(rassl_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion-null
  -Wno-sign-compare)

add_library(rassl_sanitizers INTERFACE)
add_library(rassl::sanitizers ALIAS rassl_sanitizers)
if(RASSL_SANITIZE)
  target_compile_options(rassl_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rassl_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
target_link_libraries(rassl_warnings INTERFACE rassl_sanitizers)
