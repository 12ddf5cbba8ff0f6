// AuthorizedKeys and the roles' rights (authorized_keys.h).
#include "authorized_keys.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "slabfarm/curve_keys.h"

namespace slabfarm::master {
namespace {

constexpr size_t kMaxFileBytes = size_t(4) << 20;  // some 40 000 keys: more is not a key list
constexpr size_t kMaxNameBytes = 64;

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool goodName(const std::string& n) {
  if (n.empty() || n.size() > kMaxNameBytes || n[0] == '#') return false;
  for (unsigned char c : n)
    if (c <= 0x20 || c == 0x7f) return false;
  return true;
}

}  // namespace

const char* peerRoleName(PeerRole r) {
  switch (r) {
    case PeerRole::kWorker: return "worker";
    case PeerRole::kClient: return "client";
    case PeerRole::kAdmin: return "admin";
  }
  return "?";
}

Result<AuthorizedKeys> AuthorizedKeys::parse(std::string_view text, const std::string& source) {
  AuthorizedKeys keys;
  size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    start = end + 1;
    ++number;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    // Z85 has '#' in its alphabet, so a comment is a line whose first word starts with '#' (no
    // role does), or what follows the three fields from a word starting with '#'.
    std::vector<std::string> w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    if (w.size() > 3 && w[3][0] == '#') w.resize(3);
    if (w.size() != 3) return Status::invalidArgument(where + "expected 'ROLE Z85KEY NAME', got " + std::to_string(w.size()) + " fields");
    AuthorizedKey k;
    if (w[0] == "worker") k.role = PeerRole::kWorker;
    else if (w[0] == "client") k.role = PeerRole::kClient;
    else if (w[0] == "admin") k.role = PeerRole::kAdmin;
    else return Status::invalidArgument(where + "role '" + w[0] + "': must be worker, client or admin");
    if (!isZ85Key(w[1])) return Status::invalidArgument(where + "'" + w[1] + "' is not a CURVE public key (40 characters of Z85)");
    if (!goodName(w[2])) return Status::invalidArgument(where + "name: 1 to 64 printable bytes without spaces, not starting with #");
    k.publicKey = w[1];
    k.name = w[2];
    if (keys.byKey_.count(k.publicKey)) return Status::invalidArgument(where + "key of '" + k.name + "' listed twice");
    keys.byKey_[k.publicKey] = std::move(k);
  }
  return keys;
}

Result<AuthorizedKeys> AuthorizedKeys::read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status::ioError(file.string() + ": cannot read: " + std::strerror(errno));
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(size_t(in.gcount()));
  if (text.size() > kMaxFileBytes) return Status::invalidArgument(file.string() + ": over 4 MiB: not a key list");
  return parse(text, file.string());
}

const AuthorizedKey* AuthorizedKeys::find(const std::string& publicKey) const {
  auto it = byKey_.find(publicKey);
  return it == byKey_.end() ? nullptr : &it->second;
}

Status mayUse(PeerRole role, v1::Envelope::BodyCase body) {
  using E = v1::Envelope;
  if (role == PeerRole::kAdmin) return Status::ok();
  auto only = [role](PeerRole needed, const char* why) { return role == needed ? Status::ok() : Status::invalidArgument(why); };
  switch (body) {
    case E::kHello: return only(PeerRole::kWorker, "a client key may not register as a worker");
    case E::kWorkRequest:
    case E::kHeartbeat:
    case E::kResult:
    case E::kBundleRequest:
    case E::kBlobRequest: return only(PeerRole::kWorker, "a client key may not act as a worker");
    case E::kBundleChunk:
    case E::kBundleOffer:
    case E::kBlobChunk:
    case E::kSubmit: return only(PeerRole::kClient, "a worker key may not submit jobs");
    case E::kStatusRequest:
    case E::kWatch:
    case E::kListWorkers: return only(PeerRole::kClient, "a worker key may not list or watch jobs");
    case E::kJobCancel: return only(PeerRole::kClient, "a worker key may not cancel jobs");
    default: return Status::ok();  // errors, and what no master takes (dropped by the dispatch anyway)
  }
}

}  // namespace slabfarm::master
