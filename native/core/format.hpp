// Numbers in error messages as Python prints them: the shortest text that reads back to the same double.
#pragma once

#include <charconv>
#include <string>

#include "types.hpp"

namespace redik {

inline std::string format_number(double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    return std::string(buffer, result.ptr);
}

inline std::string format_vector(const ConstVectorRef& values) {
    std::string out = "[";
    for (Index i = 0; i < values.size(); ++i) out += (i ? ", " : "") + format_number(values[i]);
    return out + "]";
}

}  // namespace redik
