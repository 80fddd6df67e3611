// Distributed rendering (docs/distributed.md): `mpirun -n N raylab render` on the loopback, oversubscribed,
// writes the image of one process with the same iterations byte for byte; its checkpoint resumes in one
// process; a rank that dies is reported and the image so far is kept.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/driver/checkpoint.h"
#include "render/driver/frame_gather.h"
#include "run_raylab.h"

namespace fs = std::filesystem;

namespace {

#ifdef RAYLAB_MPIEXEC
constexpr bool kHaveMpi = true;
const char* const kMpiexec = RAYLAB_MPIEXEC;
#else
constexpr bool kHaveMpi = false;
const char* const kMpiexec = "";
#endif

fs::path tempDir() { return processTempDir("mpi"); }

// `mpirun -n ranks <program> args` with the output captured; `program` defaults to raylab.
RunResult runMpi(int ranks, const std::string& args, const std::string& mpirunOptions = "",
                 const std::string& program = RAYLAB_BINARY) {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);  // the test machines run as root
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    const std::string cmd = std::string(kMpiexec) + " --oversubscribe --bind-to none -n " + std::to_string(ranks) +
                            " " + mpirunOptions + " " + program + " " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// The films' double sums of two checkpoints: the image files alone would hide a last-bit difference in the
// conversion to float.
void expectSameFilm(const fs::path& a, const fs::path& b, const std::string& what) {
    const rl::Checkpoint x = rl::readCheckpoint(a.string()), y = rl::readCheckpoint(b.string());
    EXPECT_EQ(x.start.iterations, y.start.iterations) << what;
    EXPECT_EQ(x.start.film.paths, y.start.film.paths) << what;
    EXPECT_TRUE(x.start.film.sum == y.start.film.sum) << what << ": the double sums differ";
    EXPECT_EQ(x.start.rays, y.start.rays) << what;
}

// One process and `ranks` ranks render the same iterations; the images and the film sums must be the same.
void expectSameAsOneProcess(const std::string& name, const std::string& render, std::vector<int> rankCounts) {
    if (!kHaveMpi) GTEST_SKIP() << "built without MPI (RAYLAB_MPI)";
    const fs::path d = tempDir() / name;
    fs::create_directories(d);
    const fs::path one = d / "one.pfm";
    RunResult r = runRaylab(render + " -q -o " + one.string() + " --checkpoint " + (d / "one.ckpt").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (int n : rankCounts) {
        const fs::path many = d / ("ranks" + std::to_string(n) + ".pfm");
        const fs::path ckpt = d / ("ranks" + std::to_string(n) + ".ckpt");
        r = runMpi(n, render + " -q -o " + many.string() + " --checkpoint " + ckpt.string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        EXPECT_TRUE(fileBytes(one) == fileBytes(many)) << name << " with " << n << " ranks differs from one process";
        expectSameFilm(d / "one.ckpt", ckpt, name + " with " + std::to_string(n) + " ranks");
        EXPECT_EQ(r.output.find("->"), r.output.rfind("->")) << "one summary line for the job:\n" << r.output;
    }
}

TEST(Mpi, PtOnTwoThreeAndFourRanksIsOneProcessBitForBit) {
    expectSameAsOneProcess("pt", "render smallvcm:1 --size 48x32 --spp 13", {2, 3, 4});
}

// Each iteration has its own light pass and the radius of its index: the schedule of one process.
TEST(Mpi, VcmOnThreeRanksIsOneProcessBitForBit) {
    expectSameAsOneProcess("vcm", "render smallvcm:1 --algo vcm --size 48x32 --spp 7", {3});
}

// Frames of a PT mapping that straddle iterations start at their path index on every rank.
TEST(Mpi, PtMappingFramesOnTwoRanksAreOneProcessBitForBit) {
    expectSameAsOneProcess(
        "mapping", "render smallvcm:1 --mapping regeneration-mk --paths-per-frame 700 --size 48x32 --spp 5", {2});
}

// Rank 0's checkpoint of a distributed render resumes in one process as if one process had rendered it.
TEST(Mpi, CheckpointOfTwoRanksResumesInOneProcess) {
    if (!kHaveMpi) GTEST_SKIP() << "built without MPI (RAYLAB_MPI)";
    const fs::path d = tempDir() / "resume";
    fs::create_directories(d);
    const std::string scene = "render smallvcm:1 --algo lvc-bpt --size 32x24 -q";
    RunResult r = runRaylab(scene + " --spp 9 -o " + (d / "one.pfm").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = runMpi(2, scene + " --spp 5 -o " + (d / "half.pfm").string() + " --checkpoint " + (d / "c.ckpt").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(rl::readCheckpoint((d / "c.ckpt").string()).start.iterations, 5u);
    r = runRaylab(scene + " --spp 9 -o " + (d / "resumed.pfm").string() + " --resume " + (d / "c.ckpt").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fileBytes(d / "one.pfm") == fileBytes(d / "resumed.pfm"));
}

// Rank 2 is killed (SIGKILL) during the render; with mpirun --enable-recovery the others go on, rank 0
// reports the lost rank after --rank-timeout and writes the iterations it has; rank 1, whose frames wait
// meanwhile, must not take rank 0 for lost (it waits twice as long).
TEST(Mpi, LostRankIsReportedAndThePartialImageKept) {
    if (!kHaveMpi) GTEST_SKIP() << "built without MPI (RAYLAB_MPI)";
    const fs::path d = tempDir() / "lost";
    fs::create_directories(d);
    const fs::path out = d / "partial.pfm", ckpt = d / "partial.ckpt";
    const fs::path wrapper = d / "die.sh";
    const fs::path status = d / "rank0.status";  // mpirun --enable-recovery itself exits 0
    std::ofstream(wrapper) << "#!/bin/sh\n"
                              "case \"$OMPI_COMM_WORLD_RANK\" in\n"
                              "  0) "
                           << RAYLAB_BINARY << " \"$@\"; echo $? > " << status.string()
                           << " ;;\n"
                              "  2) (sleep 2; kill -9 $$) & exec "
                           << RAYLAB_BINARY
                           << " \"$@\" ;;\n"
                              "  *) exec "
                           << RAYLAB_BINARY
                           << " \"$@\" ;;\n"
                              "esac\n";
    fs::permissions(wrapper, fs::perms::owner_all);
    RunResult r = runMpi(3,
                         "render smallvcm:1 --size 32x24 --spp 1000000 -q --rank-timeout 2 -o " + out.string() +
                             " --checkpoint " + ckpt.string(),
                         "--enable-recovery", wrapper.string());
    EXPECT_EQ(fileBytes(status), "4\n") << r.output;
    EXPECT_NE(r.output.find("rank 2 lost"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("iterations rendered so far to " + out.string()), std::string::npos) << r.output;
    ASSERT_TRUE(fs::exists(out)) << r.output;
    const rl::Checkpoint c = rl::readCheckpoint(ckpt.string());
    EXPECT_GT(c.start.iterations, 0u);
    EXPECT_LT(c.start.iterations, 1000000u);
}

// Without --spp: rank 0 ends the job at the time budget.
TEST(Mpi, TimeBudgetEndsTheJob) {
    if (!kHaveMpi) GTEST_SKIP() << "built without MPI (RAYLAB_MPI)";
    const fs::path out = tempDir() / "timed.pfm";
    RunResult r = runMpi(2, "render smallvcm:1 --size 32x24 --time 0.5 -q -o " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::exists(out));
}

}  // namespace

namespace {

// Rank 0's gathering in isolation (one rank, no messages): frames that arrive out of order are added in
// iteration order, so the sums round as one process's do. Values chosen so that the order shows: 1e16 + 1
// rounds back to 1e16, while 1 + 1 added first would survive.
TEST(MpiGather, FramesAreAddedInIterationOrder) {
    if (!kHaveMpi) GTEST_SKIP() << "built without MPI (RAYLAB_MPI)";
    const std::vector<double> values = {1e16, 1.0, 1.0, -1e16, 3.0, 0.5};
    rl::Film sequential(1, 1), gathered(1, 1);
    for (double v : values) {
        for (double& s : sequential.sum) s += v;
        sequential.paths += 1;
    }
    rl::FrameExchange ex(3, 1.0);
    rl::FrameGather gather(ex, gathered, 0, uint32_t(values.size()), 1);
    for (uint32_t it : {2u, 5u, 0u, 4u, 1u, 3u}) {
        rl::FrameMessage m;
        m.iteration = it;
        m.paths = it + 1;
        m.rays = 10;
        m.sum.assign(3, values[it]);
        gather.addOwn(std::move(m));
    }
    EXPECT_EQ(gather.next(), values.size());
    EXPECT_EQ(gathered.paths, sequential.paths);
    EXPECT_EQ(gather.rays, 60u);
    EXPECT_EQ(gathered.sum, sequential.sum);
    EXPECT_NE(sequential.sum[0], ((1e16 + (1.0 + 1.0)) - 1e16) + 3.0 + 0.5);  // the order matters here
}

}  // namespace
