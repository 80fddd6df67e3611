// HOST:PORT parsing (host_port.h).
#include "tools/preview/host_port.h"

#include <stdexcept>

namespace rl {

std::string HostPort::text() const {
    return (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::string portProblem(const std::string& text, int minPort) {
    const std::string domain = minPort == 0 ? "0 (any free port) or 1..65535" : "1..65535";
    bool digits = !text.empty() && text.size() <= 5;
    for (char c : text) digits = digits && c >= '0' && c <= '9';
    if (!digits || std::stoi(text) < minPort || std::stoi(text) > 65535)
        return "a port must be " + domain + ", got '" + text + "'";
    return "";
}

HostPort parseHostPort(const std::string& text, const std::string& option) {
    auto fail = [&](const std::string& why) {
        return std::invalid_argument(option + " expects HOST:PORT (e.g. 127.0.0.1:14158, [::1]:14158): " + why);
    };
    HostPort hp;
    std::string port;
    if (!text.empty() && text[0] == '[') {
        const size_t close = text.find(']');
        if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
            throw fail("'" + text + "' has no ]:PORT after the IPv6 address");
        hp.host = text.substr(1, close - 1);
        port = text.substr(close + 2);
    } else {
        const size_t colon = text.rfind(':');
        if (colon == std::string::npos) throw fail("'" + text + "' has no :PORT");
        hp.host = text.substr(0, colon);
        port = text.substr(colon + 1);
        if (hp.host.find(':') != std::string::npos) throw fail("an IPv6 address goes in brackets, got '" + text + "'");
    }
    if (hp.host.empty()) throw fail("'" + text + "' has no HOST");
    if (const std::string why = portProblem(port, 1); !why.empty()) throw fail(why);
    hp.port = std::stoi(port);
    return hp;
}

}  // namespace rl
