// The broken-input corpus (tests/data/broken, written by make_corpus.py): for each file a stranger could hand
// raylab, the command must fail with the expected exit code and a "raylab: error:" message that names the file
// (and its line, where the format has lines) and says what is wrong, without crashing and without writing the
// output it was asked for.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "run_raylab.h"

namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = fs::path(RAYLAB_PROJECT_DIR) / "tests" / "data" / "broken";

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
    return s;
}

TEST(BrokenInputs, EachFailsWithItsMessageAndWritesNothing) {
    std::ifstream in(kCorpus / "cases.json");
    ASSERT_TRUE(in) << "missing " << (kCorpus / "cases.json");
    const nlohmann::json cases = nlohmann::json::parse(in);
    EXPECT_GE(cases.size(), 60u);
    const fs::path out = fs::temp_directory_path() / ("raylab-broken-" + std::to_string(::getpid()));
    fs::create_directories(out);
    int index = 0;
    for (const auto& c : cases) {
        const std::string file = c["file"], output = (out / ("out-" + std::to_string(index++) + ".exr")).string();
        SCOPED_TRACE(file);
        ASSERT_TRUE(fs::exists(kCorpus / file));
        std::string command = replaceAll(c["command"].get<std::string>(), "{f}", (kCorpus / file).string());
        command = replaceAll(command, "{out}", output);
        const RunResult r = runRaylab(command);
        EXPECT_EQ(r.exitCode, c["exit"].get<int>()) << r.output;
        const size_t at = r.output.find("raylab: error: ");
        ASSERT_NE(at, std::string::npos) << r.output;
        const std::string message = r.output.substr(at);
        EXPECT_NE(message.find(fs::path(file).stem().string()), std::string::npos) << "names no file: " << message;
        EXPECT_NE(message.find(c["contains"].get<std::string>()), std::string::npos) << message;
        if (!c["line"].is_null()) {
            EXPECT_NE(message.find(":" + std::to_string(c["line"].get<int>()) + ":"), std::string::npos)
                << "names no line " << c["line"] << ": " << message;
        }
        EXPECT_FALSE(fs::exists(output)) << "wrote " << output;
        EXPECT_FALSE(fs::exists(output + ".csv"));
        EXPECT_FALSE(fs::exists(fs::path(output).replace_extension(".png")));
    }
    fs::remove_all(out);
}

}  // namespace

namespace {

// SIGINT during a long render: the iterations so far are written (image and --stats with "interrupted"), the
// exit code is 130, and the message says so.
TEST(Interrupt, SigintWritesThePartialRender) {
    const fs::path dir = fs::temp_directory_path() / ("raylab-sigint-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string out = (dir / "partial.exr").string(), stats = (dir / "s.json").string();
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execl(RAYLAB_BINARY, RAYLAB_BINARY, "render", "smallvcm:1", "--size", "64x64", "--time", "60", "--quiet", "-o",
              out.c_str(), "--stats", stats.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    // Long enough for the scene to load and a few iterations to run, far less than the 60 s asked for.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
    ASSERT_TRUE(fs::exists(out));
    std::ifstream s(stats);
    const nlohmann::json j = nlohmann::json::parse(s);
    EXPECT_TRUE(j["interrupted"].get<bool>());
    EXPECT_GE(j["iterations"].get<int>(), 1);
    EXPECT_LT(j["seconds"].get<double>(), 30.0);
    fs::remove_all(dir);
}

}  // namespace
