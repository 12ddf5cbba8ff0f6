// Thumbnails' paths and the strict parse of their URLs (frame_thumbnail_path.h): what the HTTP
// side serves as /thumbs/JOB/FRAME.png, and every path trick refused.
#include "frame_thumbnail_path.h"

#include <gtest/gtest.h>

namespace slabfarm::master {
namespace {

TEST(FrameThumbnailPath, LivesInTheSpoolByJobAndFrame) {
  EXPECT_EQ(thumbnailPath("/var/spool", "j12", 7), std::filesystem::path("/var/spool/thumbs/j12/7.png"));
  EXPECT_EQ(thumbnailPath("/s", "j1", -3), std::filesystem::path("/s/thumbs/j1/-3.png"));
  EXPECT_EQ(thumbnailFolder("/s"), std::filesystem::path("/s/thumbs"));
}

TEST(FrameThumbnailPath, TheUrlIsRelativeAndParsesBackToThePath) {
  EXPECT_EQ(thumbnailUrl("j3", 12), "thumbs/j3/12.png");
  EXPECT_EQ(thumbnailUrl("../x", 1), "");  // never a link the route would refuse
  for (int32_t frame : {0, 1, 12, -5, 2147483647, -2147483647 - 1}) {
    Result<std::filesystem::path> p = thumbnailPathForUrl("/s", "/" + thumbnailUrl("j3", frame));
    ASSERT_TRUE(p.ok()) << frame << ": " << p.status().message();
    EXPECT_EQ(p.value(), thumbnailPath("/s", "j3", frame));
  }
}

TEST(FrameThumbnailPath, RefusesEveryOtherPath) {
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

TEST(FrameThumbnailPath, ALongPathIsCutShortInTheMessage) {
  const std::string path = "/thumbs/" + std::string(5000, 'a');
  Result<std::filesystem::path> p = thumbnailPathForUrl("/s", path);
  ASSERT_FALSE(p.ok());
  EXPECT_LT(p.status().message().size(), 200u);
}

}  // namespace
}  // namespace slabfarm::master
