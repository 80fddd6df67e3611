// HOST:PORT and PORT arguments of the preview options (--display, --preview), checked where they enter so that
// a mistake is an error naming the option, not a failed connection later.
#pragma once

#include <string>

namespace rl {

struct HostPort {
    std::string host;          // a name, an IPv4 address, or an IPv6 address (given in brackets, kept without them)
    int port = 0;              // 1..65535
    std::string text() const;  // HOST:PORT again, IPv6 in brackets
};

// "HOST:PORT" (IPv6: "[::1]:PORT"); std::invalid_argument naming `option` otherwise.
HostPort parseHostPort(const std::string& text, const std::string& option);

// A decimal port in [minPort, 65535]; an empty string otherwise, or the complaint (for a CLI11 validator).
std::string portProblem(const std::string& text, int minPort);

}  // namespace rl
