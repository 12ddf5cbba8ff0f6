// The master's key list and rules without a socket (docs/keys.md): AuthorizedKeys parsing (every
// malformed line named file:line, comments and blanks ignored), the roles' rights (mayUse, both
// ways), and which binds count as local for a keyless master (bind_safety.h).
#include "authorized_keys.h"

#include <gtest/gtest.h>

#include "bind_safety.h"
#include "slabfarm/curve_keys.h"

namespace slabfarm::master {
namespace {

std::string freshKey() { return generateCurveKeyPair().value().publicKey; }

TEST(AuthorizedKeys, ReadsRolesKeysAndNamesPastCommentsAndBlanks) {
  const std::string a = freshKey(), b = freshKey(), c = freshKey();
  Result<AuthorizedKeys> keys = AuthorizedKeys::parse(
      "# farm keys\n\nworker " + a + " render-07\n\tclient  " + b + "\talice # laptop\nadmin " + c + " ops\n", "auth");
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  EXPECT_EQ(keys.value().size(), 3u);
  ASSERT_NE(keys.value().find(b), nullptr);
  EXPECT_EQ(keys.value().find(b)->role, PeerRole::kClient);
  EXPECT_EQ(keys.value().find(b)->name, "alice");
  EXPECT_EQ(keys.value().find(a)->role, PeerRole::kWorker);
  EXPECT_EQ(keys.value().find(c)->role, PeerRole::kAdmin);
  EXPECT_EQ(keys.value().find(freshKey()), nullptr);
  // '#' is a Z85 character: inside a key it is no comment.
  std::string hashed = a;
  hashed[0] = '#';
  hashed[7] = '#';
  if (isZ85Key(hashed)) {
    Result<AuthorizedKeys> h = AuthorizedKeys::parse("client " + hashed + " carol # note\n", "auth");
    ASSERT_TRUE(h.ok()) << h.status().message();
    EXPECT_EQ(h.value().find(hashed)->name, "carol");
  }
}

TEST(AuthorizedKeys, AMalformedLineFailsTheFileNamingTheLine) {
  const std::string k = freshKey();
  auto error = [](const std::string& text) { return AuthorizedKeys::parse(text, "auth").status().message(); };
  EXPECT_EQ(error("# x\nworker " + k + "\n"), "auth:2: expected 'ROLE Z85KEY NAME', got 2 fields");
  EXPECT_EQ(error("root " + k + " x\n"), "auth:1: role 'root': must be worker, client or admin");
  EXPECT_EQ(error("client " + k.substr(1) + " x\n"),
            "auth:1: '" + k.substr(1) + "' is not a CURVE public key (40 characters of Z85)");
  EXPECT_EQ(error("client " + std::string(40, '"') + " x\n"),
            "auth:1: '" + std::string(40, '"') + "' is not a CURVE public key (40 characters of Z85)");
  EXPECT_EQ(error("client " + k + " " + std::string(65, 'n') + "\n"), "auth:1: name: 1 to 64 printable bytes without spaces, not starting with #");
  EXPECT_EQ(error("client " + k + " a\nadmin " + k + " b\n"), "auth:2: key of 'b' listed twice");
}

TEST(Roles, WorkersAndClientsStayOnTheirSideAndAdminsMayDoAll) {
  using E = v1::Envelope;
  for (E::BodyCase worker : {E::kHello, E::kWorkRequest, E::kHeartbeat, E::kResult, E::kBundleRequest, E::kBlobRequest}) {
    EXPECT_TRUE(mayUse(PeerRole::kWorker, worker).isOk());
    EXPECT_TRUE(mayUse(PeerRole::kAdmin, worker).isOk());
    EXPECT_FALSE(mayUse(PeerRole::kClient, worker).isOk()) << int(worker);
  }
  for (E::BodyCase client : {E::kBundleOffer, E::kBlobChunk, E::kBundleChunk, E::kSubmit, E::kStatusRequest, E::kWatch,
                             E::kJobCancel, E::kListWorkers}) {
    EXPECT_TRUE(mayUse(PeerRole::kClient, client).isOk());
    EXPECT_TRUE(mayUse(PeerRole::kAdmin, client).isOk());
    EXPECT_FALSE(mayUse(PeerRole::kWorker, client).isOk()) << int(client);
  }
  EXPECT_EQ(mayUse(PeerRole::kClient, E::kHello).message(), "a client key may not register as a worker");
  EXPECT_EQ(mayUse(PeerRole::kWorker, E::kJobCancel).message(), "a worker key may not cancel jobs");
  EXPECT_TRUE(mayUse(PeerRole::kWorker, E::kError).isOk());
}

TEST(BindSafety, OnlyLoopbackIpcAndInprocAreLocal) {
  for (const char* local : {"tcp://127.0.0.1:7450", "tcp://127.1.2.3:0", "tcp://localhost:7450", "tcp://[::1]:7450",
                            "tcp://lo:7450", "ipc:///tmp/farm", "inproc://farm"})
    EXPECT_TRUE(isLocalEndpoint(local)) << local;
  for (const char* network : {"tcp://*:7450", "tcp://0.0.0.0:7450", "tcp://10.213.0.1:7450", "tcp://eth0:7450",
                              "tcp://127.0.0.1.example.com:7450", "tcp://[::]:7450", "udp://127.0.0.1:1"})
    EXPECT_FALSE(isLocalEndpoint(network)) << network;
  std::string warning;
  EXPECT_FALSE(checkBindSafety("tcp://*:7450", false, false, warning).isOk());
  EXPECT_TRUE(checkBindSafety("tcp://*:7450", true, false, warning).isOk());
  EXPECT_TRUE(warning.empty());
  EXPECT_TRUE(checkBindSafety("tcp://*:7450", false, true, warning).isOk());
  EXPECT_NE(warning.find("WITHOUT keys"), std::string::npos);
}

}  // namespace
}  // namespace slabfarm::master
