#include "pneushield/explore/shard.hpp"

#include <gtest/gtest.h>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseShard(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Shard, ParsesZeroBasedIndexOfCount) {
  const Shard s = ParseShard("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.ToString(), "2/3");
  EXPECT_TRUE(ParseShard("0/1").whole());
}

TEST(Shard, InvalidTextNamesTheFlagValueAndRule) {
  EXPECT_EQ(ErrorOf("3/3"), "--shard = \"3/3\": i must be in [0, N-1] = [0, 2] (shards are 0-based)");
  EXPECT_EQ(ErrorOf("-1/2"), "--shard = \"-1/2\": i must be in [0, N-1] = [0, 1] (shards are 0-based)");
  EXPECT_EQ(ErrorOf("0/0"), "--shard = \"0/0\": N must be in [1, 100000]");
  EXPECT_EQ(ErrorOf("1"), "--shard = \"1\": expected i/N, e.g. 0/4 (shard i of N, 0-based)");
  EXPECT_EQ(ErrorOf("a/b"), "--shard = \"a/b\": expected i/N with integers i and N, e.g. 0/4");
  EXPECT_EQ(ErrorOf("1/2 "), "--shard = \"1/2 \": expected i/N with integers i and N, e.g. 0/4");
}

// Every point belongs to exactly one shard, and the shards' sizes add up, for any N and total.
TEST(Shard, ShardsPartitionTheSweep) {
  for (int count = 1; count <= 5; ++count) {
    for (long total : {0L, 1L, 4L, 17L}) {
      long owned_sum = 0;
      for (int i = 0; i < count; ++i) owned_sum += Shard{i, count}.PointsOwned(total);
      EXPECT_EQ(owned_sum, total) << count << " shards of " << total;
      for (long p = 0; p < total; ++p) {
        int owners = 0;
        for (int i = 0; i < count; ++i) owners += Shard{i, count}.Owns(p);
        EXPECT_EQ(owners, 1) << "point " << p << ", " << count << " shards";
      }
    }
  }
}

}  // namespace
}  // namespace pneushield
