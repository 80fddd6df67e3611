// `raylab report DIR [DIR...] -o report.html`: the experiments' HTML page (report.h).
#include <cstdio>
#include <filesystem>

#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/report/report.h"

namespace rl {

void addReportCommand(CLI::App& app) {
    static std::vector<std::string> dirs;
    static std::string output = "report.html";
    CLI::App* cmd = app.add_subcommand("report", "Build one HTML page from experiment folders (experiment.json)");
    cmd->add_option("dirs", dirs, "Experiment folders (written by `raylab experiment NAME --out DIR`)")->required();
    cmd->add_option("-o,--output", output, "The page; its generated files go to <stem>_files/ beside it");
    cmd->callback([] {
        if (std::filesystem::path(output).extension() != ".html")
            throw std::invalid_argument("--output '" + output + "': the page must end in .html");
        const std::filesystem::path parent = std::filesystem::path(output).parent_path();
        if (!parent.empty()) std::filesystem::create_directories(parent);
        checkWritable(output, "--output");
        buildReport(dirs, output);
        std::printf("wrote %s\n", output.c_str());
    });
}

}  // namespace rl
