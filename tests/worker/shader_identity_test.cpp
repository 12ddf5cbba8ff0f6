// SHA-256 (a known vector, hex round trip, files, the stream) and shader identities over
// folders holding two copies of a shader: the first folder wins as in the loader, and
// checkShaders names a missing or different shader in one line.
#include "shader_inventory.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>

#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::readFile;
using testing_support::writeFile;

std::span<const uint8_t> bytesOf(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST(Sha256Test, KnownVectorHexAndStream) {
  const Sha256 abc = sha256Of(bytesOf("abc"));  // FIPS 180-2, appendix B.1
  EXPECT_EQ(toHex(abc), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(shortHex(abc), "ba7816bf");
  EXPECT_EQ(sha256FromHex(toHex(abc)), abc);
  EXPECT_EQ(sha256FromHex("BA7816BF8F01CFEA414140DE5DAE2223B00361A396177A9CB410FF61F20015AD"), abc);
  EXPECT_FALSE(sha256FromHex(toHex(abc).substr(1)));
  EXPECT_FALSE(sha256FromHex("zz" + toHex(abc).substr(2)));
  EXPECT_EQ(sha256FromBytes(std::string(reinterpret_cast<const char*>(abc.data()), 32)), abc);
  EXPECT_FALSE(sha256FromBytes("short"));
  Sha256Stream stream;
  stream.update("a", 1);
  stream.update(bytesOf("bc"));
  EXPECT_EQ(stream.finish(), abc);
}

TEST(Sha256Test, FileDigestAndMissingFile) {
  const fs::path file = fs::temp_directory_path() / ("slabfarm_sha_" + std::to_string(::getpid()));
  const std::string big(3 << 20, 'x');  // more than one read buffer
  writeFile(file, big);
  Result<Sha256> d = sha256OfFile(file);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value(), sha256Of(bytesOf(big)));
  fs::remove(file);
  Result<Sha256> missing = sha256OfFile(file);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message().rfind(file.string() + ": cannot open", 0), 0u) << missing.status().message();
}

class ShaderIdentityTest : public testing_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ::unsetenv("SLABFARM_SHADER_PATH");  // only the folders the test names
    builtIn_ = ShaderSearchPath::defaultBuiltInDirectory();
    idfile_ = readFile(builtIn_ + "/idfile.so");
    ASSERT_FALSE(idfile_.empty()) << "the bundled shaders are built into " << builtIn_;
  }
  std::string builtIn_, idfile_;
};

TEST_F(ShaderIdentityTest, FirstFolderWinsPerName) {
  // "first" holds idfile.so as built and a glow.so; "second" another idfile.so (one byte more)
  // and depth.so; a folder named like a shader and a non-.so file are ignored.
  writeFile(dir_ / "first/idfile.so", idfile_);
  writeFile(dir_ / "first/glow.so", "glow bytes");
  writeFile(dir_ / "first/README.txt", "not a shader");
  fs::create_directories(dir_ / "first/folder.so");
  writeFile(dir_ / "second/idfile.so", idfile_ + "!");
  writeFile(dir_ / "second/depth.so", "depth bytes");
  ShaderSearchPath path;
  path.directories = {(dir_ / "first").string(), (dir_ / "missing").string(), (dir_ / "second").string()};
  path.builtInDirectory.clear();
  Result<std::vector<ShaderIdentity>> ids = shaderIdentities(path);
  ASSERT_TRUE(ids.ok()) << ids.status().message();
  ASSERT_EQ(ids.value().size(), 3u);
  EXPECT_EQ(ids.value()[0].name, "depth");
  EXPECT_EQ(ids.value()[0].file, (dir_ / "second/depth.so").string());
  EXPECT_EQ(ids.value()[1].name, "glow");
  EXPECT_EQ(ids.value()[1].sha256, sha256Of(bytesOf("glow bytes")));
  EXPECT_EQ(ids.value()[2].name, "idfile");
  EXPECT_EQ(ids.value()[2].file, (dir_ / "first/idfile.so").string());
  EXPECT_EQ(ids.value()[2].sha256, sha256Of(bytesOf(idfile_)));

  // The same order the loader uses: reversing the folders makes the other copy win.
  std::swap(path.directories.front(), path.directories.back());
  Result<std::vector<ShaderIdentity>> reversed = shaderIdentities(path);
  ASSERT_TRUE(reversed.ok());
  EXPECT_EQ(reversed.value()[2].sha256, sha256Of(bytesOf(idfile_ + "!")));
}

TEST_F(ShaderIdentityTest, BuiltInFolderComesLastAndHoldsTheBundledShaders) {
  writeFile(dir_ / "mine/idfile.so", idfile_ + "mine");
  ShaderSearchPath path;
  path.directories = {(dir_ / "mine").string()};
  Result<std::vector<ShaderIdentity>> ids = shaderIdentities(path);
  ASSERT_TRUE(ids.ok()) << ids.status().message();
  std::vector<std::string> names;
  for (const ShaderIdentity& s : ids.value()) names.push_back(s.name);
  for (const char* bundled : {"depth", "glow", "idfile", "standard"})
    EXPECT_NE(std::find(names.begin(), names.end(), bundled), names.end()) << bundled;
  for (const ShaderIdentity& s : ids.value())
    if (s.name == "idfile") {
      EXPECT_EQ(s.file, (dir_ / "mine/idfile.so").string());
    }
}

TEST(CheckShadersTest, MissingAndDifferentShadersAreNamed) {
  const Sha256 a = sha256Of(bytesOf("a")), b = sha256Of(bytesOf("b"));
  const std::vector<ShaderIdentity> available = {{"glow", a, "/w/glow.so"}, {"idfile", b, "/w/idfile.so"}};
  EXPECT_TRUE(checkShaders({}, available).isOk());
  EXPECT_TRUE(checkShaders({{"glow", a, ""}, {"idfile", b, ""}}, available).isOk());
  const Status missing = checkShaders({{"glow", a, ""}, {"depth", a, ""}}, available);
  EXPECT_EQ(missing.message(), "shader 'depth': this worker has no depth.so");
  const Status differs = checkShaders({{"glow", b, ""}}, available);
  EXPECT_EQ(differs.message(), "shader 'glow': this worker's glow.so differs (sha256 " + shortHex(b) + ".. vs " +
                                   shortHex(a) + "..)");
  EXPECT_EQ(differs.code(), StatusCode::kUnsupported);
}

}  // namespace
}  // namespace slabfarm::worker
