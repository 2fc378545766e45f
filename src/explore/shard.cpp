#include "pneushield/explore/shard.hpp"

#include <charconv>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

constexpr int kMaxShards = 100000;

bool ParseInt(const std::string& text, int* value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

}  // namespace

long Shard::PointsOwned(long total) const {
  if (total <= index) return 0;
  return (total - index + count - 1) / count;
}

std::string Shard::ToString() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard ParseShard(const std::string& text) {
  auto fail = [&](const std::string& rule) -> Shard { throw InputError("--shard = \"" + text + "\": " + rule); };
  const auto slash = text.find('/');
  if (slash == std::string::npos) return fail("expected i/N, e.g. 0/4 (shard i of N, 0-based)");
  Shard shard;
  if (!ParseInt(text.substr(0, slash), &shard.index) || !ParseInt(text.substr(slash + 1), &shard.count))
    return fail("expected i/N with integers i and N, e.g. 0/4");
  if (shard.count < 1 || shard.count > kMaxShards)
    return fail("N must be in [1, " + std::to_string(kMaxShards) + "]");
  if (shard.index < 0 || shard.index >= shard.count)
    return fail("i must be in [0, N-1] = [0, " + std::to_string(shard.count - 1) + "] (shards are 0-based)");
  return shard;
}

}  // namespace pneushield
