// readBearerToken, bearerMatches (bearer_token.h).
#include "bearer_token.h"

#include <fstream>

namespace slabfarm::master {

Result<std::string> readBearerToken(const std::filesystem::path& file) {
  const std::string name = "--http-token " + file.string();
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) return Status::invalidArgument(name + ": " + ec.message());
  if (size > kMaxBearerTokenBytes)  // checked before reading
    return Status::invalidArgument(name + ": " + std::to_string(size) + " bytes, a token is at most " +
                                   std::to_string(kMaxBearerTokenBytes));
  std::ifstream in(file, std::ios::binary);
  std::string token;
  if (!in || !std::getline(in, token)) return Status::invalidArgument(name + ": cannot read it, or it is empty");
  while (!token.empty() && (token.back() == ' ' || token.back() == '\t' || token.back() == '\r')) token.pop_back();
  if (token.empty()) return Status::invalidArgument(name + ": the token is empty");
  for (size_t i = 0; i < token.size(); ++i)
    if (token[i] < 0x21 || token[i] > 0x7e)
      return Status::invalidArgument(name + ": byte " + std::to_string(i + 1) +
                                     " of the token is not printable ASCII (no spaces)");
  return token;
}

bool bearerMatches(const std::string& authorization, const std::string& token) {
  const std::string want = "Bearer " + token;
  // Every byte of `want` is compared whatever the header holds; only the lengths' equality
  // (not the token's bytes) can show in the time.
  unsigned char diff = authorization.size() == want.size() ? 0 : 1;
  for (size_t i = 0; i < want.size(); ++i) {
    const unsigned char got = i < authorization.size() ? static_cast<unsigned char>(authorization[i]) : 0;
    diff |= static_cast<unsigned char>(got ^ static_cast<unsigned char>(want[i]));
  }
  return diff == 0 && !token.empty();
}

}  // namespace slabfarm::master
