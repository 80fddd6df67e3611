// Keyword arguments of the Python functions parsed as the command line of a `raylab` sub-command: the
// keyword max_depth=4 is the CLI's `--max-depth 4`, so the names, the validators (a value outside its domain
// names the option) and the defaults are the CLI's own (src/tools), not a second copy of them.
#pragma once

#include <pybind11/pybind11.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace rlpy {

namespace py = pybind11;

// Which of a command's options a Python function takes as keywords.
using OptionFilter = std::function<bool(const CLI::Option&)>;

// Parses `<command> [--option value]... -- scene` through `command` (a sub-command of `app`, its callback
// cleared). Throws ValueError for a keyword that is not an accepted option, a bad value, or the CLI's
// message naming the option. None means "not given"; True gives a flag; a tuple or list gives several values
// (size=(w, h) gives --size WxH); anything else its str().
void parseKeywords(CLI::App& app, CLI::App* command, const std::string& scene, const py::kwargs& kwargs,
                   const OptionFilter& accepted, const char* function);

// The accepted options of a command as [{"keyword", "option", "help", "domain", "group"}] (docs/python.md).
py::list keywordTable(CLI::App* command, const OptionFilter& accepted);

// A scene or image argument: a str or an os.PathLike.
std::string pathOf(const py::handle& object);

// FileNotFoundError(ENOENT, what, path).
[[noreturn]] void throwFileNotFound(const std::string& path, const std::string& what);

// FileNotFoundError when `spec` is neither a built-in scene name nor an existing file.
void requireScene(const std::string& spec);

}  // namespace rlpy
