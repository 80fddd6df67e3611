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
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const rl::SceneError& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 2;
    } catch (const rl::ImageError& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 2;
    } catch (const rl::DeviceUnavailable& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raylab: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
