// OutputRoots (output_root.h): a job's output pattern resolved beneath the master's roots —
// relative and absolute patterns, the refusals ('..', outside every root, a symlink leading out,
// a symlink as a frame's file) naming the component, both ways of opening beneath a root, and
// the folder held open: a symlink swapped in afterwards does not redirect a file created
// through it.
#include "output_root.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "running_master.h"
#include "slabfarm/atomic_file.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

struct Roots {
  fs::path dir, root, outside;
  explicit Roots(const std::string& name) : dir(scratch("roots_" + name)), root(dir / "root"), outside(dir / "outside") {
    fs::create_directories(root / "renders");
    fs::create_directories(outside);
  }
  OutputRoots open(BeneathOpen how = BeneathOpen::kOpenat2) const {
    Result<OutputRoots> r = OutputRoots::open({root, dir / "second"}, how);
    EXPECT_TRUE(r.ok()) << r.status().message();
    return std::move(r).value();
  }
  bool outsideEmpty() const { return fs::is_empty(outside); }
};

std::string refusal(const OutputRoots& roots, const std::string& pattern, int32_t last = 0) {
  Result<ResolvedOutput> r = roots.resolve(pattern, 0, last);
  return r.ok() ? "accepted: " + r.value().pattern() : r.status().message();
}

class OutputRootsBothWays : public testing::TestWithParam<BeneathOpen> {};

TEST_P(OutputRootsBothWays, ResolvesRelativeAndAbsolutePatternsBeneathTheirRoot) {
  const Roots t("resolve" + std::to_string(int(GetParam())));
  const OutputRoots roots = t.open(GetParam());
  Result<ResolvedOutput> relative = roots.resolve("renders/shot_####.psd", 1, 3);
  ASSERT_TRUE(relative.ok()) << relative.status().message();
  EXPECT_EQ(relative.value().pattern(), (fs::canonical(t.root) / "renders" / "shot_####.psd").string());
  EXPECT_EQ(relative.value().filePattern, "shot_####.psd");
  Result<ResolvedOutput> plain = roots.resolve("./a.psd", 0, 0);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_EQ(plain.value().pattern(), (fs::canonical(t.root) / "a.psd").string());
  // Absolute under the second root (created by open()).
  Result<ResolvedOutput> second = roots.resolve((t.dir / "second" / "b.psd").string(), 0, 0);
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second.value().pattern(), (fs::canonical(t.dir / "second") / "b.psd").string());
  // A root reached through a symlink matches as given and as its real path.
  fs::create_directory_symlink(t.root, t.dir / "alias");
  Result<OutputRoots> aliased = OutputRoots::open({t.dir / "alias"}, GetParam());
  ASSERT_TRUE(aliased.ok());
  EXPECT_TRUE(aliased.value().resolve((t.dir / "alias" / "renders" / "c.psd").string(), 0, 0).ok());
  EXPECT_TRUE(aliased.value().resolve((fs::canonical(t.root) / "renders" / "c.psd").string(), 0, 0).ok());
}

TEST_P(OutputRootsBothWays, RefusesPathsLeadingOutNamingTheComponent) {
  const Roots t("refuse" + std::to_string(int(GetParam())));
  const OutputRoots roots = t.open(GetParam());
  const std::string outsideFile = (t.outside / "x.psd").string();
  EXPECT_EQ(refusal(roots, outsideFile),
            "output '" + outsideFile + "': not under an output root of the master (" + fs::canonical(t.root).string() +
                ", " + fs::canonical(t.dir / "second").string() + ")");
  EXPECT_EQ(refusal(roots, "renders/../../outside/x.psd"),
            "output 'renders/../../outside/x.psd': '..' is not allowed (outputs stay under the master's output roots)");
  const std::string dotdot = (t.root / ".." / "outside" / "x.psd").string();
  EXPECT_EQ(refusal(roots, dotdot), "output '" + dotdot + "': '..' is not allowed (outputs stay under the master's output roots)");
  EXPECT_EQ(refusal(roots, "missing/x.psd"),
            "output 'missing/x.psd': folder " + (fs::canonical(t.root) / "missing").string() + " does not exist");
  EXPECT_EQ(refusal(roots, "renders/"), "output 'renders/': names a folder, not a file");
  // A symlink component leading out of the root.
  fs::create_directory_symlink(t.outside, t.root / "renders" / "link");
  const std::string why = GetParam() == BeneathOpen::kOpenat2
                              ? "leads out of the output root (a symlink or '..')"
                              : "is a symlink (refused: openat2 is not available, so no symlink is followed)";
  EXPECT_EQ(refusal(roots, "renders/link/x.psd"),
            "output 'renders/link/x.psd': folder " + (fs::canonical(t.root) / "renders" / "link").string() + " " + why);
  EXPECT_EQ(refusal(roots, (t.root / "renders" / "link" / "x.psd").string()).find("accepted"), std::string::npos);
  // A symlink as the file itself (of one frame of three).
  fs::create_symlink(t.outside / "y.psd", t.root / "renders" / "shot_0002.psd");
  EXPECT_EQ(refusal(roots, "renders/shot_####.psd", 3),
            "output 'renders/shot_####.psd': file " + (fs::canonical(t.root) / "renders" / "shot_0002.psd").string() +
                " is a symlink");
  fs::create_directory(t.root / "renders" / "dir.psd");
  EXPECT_EQ(refusal(roots, "renders/dir.psd"),
            "output 'renders/dir.psd': file " + (fs::canonical(t.root) / "renders" / "dir.psd").string() +
                " is not a regular file");
  EXPECT_TRUE(t.outsideEmpty());
}

INSTANTIATE_TEST_SUITE_P(OutputRoots, OutputRootsBothWays,
                         testing::Values(BeneathOpen::kOpenat2, BeneathOpen::kNoFollowWalk));

// openat2 follows a symlink that stays beneath the root; the walk (no openat2) refuses it.
TEST(OutputRoots, ASymlinkInsideTheRootIsFollowedOnlyByOpenat2) {
  const Roots t("inside");
  fs::create_directory_symlink("renders", t.root / "latest");
  EXPECT_TRUE(t.open(BeneathOpen::kOpenat2).resolve("latest/a.psd", 0, 0).ok());
  EXPECT_FALSE(t.open(BeneathOpen::kNoFollowWalk).resolve("latest/a.psd", 0, 0).ok());
}

// The resolved folder is held open: after the folder is moved away and a symlink to outside
// put in its place, a file created through it lands in the moved folder, and the temporary's
// rename replaces a symlink with the target's name instead of following it.
TEST(OutputRoots, AFolderSwappedForASymlinkAfterTheResolveRedirectsNothing) {
  const Roots t("swap");
  const OutputRoots roots = t.open();
  Result<ResolvedOutput> r = roots.resolve("renders/a.psd", 0, 0);
  ASSERT_TRUE(r.ok()) << r.status().message();
  fs::rename(t.root / "renders", t.root / "moved");
  fs::create_directory_symlink(t.outside, t.root / "renders");
  fs::create_symlink(t.outside / "b.psd", t.root / "moved" / "b.psd");
  for (const std::string name : {"a.psd", "b.psd"}) {
    Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(OutputTarget(*r.value().folder, name));
    ASSERT_TRUE(file.ok()) << file.status().message();
    file.value()->write("bytes", 5);
    ASSERT_TRUE(file.value()->commit().isOk());
  }
  EXPECT_EQ(readFile(t.root / "moved" / "a.psd"), "bytes");
  EXPECT_FALSE(fs::is_symlink(t.root / "moved" / "b.psd"));
  EXPECT_EQ(readFile(t.root / "moved" / "b.psd"), "bytes");
  EXPECT_TRUE(t.outsideEmpty());
}

TEST(OutputRoots, RefusesNoRootsAndNamesARootItCannotCreate) {
  EXPECT_EQ(OutputRoots::open({}).status().message(), "master: no output root");
  const Roots t("bad");
  std::ofstream(t.dir / "file") << "x";
  Result<OutputRoots> r = OutputRoots::open({t.dir / "file" / "sub"});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("--output-root " + (t.dir / "file" / "sub").string() + ": cannot create: ", 0), 0u)
      << r.status().message();
}

}  // namespace
}  // namespace slabfarm::master
