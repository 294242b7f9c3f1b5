# The third-party headers most rassl files parse, compiled once per target.
# Eigen, JSON, fmt, GoogleTest and CLI11 took 5-10 s of each file's compile
# (half of a test file's), and CI builds the tree twice. Configure with
# -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON to check that every file includes
# what it uses.
function(rassl_precompile_headers target)
  target_precompile_headers(${target} PRIVATE
    <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <fmt/format.h>
    <algorithm> <filesystem> <string> <vector> ${ARGN})
endfunction()
