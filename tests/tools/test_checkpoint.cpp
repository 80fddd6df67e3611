// Checkpoints (render/driver/checkpoint.h): a real `raylab render` killed with SIGTERM after a checkpoint
// exists and resumed gives the uninterrupted image byte for byte; a checkpoint of another render is refused
// naming what differs; damaged, truncated or forged files are refused with a clear error.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "render/driver/checkpoint.h"
#include "run_raylab.h"

extern char** environ;

namespace fs = std::filesystem;

namespace {

fs::path tempDir() { return processTempDir("checkpoint"); }

// Starts `raylab args...` (stdout and stderr to `log`), returns its pid.
pid_t spawnRaylab(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> all = {RAYLAB_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0 ? pid : -1;
}

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& a : v) s += a + " ";
    return s;
}

// Renders `spp` iterations uninterrupted, then again with checkpoints, SIGTERM once the first checkpoint is
// written, and a resume: the two images must be the same bytes.
void expectKilledAndResumedIsUninterrupted(const std::string& name, std::vector<std::string> render, int spp) {
    const fs::path d = tempDir() / name;
    fs::create_directories(d);
    const std::string full = (d / "full.pfm").string(), cut = (d / "cut.pfm").string(),
                      resumed = (d / "resumed.pfm").string(), ckpt = (d / "state.ckpt").string();
    render.insert(render.end(), {"--spp", std::to_string(spp), "-q"});
    const std::string fullState = (d / "full.ckpt").string(), resumedState = (d / "resumed.ckpt").string();
    RunResult r = runRaylab(join(render) + "-o " + full + " --checkpoint " + fullState);
    ASSERT_EQ(r.exitCode, 0) << r.output;

    std::vector<std::string> killed = render;
    killed.insert(killed.end(), {"-o", cut, "--checkpoint", ckpt, "--checkpoint-every", "0.1"});
    const fs::path log = d / "killed.log";
    const pid_t pid = spawnRaylab(killed, log);
    ASSERT_GT(pid, 0);
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(ckpt) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(ckpt)) << "no checkpoint after 60 s";
    ::kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const std::string out = fileBytes(log);
    ASSERT_TRUE(WIFEXITED(status)) << out;
    ASSERT_EQ(WEXITSTATUS(status), 130) << "the render ended before SIGTERM: raise its --spp\n" << out;
    EXPECT_NE(out.find("interrupted: wrote the"), std::string::npos) << out;
    EXPECT_NE(out.find("--resume " + ckpt), std::string::npos) << out;
    const rl::Checkpoint c = rl::readCheckpoint(ckpt);
    ASSERT_LT(c.start.iterations, uint32_t(spp));
    EXPECT_TRUE(fs::exists(cut));  // the image so far

    r = runRaylab(join(render) + "-o " + resumed + " --resume " + ckpt + " --checkpoint " + resumedState);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    // The double sums too: the image file's floats could hide a last-bit difference.
    const rl::Checkpoint x = rl::readCheckpoint(fullState), y = rl::readCheckpoint(resumedState);
    EXPECT_TRUE(x.start.film.sum == y.start.film.sum) << name << ": the film's double sums differ";
    EXPECT_EQ(x.start.film.paths, y.start.film.paths);
    EXPECT_EQ(x.start.rays, y.start.rays);
    const std::string a = fileBytes(full), b = fileBytes(resumed);
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << name << ": stopped after " << c.start.iterations << " of " << spp
                        << " iterations and resumed, the image differs from the uninterrupted one";
}

TEST(Checkpoint, KilledAndResumedPtIsUninterruptedBitForBit) {
    expectKilledAndResumedIsUninterrupted("pt", {"render", "smallvcm:1", "--size", "32x24"}, 2000);
}

// vcm: the merge radius follows the iteration index, the light vertex cache capacity is carried state.
TEST(Checkpoint, KilledAndResumedVcmIsUninterruptedBitForBit) {
    expectKilledAndResumedIsUninterrupted("vcm", {"render", "smallvcm:1", "--algo", "vcm", "--size", "32x24"}, 300);
}

// A PT mapping whose frames straddle iterations: the resumed frames continue at the saved path count.
TEST(Checkpoint, KilledAndResumedPtMappingIsUninterruptedBitForBit) {
    expectKilledAndResumedIsUninterrupted(
        "mapping",
        {"render", "smallvcm:1", "--mapping", "regeneration-mk", "--paths-per-frame", "500", "--size", "32x24"}, 2000);
}

TEST(Checkpoint, OtherRenderIsRefusedNamingTheDifference) {
    const fs::path d = tempDir();
    const std::string ckpt = (d / "other.ckpt").string(), out = (d / "other.pfm").string();
    RunResult r = runRaylab("render smallvcm:1 --size 16x12 --spp 2 -q -o " + out + " --checkpoint " + ckpt);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = runRaylab("render smallvcm:1 --size 16x12 --spp 4 -q -o " + out + " --resume " + ckpt + " --seed 7");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("--seed: the checkpoint's 0, this render's 7"), std::string::npos) << r.output;
    r = runRaylab("render smallvcm:2 --size 16x12 --spp 4 -q -o " + out + " --resume " + ckpt + " --algo bpt");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("scene content: the checkpoint's"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--algo: the checkpoint's pt, this render's bpt"), std::string::npos) << r.output;
    r = runRaylab("render smallvcm:1 --size 16x12 --spp 4 -q -o " + out + " --resume " + ckpt);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    r = runRaylab("render smallvcm:1 --size 16x12 -q -o " + out + " --checkpoint-every 1");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("--checkpoint-every needs --checkpoint"), std::string::npos) << r.output;
}

rl::RenderStart smallStart() {
    rl::RenderStart s;
    s.film = rl::Film(3, 2);
    for (size_t i = 0; i < s.film.sum.size(); ++i) s.film.sum[i] = 0.25 * double(i);
    s.film.paths = 12;
    s.film.state = {77};
    s.iterations = 2;
    s.seconds = 1.5;
    s.rays = 100;
    s.curve = {{0.5, 1, 0.25}};
    return s;
}

std::string expectRefused(const fs::path& p) {
    try {
        rl::readCheckpoint(p.string());
    } catch (const rl::CheckpointError& e) {
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
        return e.what();
    }
    ADD_FAILURE() << p << " was accepted";
    return {};
}

TEST(Checkpoint, RoundTripsEveryField) {
    const fs::path p = tempDir() / "round.ckpt";
    const rl::CheckpointIdentity id = {{"a", "1"}, {"b", "two"}};
    const rl::RenderStart s = smallStart();
    rl::writeCheckpoint(p.string(), id, s);
    const rl::Checkpoint c = rl::readCheckpoint(p.string());
    EXPECT_EQ(c.identity, id);
    EXPECT_EQ(c.start.film.sum, s.film.sum);
    EXPECT_EQ(c.start.film.paths, s.film.paths);
    EXPECT_EQ(c.start.film.state, s.film.state);
    EXPECT_EQ(c.start.iterations, s.iterations);
    EXPECT_EQ(c.start.seconds, s.seconds);
    EXPECT_EQ(c.start.rays, s.rays);
    ASSERT_EQ(c.start.curve.size(), 1u);
    EXPECT_EQ(c.start.curve[0].rmse, 0.25);
}

// Every truncation and every flipped byte is an error naming the file, never a crash or an allocation
// sized by a damaged count.
TEST(Checkpoint, TruncatedOrDamagedFilesAreRefused) {
    const fs::path p = tempDir() / "good.ckpt", bad = tempDir() / "bad.ckpt";
    rl::writeCheckpoint(p.string(), {{"a", "1"}}, smallStart());
    const std::string good = fileBytes(p);
    for (size_t n = 0; n < good.size(); ++n) {
        std::ofstream(bad, std::ios::binary | std::ios::trunc).write(good.data(), std::streamsize(n));
        expectRefused(bad);
    }
    for (size_t i = 0; i < good.size(); ++i) {
        std::string b = good;
        b[i] = char(b[i] ^ 0x10);
        std::ofstream(bad, std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
        expectRefused(bad);
    }
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << good << "x";
    EXPECT_NE(expectRefused(bad).find("truncated or padded"), std::string::npos);
    EXPECT_NE(expectRefused(tempDir() / "missing.ckpt").find("cannot read"), std::string::npos);
}

// Fields with a valid checksum but outside their domain.
TEST(Checkpoint, FieldsOutsideTheirDomainAreRefused) {
    const fs::path p = tempDir() / "forged.ckpt";
    auto refusedWith = [&](rl::RenderStart s) {
        rl::writeCheckpoint(p.string(), {}, s);
        return expectRefused(p);
    };
    rl::RenderStart s = smallStart();
    s.seconds = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(refusedWith(s).find("rendering seconds"), std::string::npos);
    s = smallStart();
    s.iterations = 0;
    EXPECT_NE(refusedWith(s).find("0 iterations"), std::string::npos);
    s = smallStart();
    s.film.sum[3] = std::numeric_limits<double>::infinity();
    EXPECT_NE(refusedWith(s).find("not finite"), std::string::npos);
    s = smallStart();
    s.curve[0].iterations = 9;
    EXPECT_NE(refusedWith(s).find("RMSE curve"), std::string::npos);
    s = smallStart();
    s.film.state.assign(65, 1);
    EXPECT_NE(refusedWith(s).find("carried state size 65"), std::string::npos);
}

}  // namespace
