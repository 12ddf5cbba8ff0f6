// CURVE key pairs and their files (curve_keys.h).
#include "slabfarm/curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "slabfarm/text.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

struct KeyLine {
  int number = 0;
  std::string text;
};

// The file's lines that are neither blank nor `#` comments, trimmed.
Result<std::vector<KeyLine>> contentLines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Status::ioError(file.string() + ": cannot read: " + std::strerror(errno));
  std::vector<KeyLine> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.size() > 4096) return Status::invalidArgument(file.string() + ":" + std::to_string(number) + ": line too long");
    const size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const size_t e = line.find_last_not_of(" \t\r");
    std::string text = line.substr(b, e - b + 1);
    // '#' is a Z85 character: a line that is a whole key is never a comment.
    if (text[0] == '#' && !isZ85Key(text)) continue;
    out.push_back({number, std::move(text)});
  }
  return out;
}

Status badLine(const fs::path& file, int number, const std::string& why) {
  return Status::invalidArgument(file.string() + ":" + std::to_string(number) + ": " + why);
}

Result<std::string> publicOf(const std::string& secretZ85) {
  char pub[kZ85KeyChars + 1];
  if (zmq_curve_public(pub, secretZ85.c_str()) != 0)
    return Status::invalidArgument(std::string("cannot derive the public key: ") + zmq_strerror(zmq_errno()));
  return std::string(pub, kZ85KeyChars);
}

Status writeExclusive(const fs::path& file, const std::string& text, mode_t mode) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) return Status::ioError(file.string() + ": cannot create: " + std::strerror(errno));
  // The umask may have taken bits away, never added any; fchmod makes the mode exact.
  bool ok = ::fchmod(fd, mode) == 0;
  size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ok = false;
    else done += size_t(n);
  }
  ok = ::fsync(fd) == 0 && ok;
  const int saved = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(file.c_str());
    return Status::ioError(file.string() + ": cannot write: " + std::strerror(saved));
  }
  return Status::ok();
}

}  // namespace

bool isZ85Key(std::string_view text) {
  if (text.size() != kZ85KeyChars) return false;
  const std::string z(text);
  uint8_t raw[32];
  return zmq_z85_decode(raw, z.c_str()) != nullptr;
}

Result<CurveKeyPair> generateCurveKeyPair() {
  char pub[kZ85KeyChars + 1], sec[kZ85KeyChars + 1];
  if (zmq_curve_keypair(pub, sec) != 0)
    return Status::unsupported(std::string("keygen: this libzmq has no CURVE: ") + zmq_strerror(zmq_errno()));
  return CurveKeyPair{std::string(pub, kZ85KeyChars), std::string(sec, kZ85KeyChars)};
}

Status writeCurveKeyFiles(const fs::path& base, const CurveKeyPair& keys, const std::string& comment) {
  const fs::path pub = base.string() + ".pub", sec = base.string() + ".key";
  std::error_code ec;
  for (const fs::path& f : {pub, sec})
    if (fs::exists(fs::symlink_status(f, ec)))
      return Status::invalidArgument(f.string() + ": exists: keygen never replaces a key (remove it first)");
  const std::string note = comment.empty() ? "" : "# " + firstLine(comment) + "\n";
  if (Status st = writeExclusive(sec,
                                 "# slabfarm CURVE secret key: keep it private (mode 600)\n" + note + "public " +
                                     keys.publicKey + "\nsecret " + keys.secretKey + "\n",
                                 0600);
      !st.isOk())
    return st;
  if (Status st = writeExclusive(pub, "# slabfarm CURVE public key\n" + note + keys.publicKey + "\n", 0644); !st.isOk()) {
    fs::remove(sec, ec);
    return st;
  }
  return Status::ok();
}

Result<std::string> readCurvePublicKeyFile(const fs::path& file) {
  Result<std::vector<KeyLine>> lines = contentLines(file);
  if (!lines.ok()) return lines.status();
  if (lines.value().empty()) return Status::invalidArgument(file.string() + ": no key (a 40-character Z85 line)");
  const KeyLine& l = lines.value()[0];
  if (lines.value().size() > 1) return badLine(file, lines.value()[1].number, "one key per .pub file");
  // A secret file given where a public one is expected: say so rather than "not Z85".
  if (l.text.rfind("public ", 0) == 0 || l.text.rfind("secret ", 0) == 0)
    return badLine(file, l.number, "this is a secret key file (.key); give the .pub file");
  if (!isZ85Key(l.text)) return badLine(file, l.number, "not a CURVE public key (40 characters of Z85)");
  return l.text;
}

Result<CurveKeyPair> readCurveSecretKeyFile(const fs::path& file) {
  Result<std::vector<KeyLine>> lines = contentLines(file);
  if (!lines.ok()) return lines.status();
  CurveKeyPair keys;
  int publicLine = 0;
  for (const KeyLine& l : lines.value()) {
    const size_t space = l.text.find_first_of(" \t");
    const std::string name = l.text.substr(0, space);
    const std::string value = space == std::string::npos ? "" : l.text.substr(l.text.find_first_not_of(" \t", space));
    std::string* slot = name == "public" ? &keys.publicKey : name == "secret" ? &keys.secretKey : nullptr;
    if (!slot) return badLine(file, l.number, "expected 'public KEY' or 'secret KEY' (is this a .pub file?)");
    if (!slot->empty()) return badLine(file, l.number, name + " given twice");
    if (!isZ85Key(value)) return badLine(file, l.number, name + ": not a CURVE key (40 characters of Z85)");
    *slot = value;
    if (slot == &keys.publicKey) publicLine = l.number;
  }
  if (keys.secretKey.empty()) return Status::invalidArgument(file.string() + ": no 'secret KEY' line");
  Result<std::string> derived = publicOf(keys.secretKey);
  if (!derived.ok()) return derived.status().withContext(file.string());
  if (keys.publicKey.empty()) keys.publicKey = derived.value();
  else if (keys.publicKey != derived.value())
    return badLine(file, publicLine, "the public key is not the secret key's own");
  return keys;
}

Result<CurveClientKeys> readCurveClientKeys(const fs::path& keyFile, const fs::path& masterKeyFile) {
  if (keyFile.empty() && masterKeyFile.empty()) return CurveClientKeys{};
  if (keyFile.empty())
    return Status::invalidArgument("--master-key " + masterKeyFile.string() + " needs --key (this peer's own key pair)");
  if (masterKeyFile.empty())
    return Status::invalidArgument("--key " + keyFile.string() + " needs --master-key (the master's .pub file)");
  CurveClientKeys keys;
  Result<CurveKeyPair> own = readCurveSecretKeyFile(keyFile);
  if (!own.ok()) return own.status();
  keys.own = own.value();
  Result<std::string> master = readCurvePublicKeyFile(masterKeyFile);
  if (!master.ok()) return master.status();
  keys.masterPublicKey = master.value();
  return keys;
}

Status setCurveServer(zmq::socket_ref socket, const CurveKeyPair& keys) {
  try {
    socket.set(zmq::sockopt::curve_server, 1);
    socket.set(zmq::sockopt::curve_secretkey, keys.secretKey);
    socket.set(zmq::sockopt::zap_domain, "slabfarm");
  } catch (const zmq::error_t& e) {
    return Status::ioError(std::string("CURVE server: ") + e.what());
  }
  return Status::ok();
}

Status setCurveClient(zmq::socket_ref socket, const CurveClientKeys& keys) {
  if (!keys.enabled()) return Status::ok();
  try {
    socket.set(zmq::sockopt::curve_serverkey, keys.masterPublicKey);
    socket.set(zmq::sockopt::curve_publickey, keys.own.publicKey);
    socket.set(zmq::sockopt::curve_secretkey, keys.own.secretKey);
  } catch (const zmq::error_t& e) {
    return Status::ioError(std::string("CURVE client: ") + e.what());
  }
  return Status::ok();
}

}  // namespace slabfarm
