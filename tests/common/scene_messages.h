// What a scene loader said: the message of the SceneError it threw, or the warnings it printed.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/log.h"
#include "scene/scene.h"

// The message of the SceneError that f throws ("" and a test failure if none).
inline std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const rl::SceneError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a SceneError";
    return "";
}

// What f writes to stderr with warnings printed.
inline std::string stderrOf(const std::function<void()>& f) {
    const bool quiet = rl::warningsQuiet();
    rl::warningsQuiet() = false;
    testing::internal::CaptureStderr();
    f();
    std::string out = testing::internal::GetCapturedStderr();
    rl::warningsQuiet() = quiet;
    return out;
}
