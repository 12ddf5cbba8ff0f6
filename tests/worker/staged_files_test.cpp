// Staged files: regular files below the staging folder travel (sub-folders too, sorted, the
// PSD itself skipped); links, pipes and files over the caps fail with one line.
#include "staged_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::writeFile;

class StagedFilesTest : public testing_support::TempDirTest {};

TEST_F(StagedFilesTest, RegularFilesSortedWithoutThePsd) {
  writeFile(dir_ / "shot.ids.00008.pgm", "P5 ids");
  writeFile(dir_ / "shot.psd", "never written on a worker, skipped if it were");
  writeFile(dir_ / "maps/shot.depth.exr", "exr");
  writeFile(dir_ / "maps/shot.psd", "only the top-level PSD is skipped");
  writeFile(dir_ / "a.txt", "");
  Result<std::vector<StagedFile>> files = collectStagedFiles(dir_, "shot.psd");
  ASSERT_TRUE(files.ok()) << files.status().message();
  std::vector<std::string> names;
  for (const StagedFile& f : files.value()) names.push_back(f.relativeName);
  EXPECT_EQ(names, (std::vector<std::string>{"a.txt", "maps/shot.depth.exr", "maps/shot.psd", "shot.ids.00008.pgm"}));
  EXPECT_EQ(std::string(files.value()[3].bytes.begin(), files.value()[3].bytes.end()), "P5 ids");
  EXPECT_TRUE(files.value()[0].bytes.empty());
}

TEST_F(StagedFilesTest, LinksAndSpecialFilesAreRefused) {
  writeFile(dir_ / "ok.pgm", "x");
  fs::create_symlink("/etc/passwd", dir_ / "passwd");
  Result<std::vector<StagedFile>> link = collectStagedFiles(dir_, "shot.psd");
  ASSERT_FALSE(link.ok());
  testing_support::expectOneLine(link.status().message(), "staging folder " + dir_.string() + ": 'passwd': a symbolic link",
                                 "regular files");
  fs::remove(dir_ / "passwd");

  fs::create_directories(dir_ / "real");
  fs::create_directory_symlink(dir_ / "real", dir_ / "linked");
  Result<std::vector<StagedFile>> dirLink = collectStagedFiles(dir_, "shot.psd");
  ASSERT_FALSE(dirLink.ok());
  EXPECT_NE(dirLink.status().message().find("'linked': a symbolic link"), std::string::npos);
  fs::remove(dir_ / "linked");

  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  Result<std::vector<StagedFile>> fifo = collectStagedFiles(dir_, "shot.psd");
  ASSERT_FALSE(fifo.ok());
  EXPECT_NE(fifo.status().message().find("'pipe': a pipe"), std::string::npos) << fifo.status().message();
}

TEST_F(StagedFilesTest, CapsAreEnforced) {
  writeFile(dir_ / "a", std::string(10, 'a'));
  writeFile(dir_ / "b", std::string(10, 'b'));
  StagedFileLimits limits;
  limits.maxFileBytes = 9;
  Result<std::vector<StagedFile>> big = collectStagedFiles(dir_, "", limits);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.status().message().find("10 bytes, more than the cap of 9"), std::string::npos) << big.status().message();
  limits = {};
  limits.maxTotalBytes = 15;
  Result<std::vector<StagedFile>> total = collectStagedFiles(dir_, "", limits);
  ASSERT_FALSE(total.ok());
  EXPECT_NE(total.status().message().find("more than 15 bytes of files in all"), std::string::npos);
  limits = {};
  limits.maxFiles = 1;
  Result<std::vector<StagedFile>> count = collectStagedFiles(dir_, "", limits);
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.status().message().find("more than 1 files"), std::string::npos);
}

}  // namespace
}  // namespace slabfarm::worker
