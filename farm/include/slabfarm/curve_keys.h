// CURVE key pairs and their files (docs/keys.md): what `slabfarm keygen` writes and what the
// master, the workers and the clients read. A key is 32 bytes, kept and passed as its 40
// characters of Z85 (ZeroMQ's text form, what ZMQ_CURVE_*KEY accept).
//   PATH.pub  the public key: one Z85 line; blank lines and `#` comment lines allowed.
//   PATH.key  the secret, mode 0600: `public Z85` and `secret Z85` lines (comments allowed);
//             the public line must be the secret's own (checked at read).
// Errors are one line naming the file and, for a bad line, its number ("alice.key:3: ...").
// Also: CURVE set on a socket, server side (the master) and client side (workers, clients).
// Thread contract: pure functions over files and their arguments; thread-safe.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <zmq.hpp>

#include "slabfarm/status.h"

namespace slabfarm {

inline constexpr std::size_t kZ85KeyChars = 40;

struct CurveKeyPair {
  std::string publicKey;  // Z85
  std::string secretKey;  // Z85
};

// The keys a peer that connects to a master needs; empty: plain (no CURVE).
struct CurveClientKeys {
  CurveKeyPair own;
  std::string masterPublicKey;  // Z85
  bool enabled() const { return !masterPublicKey.empty(); }
};

bool isZ85Key(std::string_view text);  // 40 characters of the Z85 alphabet that decode
Result<CurveKeyPair> generateCurveKeyPair();
// PATH.pub and PATH.key; refuses to replace either (an existing key may be in use). `comment`
// goes on a `#` line of both.
Status writeCurveKeyFiles(const std::filesystem::path& base, const CurveKeyPair& keys, const std::string& comment);
Result<std::string> readCurvePublicKeyFile(const std::filesystem::path& file);
Result<CurveKeyPair> readCurveSecretKeyFile(const std::filesystem::path& file);
// Both files or neither (empty paths: plain); one without the other is an error naming it.
Result<CurveClientKeys> readCurveClientKeys(const std::filesystem::path& keyFile,
                                            const std::filesystem::path& masterKeyFile);

// Before bind/connect. The server side: ZMQ_CURVE_SERVER with its secret, ZAP domain "slabfarm".
Status setCurveServer(zmq::socket_ref socket, const CurveKeyPair& keys);
// The client side: its own pair and the master's public key; nothing when !keys.enabled().
Status setCurveClient(zmq::socket_ref socket, const CurveClientKeys& keys);

}  // namespace slabfarm
