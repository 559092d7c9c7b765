// Hostile input files: a FIFO, a directory, a device or an oversized file is
// refused before anything opens it (never a hang), and YAML with a repeated key
// or absurd nesting is refused with the file and the line.

#include "waco/common/building_model.hpp"
#include "waco/common/config.hpp"
#include "waco/common/io.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>

namespace waco::common {
namespace {

namespace fs = std::filesystem;

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "waco_io_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::string Fifo() {
    const std::string path = (dir_ / "pipe.yaml").string();
    EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
    return path;
  }
  // The message of the ConfigError LoadYamlFile throws ("" when it loads).
  static std::string YamlError(const std::string& path) {
    try {
      LoadYamlFile(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(InputFileTest, FifoIsRefusedWithoutBlocking) {
  const std::string fifo = Fifo();
  auto result = std::async(std::launch::async, [&] { return YamlError(fifo); });
  if (result.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    // Unblock the reader (a writer that closes at once gives it end of file).
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
    FAIL() << "LoadYamlFile blocked on a FIFO";
  }
  const std::string e = result.get();
  EXPECT_EQ(e, fifo + ": cannot open: is a named pipe (FIFO), not a regular file");
  // The mesh loader checks before assimp opens it.
  try {
    BuildingModel::Load(fifo);
    FAIL() << "a FIFO loaded as a building model";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("named pipe (FIFO)"), std::string::npos) << err.what();
  }
}

TEST_F(InputFileTest, DirectoryDeviceAndMissingFileAreRefused) {
  EXPECT_EQ(YamlError(dir_.string()), dir_.string() + ": cannot open: is a directory, not a regular file");
  EXPECT_EQ(YamlError("/dev/zero"), "/dev/zero: cannot open: is a character device, not a regular file");
  EXPECT_EQ(YamlError((dir_ / "absent.yaml").string()), (dir_ / "absent.yaml").string() + ": cannot open: no such file");
  EXPECT_THROW(ReadInputFile("/dev/zero", kMaxModelFileBytes), std::runtime_error);
}

TEST_F(InputFileTest, OversizedFileIsRefused) {
  const std::string big = Write("big.yaml", "a: 1\n");
  fs::resize_file(big, kMaxConfigFileBytes + 1);  // sparse: no disk, no time
  EXPECT_EQ(YamlError(big), big + ": cannot open: " + std::to_string(kMaxConfigFileBytes + 1) +
                                " bytes, more than the 64 MiB limit for this kind of file");
  const std::string small = Write("small.txt", "hello");
  EXPECT_EQ(ReadInputFile(small, 5), "hello");
  EXPECT_THROW(ReadInputFile(small, 4), std::runtime_error);
}

TEST_F(InputFileTest, DuplicateKeyNamesBothLines) {
  const std::string top = Write("top.yaml", "a: 1\nb: 2\na: 3\n");
  EXPECT_EQ(YamlError(top), top + ":3: key 'a' appears twice (first at line 1)");
  const std::string nested = Write("nested.yaml", "outer:\n  x: 1\n  list:\n    - {k: 1, k: 2}\n");
  EXPECT_EQ(YamlError(nested), nested + ":4: key 'k' appears twice (first at line 4)");
  const std::string deep = Write("deep.yaml", "outer:\n  x: 1\n  y: 2\n  'x': 3\n");
  EXPECT_EQ(YamlError(deep), deep + ":4: key 'x' appears twice (first at line 2)");
  const std::string section = Write("section.yaml", "mpc:\n  horizon: 1\nmpc:\n  horizon: 2\n");
  try {
    LoadYamlSection(section, "mpc");
    FAIL() << "a repeated section loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), section + ":3: key 'mpc' appears twice (first at line 1)");
  }
  // The same key in different mappings, and a mapping reused through an alias, are fine.
  const std::string ok = Write("ok.yaml", "a: {x: 1}\nb: {x: 2}\nbase: &b {y: 1}\nc: *b\nd: *b\n");
  EXPECT_EQ(YamlError(ok), "");
}

TEST_F(InputFileTest, DeepNestingIsRefusedQuicklyWithTheLine) {
  const auto start = std::chrono::steady_clock::now();
  const std::string flow = Write("flow.yaml", "a: 1\nb: " + std::string(100000, '[') + "\n");
  const std::string e = YamlError(flow);
  EXPECT_EQ(e, flow + ":2: YAML nested deeper than 64 levels; refused");
  std::string items;
  for (int i = 0; i < 100000; ++i) items += "- ";
  const std::string block = Write("block.yaml", "x:\n" + items + "1\n");
  EXPECT_EQ(YamlError(block), block + ":2: YAML nested deeper than 64 levels; refused");
  std::string indented;
  for (int i = 0; i < 1000; ++i) indented += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
  const std::string indent = Write("indent.yaml", indented);
  EXPECT_EQ(YamlError(indent), indent + ":65: YAML nested deeper than 64 levels; refused");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  // Brackets inside quotes, comments and block scalars do not count; moderate nesting loads.
  const std::string text = Write("text.yaml", "a: '" + std::string(100, '[') + "'\nb: \"{{{{\" # " +
                                                  std::string(100, '[') + "\nc: |\n  " + std::string(100, '{') +
                                                  "\nd: " + std::string(30, '[') + std::string(30, ']') + "\n");
  EXPECT_EQ(YamlError(text), "");
}

}  // namespace
}  // namespace waco::common

namespace waco::common {
namespace {

// A run's folder is replaced as a whole: the staged folder takes the target's
// place in one step and the old content is gone; with no target it is renamed.
TEST(ReplaceDirectory, PutsTheStagedFolderInPlaceAsAWhole) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "waco_replace_dir.XXXXXX").string();
  ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
  const std::filesystem::path root = tmpl;
  const auto write = [](const std::filesystem::path& p, const std::string& text) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
  };
  const auto read = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  write(root / "run" / "results.json", "old");
  write(root / "run" / "log" / "old_only.csv", "x");
  write(root / "run.partial" / "results.json", "new");
  write(root / "run.partial" / "log" / "imu.csv", "y");
  ReplaceDirectory((root / "run.partial").string(), (root / "run").string());
  EXPECT_EQ(read(root / "run" / "results.json"), "new");
  EXPECT_TRUE(std::filesystem::exists(root / "run" / "log" / "imu.csv"));
  EXPECT_FALSE(std::filesystem::exists(root / "run" / "log" / "old_only.csv")) << "the old run's logs are gone";
  EXPECT_FALSE(std::filesystem::exists(root / "run.partial"));

  write(root / "fresh.partial" / "results.json", "first");
  ReplaceDirectory((root / "fresh.partial").string(), (root / "fresh").string());
  EXPECT_EQ(read(root / "fresh" / "results.json"), "first");

  try {
    ReplaceDirectory((root / "missing").string(), (root / "fresh").string());
    ADD_FAILURE() << "a missing staged folder must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot replace the directory"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(root / "fresh" / "results.json"), "first") << "a failed replacement leaves the target as it was";
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace waco::common
