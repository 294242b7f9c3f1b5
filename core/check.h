// Invariant checks in the style of pbrt-v4's CHECK_*: on failure they print
// the expression, the values of both operands, and the place, then abort.
// They guard states that must be impossible (NaN weights, a NaN ray); bad
// input is refused earlier with rassl::Error. They stay on in release builds.
#pragma once

#include <sstream>
#include <string>

namespace rassl::internal {

[[noreturn]] void CheckFailed(const char* file, int line, const std::string& message);

template <typename A, typename B>
[[noreturn]] void CheckOpFailed(const char* file, int line, const char* expression, const A& a,
                                const B& b) {
  std::ostringstream out;
  out << "check failed: " << expression << " with values " << a << " and " << b;
  CheckFailed(file, line, out.str());
}

}  // namespace rassl::internal

#define RASSL_CHECK(condition)                                                         \
  do {                                                                                 \
    if (!(condition))                                                                  \
      ::rassl::internal::CheckFailed(__FILE__, __LINE__, "check failed: " #condition); \
  } while (false)

// RASSL_CHECK_MSG(cond, stream-expression): adds context, e.g. the values.
#define RASSL_CHECK_MSG(condition, message)                                       \
  do {                                                                            \
    if (!(condition)) {                                                           \
      std::ostringstream rassl_check_out_;                                        \
      rassl_check_out_ << "check failed: " #condition ": " << message;            \
      ::rassl::internal::CheckFailed(__FILE__, __LINE__, rassl_check_out_.str()); \
    }                                                                             \
  } while (false)

#define RASSL_CHECK_OP_(a, b, op)                                                                  \
  do {                                                                                             \
    const auto& rassl_a_ = (a);                                                                    \
    const auto& rassl_b_ = (b);                                                                    \
    if (!(rassl_a_ op rassl_b_))                                                                   \
      ::rassl::internal::CheckOpFailed(__FILE__, __LINE__, #a " " #op " " #b, rassl_a_, rassl_b_); \
  } while (false)

#define RASSL_CHECK_EQ(a, b) RASSL_CHECK_OP_(a, b, ==)
#define RASSL_CHECK_NE(a, b) RASSL_CHECK_OP_(a, b, !=)
#define RASSL_CHECK_LT(a, b) RASSL_CHECK_OP_(a, b, <)
#define RASSL_CHECK_LE(a, b) RASSL_CHECK_OP_(a, b, <=)
#define RASSL_CHECK_GT(a, b) RASSL_CHECK_OP_(a, b, >)
#define RASSL_CHECK_GE(a, b) RASSL_CHECK_OP_(a, b, >=)
