// Numbers in error messages as Python prints them: the shortest text that reads back to the same double.
#pragma once

#include <charconv>
#include <string>

#include "types.hpp"

namespace redik {

inline std::string format_number(double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    std::string text(buffer, result.ptr);
    // Python writes a whole float with its point: 0.0, not 0.
    if (text.find_first_of(".en") == std::string::npos) text += ".0";
    return text;
}

inline std::string format_vector(const ConstVectorRef& values) {
    std::string out = "[";
    for (Index i = 0; i < values.size(); ++i) out += (i ? ", " : "") + format_number(values[i]);
    return out + "]";
}

}  // namespace redik
