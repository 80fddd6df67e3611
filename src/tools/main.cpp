// The `raylab` command: render, info, diff, compare, convert, bench, rte, list, device-check.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "core/image.h"
#include "render/integrator.h"
#include "scene/scene.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
    CLI::App app{"raylab: a light-transport laboratory"};
    app.require_subcommand(1);
    rl::RenderOptions render;
    rl::addRenderCommand(app, render);
    rl::addInfoCommand(app);
    rl::addDiffCommand(app);
    rl::addCompareCommand(app);
    rl::addConvertCommand(app);
    rl::addBenchCommands(app);
    rl::addRteCommand(app);
    rl::addListCommand(app);
    rl::addExperimentCommand(app);
    rl::addReferenceCommand(app);
    rl::addReportCommand(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version are "errors" with exit code 0; a real parse error gets raylab's prefix and exit
        // code 1, as every other bad option does.
        if (e.get_exit_code() == 0) return app.exit(e);
        std::fprintf(stderr, "raylab: error: %s (see --help)\n", e.what());
        return 1;
    } catch (const rl::SceneError& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 2;
    } catch (const rl::ImageError& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 2;
    } catch (const rl::RenderInterrupted& e) {
        std::fprintf(stderr, "raylab: %s\n", e.what());
        return 130;
    } catch (const rl::DeviceUnavailable& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
