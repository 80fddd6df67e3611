// Python keywords as a sub-command's command line (cli_args.h).
#include "cli_args.h"

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <vector>

#include "scene/builtin_scenes.h"

namespace rlpy {

namespace {

// "max_depth" -> the option whose first long name is "max-depth" (the keyword is that name, '-' -> '_').
std::string keywordOf(const CLI::Option& o) {
    if (o.get_lnames().empty()) return {};
    std::string k = o.get_lnames().front();
    std::replace(k.begin(), k.end(), '-', '_');
    return k;
}

std::vector<const CLI::Option*> acceptedOptions(CLI::App* command, const OptionFilter& accepted) {
    std::vector<const CLI::Option*> out;
    for (const CLI::Option* o : command->get_options())
        if (!keywordOf(*o).empty() && accepted(*o)) out.push_back(o);
    return out;
}

[[noreturn]] void throwValueError(const std::string& message) { throw py::value_error(message); }

// One value as the command line would spell it.
std::string argumentOf(const py::handle& value, const std::string& keyword) {
    if (py::isinstance<py::bool_>(value)) throwValueError(keyword + ": expected a value, got a bool");
    if (py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__")) return pathOf(value);
    // str() of a Python float is its shortest round-trip form, so 0.1 reaches strtod as "0.1".
    return std::string(py::str(value));
}

}  // namespace

std::string pathOf(const py::handle& object) {
    py::object path = py::module_::import("os").attr("fspath")(object);
    if (!py::isinstance<py::str>(path)) throwValueError("expected a str path, got bytes");
    return path.cast<std::string>();
}

void parseKeywords(CLI::App& app, CLI::App* command, const std::string& scene, const py::kwargs& kwargs,
                   const OptionFilter& accepted, const char* function) {
    const std::vector<const CLI::Option*> options = acceptedOptions(command, accepted);
    std::vector<std::string> args{command->get_name()};
    for (const auto& [key, value] : kwargs) {
        const std::string keyword = py::str(key);
        auto it = std::find_if(options.begin(), options.end(),
                               [&](const CLI::Option* o) { return keywordOf(*o) == keyword; });
        if (it == options.end()) {
            std::string names;
            for (const CLI::Option* o : options) names += (names.empty() ? "" : ", ") + keywordOf(*o);
            throwValueError(std::string(function) + "() got an unknown keyword '" + keyword + "'; the keywords are " +
                            names);
        }
        if (value.is_none()) continue;  // not given: the CLI's default
        const std::string option = "--" + (*it)->get_lnames().front();
        if ((*it)->get_type_size_max() == 0) {  // a flag
            if (!py::isinstance<py::bool_>(value)) throwValueError(keyword + ": expected True or False");
            if (value.cast<bool>()) args.push_back(option);
            continue;
        }
        args.push_back(option);
        if (py::isinstance<py::tuple>(value) || py::isinstance<py::list>(value)) {
            std::vector<std::string> items;
            for (const py::handle item : value) items.push_back(argumentOf(item, keyword));
            if (option == "--size" && items.size() == 2)  // the CLI's --size is one WxH token
                args.push_back(items[0] + "x" + items[1]);
            else
                args.insert(args.end(), items.begin(), items.end());
        } else {
            args.push_back(argumentOf(value, keyword));
        }
    }
    args.push_back("--");  // the scene is positional even when it starts with '-'
    args.push_back(scene);
    std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        throwValueError(std::string(function) + "(): " + e.what());
    }
}

py::list keywordTable(CLI::App* command, const OptionFilter& accepted) {
    py::list rows;
    for (const CLI::Option* o : acceptedOptions(command, accepted)) {
        py::dict row;
        row["keyword"] = keywordOf(*o);
        row["option"] = "--" + o->get_lnames().front();
        row["help"] = o->get_description();
        row["domain"] = o->get_type_name();
        row["group"] = o->get_group();
        rows.append(row);
    }
    return rows;
}

void throwFileNotFound(const std::string& path, const std::string& what) {
    PyErr_SetObject(PyExc_FileNotFoundError, py::make_tuple(ENOENT, what, path).ptr());
    throw py::error_already_set();
}

void requireScene(const std::string& spec) {
    std::error_code ec;
    if (!rl::isBuiltinSceneName(spec) && !std::filesystem::exists(spec, ec))
        throwFileNotFound(spec, "no such scene file (and not a built-in scene name)");
}

}  // namespace rlpy
