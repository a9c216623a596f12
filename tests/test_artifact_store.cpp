// The artifact store (rubblequake/pipeline/artifact_store.h): entries named by kind and the key of
// their inputs, committed atomically, the first of concurrent writers kept, nothing left behind
// by a failed make.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "rubblequake/core/content_key.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/pipeline/artifact_store.h"
#include "support.h"

namespace fs = std::filesystem;
using rubblequake::pipeline::ArtifactStore;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
fs::path fresh(const std::string& name) {
  const fs::path d = rq_test::temp_path(name);
  fs::remove_all(d);
  return d;
}
// Every name in `root` that is not an entry of `kind` or its .inputs: temporaries left behind.
int strays(const fs::path& root) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(root)) n += e.path().filename().string().rfind(".tmp-", 0) == 0;
  return n;
}
}  // namespace

TEST(ArtifactStore, AnEntryIsNamedByItsKindAndTheKeyOfItsInputs) {
  const ArtifactStore store(fresh("store_names"));
  EXPECT_EQ(store.path("bed", "seed=1").filename().string(), "bed-" + rubblequake::content_key("seed=1"));
  EXPECT_EQ(store.path("transfer", "K=2000", ".h5").filename().string(),
            "transfer-" + rubblequake::content_key("K=2000") + ".h5");
  EXPECT_EQ(store.path("bed", "seed=1"), store.path("bed", "seed=1"));
  EXPECT_NE(store.path("bed", "seed=1"), store.path("bed", "seed=2"));
  EXPECT_THROW(store.path("../bed", "seed=1"), rubblequake::InputError);
  EXPECT_THROW(store.path("", "seed=1"), rubblequake::InputError);
}

// A second commit of the same inputs finds the entry and does not make it again; the inputs are
// kept beside it.
TEST(ArtifactStore, AnEntryIsMadeOnceAndKeepsItsInputs) {
  const ArtifactStore store(fresh("store_once"));
  int makes = 0;
  auto make = [&](const fs::path& tmp) {
    ++makes;
    std::ofstream(tmp) << "content";
  };
  const auto a = store.commit("table", "K=1 f=2", ".txt", make);
  EXPECT_TRUE(a.made);
  const auto b = store.commit("table", "K=1 f=2", ".txt", make);
  EXPECT_FALSE(b.made);
  EXPECT_EQ(makes, 1);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(slurp(a.path), "content");
  EXPECT_EQ(slurp(a.path.string() + ".inputs"), "K=1 f=2\n");
  EXPECT_TRUE(store.has("table", "K=1 f=2", ".txt"));
  EXPECT_EQ(strays(store.root()), 0);
}

// A make that fails (an exception, or writing nothing) leaves no entry and no temporary.
TEST(ArtifactStore, AFailedMakeLeavesNothing) {
  const ArtifactStore store(fresh("store_fail"));
  EXPECT_THROW(store.commit("bed", "x", "",
                            [](const fs::path& tmp) {
                              fs::create_directories(tmp);
                              std::ofstream(tmp / "bed.json") << "{";
                              throw std::runtime_error("preparation failed");
                            }),
               std::runtime_error);
  EXPECT_THROW(store.commit("bed", "x", "", [](const fs::path&) {}), rubblequake::RunError);
  EXPECT_FALSE(store.has("bed", "x"));
  EXPECT_EQ(std::distance(fs::directory_iterator(store.root()), fs::directory_iterator{}), 0);
}

// Four processes fill one store at once with the same two entries (a directory of two files and a
// file), each writing slowly: every process gets the entry, exactly one made each, the entry is
// whole (both files from one writer), and no temporary is left.
TEST(ArtifactStore, ConcurrentWritersKeepTheFirstWholeEntry) {
  const fs::path root = fresh("store_concurrent");
  fs::create_directories(root);
  constexpr int kWriters = 4;
  pid_t pids[kWriters];
  for (int w = 0; w < kWriters; ++w) {
    pids[w] = ::fork();
    ASSERT_GE(pids[w], 0);
    if (pids[w] == 0) {
      int code = 0;
      try {
        const ArtifactStore store(root);
        const auto d = store.commit("bed", "seed=7", "", [&](const fs::path& tmp) {
          fs::create_directories(tmp);
          std::ofstream(tmp / "bed.json") << "writer " << w;
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          std::ofstream(tmp / "bed.restart") << "writer " << w;
        });
        const auto f = store.commit("table", "K=7", ".h5", [&](const fs::path& tmp) {
          std::ofstream o(tmp);
          o << "writer " << w;
          o.flush();
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          o << " done";
        });
        code = (d.made ? 1 : 0) + (f.made ? 2 : 0);
      } catch (...) {
        code = 100;
      }
      ::_exit(code);
    }
  }
  int made_dir = 0, made_file = 0;
  for (pid_t p : pids) {
    int status = 0;
    ASSERT_EQ(::waitpid(p, &status, 0), p);
    ASSERT_TRUE(WIFEXITED(status));
    const int code = WEXITSTATUS(status);
    ASSERT_LT(code, 4) << "a writer failed";
    made_dir += code & 1;
    made_file += (code & 2) ? 1 : 0;
  }
  EXPECT_EQ(made_dir, 1);
  EXPECT_EQ(made_file, 1);
  const ArtifactStore store(root);
  const fs::path d = store.path("bed", "seed=7");
  EXPECT_EQ(slurp(d / "bed.json"), slurp(d / "bed.restart"));  // both files of one writer
  EXPECT_EQ(slurp(d / "bed.json").rfind("writer ", 0), 0u);
  const std::string f = slurp(store.path("table", "K=7", ".h5"));
  EXPECT_EQ(f.substr(f.size() - 5), " done") << f;
  EXPECT_EQ(strays(root), 0);
}
