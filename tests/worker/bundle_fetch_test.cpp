// BundleFetch: chunk requests within the window, in offset order, the next one as each arrives;
// a request unanswered for the timeout asked again, and failing the fetch after maxAsks; chunks
// not asked for ignored; chunks contradicting the bundle refused; the bytes assembled.
#include "bundle_fetch.h"

#include <gtest/gtest.h>

namespace slabfarm::worker {
namespace {

using Clock = BundleFetch::Clock;
using std::chrono::milliseconds;

std::vector<uint8_t> pattern(size_t n) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = uint8_t(i * 31 + 7);
  return v;
}

std::span<const uint8_t> part(const std::vector<uint8_t>& v, const ChunkRequest& r) {
  return std::span<const uint8_t>(v.data() + r.offset, r.length);
}

TEST(BundleFetch, KeepsTheWindowFullAndAssemblesTheBytes) {
  const std::vector<uint8_t> bundle = pattern(10 * 100 + 5);  // ten chunks of 100 and one of 5
  const Sha256 hash = sha256Of(bundle);
  BundleFetchOptions o;
  o.chunkBytes = 100;
  o.window = 4;
  Result<BundleFetch> started = BundleFetch::start(hash, bundle.size(), {}, o);
  ASSERT_TRUE(started.ok()) << started.status().message();
  BundleFetch f = std::move(started).value();
  const Clock::time_point t0 = Clock::now();
  Result<std::vector<ChunkRequest>> first = f.requests(t0, milliseconds(1000));
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first.value().size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(first.value()[i].offset, i * 100);
    EXPECT_EQ(first.value()[i].length, 100u);
  }
  // Nothing more while the window is full.
  EXPECT_TRUE(f.requests(t0, milliseconds(1000)).value().empty());

  // Answers in any order; each frees one place.
  std::vector<ChunkRequest> open = first.value();
  size_t asked = 4;
  while (!open.empty()) {
    const ChunkRequest r = open.back();
    open.pop_back();
    Result<bool> accepted = f.accept(r.offset, bundle.size(), part(bundle, r));
    ASSERT_TRUE(accepted.ok()) << accepted.status().message();
    EXPECT_TRUE(accepted.value());
    Result<std::vector<ChunkRequest>> more = f.requests(t0, milliseconds(1000));
    ASSERT_TRUE(more.ok());
    for (const ChunkRequest& n : more.value()) {
      open.push_back(n);
      ++asked;
    }
    EXPECT_LE(open.size(), 4u);
  }
  EXPECT_EQ(asked, 11u);
  ASSERT_TRUE(f.complete());
  EXPECT_EQ(f.received(), bundle.size());
  EXPECT_EQ(f.take(), bundle);
}

TEST(BundleFetch, AsksAgainAfterTheTimeoutAndGivesUpAfterMaxAsks) {
  const std::vector<uint8_t> bundle = pattern(150);
  BundleFetchOptions o;
  o.chunkBytes = 100;
  o.maxAsks = 3;
  BundleFetch f = BundleFetch::start(sha256Of(bundle), bundle.size(), {}, o).value();
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(f.requests(t0, milliseconds(100)).value().size(), 2u);
  EXPECT_TRUE(f.requests(t0 + milliseconds(99), milliseconds(100)).value().empty());
  // The second chunk arrives; the first is asked for again, twice, then the fetch fails.
  ASSERT_TRUE(f.accept(100, bundle.size(), std::span<const uint8_t>(bundle.data() + 100, 50)).value());
  Result<std::vector<ChunkRequest>> again = f.requests(t0 + milliseconds(100), milliseconds(100));
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again.value().size(), 1u);
  EXPECT_EQ(again.value()[0].offset, 0u);
  EXPECT_EQ(f.requests(t0 + milliseconds(200), milliseconds(100)).value().size(), 1u);
  Result<std::vector<ChunkRequest>> givenUp = f.requests(t0 + milliseconds(300), milliseconds(100));
  ASSERT_FALSE(givenUp.ok());
  EXPECT_EQ(givenUp.status().message(),
            "bundle " + shortHex(sha256Of(bundle)) + "..: no answer for the chunk at offset 0 after 3 requests");
}

TEST(BundleFetch, IgnoresChunksNotAskedForAndRefusesContradictions) {
  const std::vector<uint8_t> bundle = pattern(250);
  BundleFetchOptions o;
  o.chunkBytes = 100;
  o.window = 2;
  BundleFetch f = BundleFetch::start(sha256Of(bundle), bundle.size(), {}, o).value();
  const std::string where = "bundle " + shortHex(sha256Of(bundle)) + "..: ";
  ASSERT_EQ(f.requests(Clock::now(), milliseconds(100)).value().size(), 2u);
  // Offset 200 was not asked for yet; 50 is no chunk's start.
  EXPECT_FALSE(f.accept(200, bundle.size(), std::span<const uint8_t>(bundle.data() + 200, 50)).value());
  EXPECT_FALSE(f.accept(50, bundle.size(), std::span<const uint8_t>(bundle.data() + 50, 100)).value());
  // Answered once: a second answer (a re-asked request answered late) is ignored.
  ASSERT_TRUE(f.accept(0, bundle.size(), std::span<const uint8_t>(bundle.data(), 100)).value());
  EXPECT_FALSE(f.accept(0, bundle.size(), std::span<const uint8_t>(bundle.data(), 100)).value());
  EXPECT_EQ(f.received(), 100u);

  Result<bool> total = f.accept(100, 999, std::span<const uint8_t>(bundle.data() + 100, 100));
  ASSERT_FALSE(total.ok());
  EXPECT_EQ(total.status().message(), where + "the master's chunk says 999 bytes in all, the assignment 250");
  Result<bool> shortChunk = f.accept(100, bundle.size(), std::span<const uint8_t>(bundle.data() + 100, 99));
  ASSERT_FALSE(shortChunk.ok());
  EXPECT_EQ(shortChunk.status().message(), where + "chunk at offset 100 has 99 bytes, 100 asked");
}

TEST(BundleFetch, RefusesSizesOutsideTheLimits) {
  const Sha256 hash = sha256Of(pattern(1));
  BundleLimits limits;
  limits.maxBytes = 1000;
  EXPECT_EQ(BundleFetch::start(hash, 0, limits).status().message(), "bundle " + shortHex(hash) + "..: size 0");
  EXPECT_EQ(BundleFetch::start(hash, 1001, limits).status().message(),
            "bundle " + shortHex(hash) + "..: 1001 bytes, more than the cap of 1000");
  EXPECT_TRUE(BundleFetch::start(hash, 1000, limits).ok());
}

}  // namespace
}  // namespace slabfarm::worker
