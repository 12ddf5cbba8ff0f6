// Thumbnails' paths and the strict parse of their URLs (thumbnail_spool.h): what the HTTP
// side serves as /thumbs/JOB/FRAME.png, and every path trick refused.
#include "thumbnail_spool.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <vector>

namespace slabfarm::master {
namespace {

TEST(ThumbnailSpool, LivesInTheSpoolByJobAndFrame) {
  EXPECT_EQ(thumbnailPath("/var/spool", "j12", 7), std::filesystem::path("/var/spool/thumbs/j12/7.png"));
  EXPECT_EQ(thumbnailPath("/s", "j1", -3), std::filesystem::path("/s/thumbs/j1/-3.png"));
  EXPECT_EQ(thumbnailFolder("/s"), std::filesystem::path("/s/thumbs"));
}

TEST(ThumbnailSpool, TheUrlIsRelativeAndParsesBackToThePath) {
  EXPECT_EQ(thumbnailUrl("j3", 12), "thumbs/j3/12.png");
  EXPECT_EQ(thumbnailUrl("../x", 1), "");  // never a link the route would refuse
  for (int32_t frame : {0, 1, 12, -5, 2147483647, -2147483647 - 1}) {
    Result<std::filesystem::path> p = thumbnailPathForUrl("/s", "/" + thumbnailUrl("j3", frame));
    ASSERT_TRUE(p.ok()) << frame << ": " << p.status().message();
    EXPECT_EQ(p.value(), thumbnailPath("/s", "j3", frame));
  }
}

TEST(ThumbnailSpool, RefusesEveryOtherPath) {
  for (const char* bad : {"/thumbs/j1/../../journal.sqlite", "/thumbs/../j1/1.png", "/thumbs/j1/1.png/",
                          "/thumbs/j1/01.png", "/thumbs/j1/-0.png", "/thumbs/j1/+1.png", "/thumbs/j1/1.PNG",
                          "/thumbs/j1/1.png.tmp", "/thumbs/j1/.png", "/thumbs/j1/1", "/thumbs/j01/1.png",
                          "/thumbs/J1/1.png", "/thumbs/j/1.png", "/thumbs//1.png", "/thumbs/j1//1.png",
                          "/thumbs/j1/a/1.png", "/thumbs/j1", "/thumbs/", "/thumb/j1/1.png", "thumbs/j1/1.png",
                          "/thumbs/j1/2147483648.png", "/thumbs/j1/-2147483649.png", "/thumbs/j1/1%2e.png",
                          "/thumbs/j1/1 .png", "/thumbs/j1\\1.png", "/thumbs/j99999999999999999999/1.png", ""}) {
    Result<std::filesystem::path> p = thumbnailPathForUrl("/s", bad);
    EXPECT_FALSE(p.ok()) << bad << " -> " << (p.ok() ? p.value().string() : "");
    if (!p.ok()) {
      EXPECT_EQ(p.status().message().rfind("thumbnail '", 0), 0u) << p.status().message();
    }
  }
  std::string nul = "/thumbs/j1/1.png";
  nul.insert(12, 1, '\0');
  EXPECT_FALSE(thumbnailPathForUrl("/s", nul).ok());
}

TEST(ThumbnailSpool, ALongPathIsCutShortInTheMessage) {
  const std::string path = "/thumbs/" + std::string(5000, 'a');
  Result<std::filesystem::path> p = thumbnailPathForUrl("/s", path);
  ASSERT_FALSE(p.ok());
  EXPECT_LT(p.status().message().size(), 200u);
}

TEST(ThumbnailSpool, OnlyTheJournaledJobsKeepTheirThumbnails) {
  namespace fs = std::filesystem;
  const fs::path spool = fs::temp_directory_path() / ("thumbnail_spool_test_" + std::to_string(::getpid()));
  fs::remove_all(spool);
  for (const char* job : {"j1", "j2", "j3"}) {
    fs::create_directories(thumbnailPath(spool, job, 0).parent_path());
    std::ofstream(thumbnailPath(spool, job, 0)) << "png";
  }
  std::ofstream(thumbnailFolder(spool) / "stray.tmp") << "x";
  std::vector<std::string> lines;
  removeThumbnailsExcept(spool, {"j2", "j9"}, [&](const std::string& l) { lines.push_back(l); });
  EXPECT_FALSE(fs::exists(thumbnailFolder(spool) / "j1"));
  EXPECT_TRUE(fs::exists(thumbnailPath(spool, "j2", 0)));
  EXPECT_FALSE(fs::exists(thumbnailFolder(spool) / "j3"));
  EXPECT_FALSE(fs::exists(thumbnailFolder(spool) / "stray.tmp"));
  EXPECT_EQ(lines.size(), 3u);
  // No thumbnails folder yet: nothing to do, nothing said.
  lines.clear();
  removeThumbnailsExcept(spool / "none", {}, [&](const std::string& l) { lines.push_back(l); });
  EXPECT_TRUE(lines.empty());
  fs::remove_all(spool);
}

TEST(ThumbnailSpool, ARequestReadsTheFileItNamesAndNothingElse) {
  namespace fs = std::filesystem;
  const fs::path spool = fs::temp_directory_path() / ("thumbnail_read_test_" + std::to_string(::getpid()));
  fs::remove_all(spool);
  fs::create_directories(thumbnailPath(spool, "j4", 0).parent_path());
  std::ofstream(thumbnailPath(spool, "j4", 2), std::ios::binary) << std::string("\x89PNG\r\n\x1a\n rest", 13);
  Result<std::string> png = readThumbnailForUrl(spool, "/thumbs/j4/2.png");
  ASSERT_TRUE(png.ok()) << png.status().message();
  EXPECT_EQ(png.value(), std::string("\x89PNG\r\n\x1a\n rest", 13));

  EXPECT_FALSE(readThumbnailForUrl(spool, "/thumbs/j4/../../x.png").ok());
  Result<std::string> missing = readThumbnailForUrl(spool, "/thumbs/j4/3.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("3.png"), std::string::npos) << missing.status().message();
  // A link in a thumbnail's place is not followed, a folder is not read.
  std::ofstream(spool / "secret") << "journal";
  fs::create_symlink(spool / "secret", thumbnailPath(spool, "j4", 5));
  EXPECT_FALSE(readThumbnailForUrl(spool, "/thumbs/j4/5.png").ok());
  fs::create_directories(thumbnailPath(spool, "j4", 6));
  EXPECT_FALSE(readThumbnailForUrl(spool, "/thumbs/j4/6.png").ok());
  // Over the limit: refused from its size, before reading.
  fs::resize_file(thumbnailPath(spool, "j4", 2), kMaxThumbnailBytes + 1);
  Result<std::string> big = readThumbnailForUrl(spool, "/thumbs/j4/2.png");
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.status().message().find("over the thumbnails' limit"), std::string::npos) << big.status().message();
  fs::remove_all(spool);
}

}  // namespace
}  // namespace slabfarm::master
