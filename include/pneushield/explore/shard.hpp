#pragma once
// Deterministic slices of a sweep for scale-out: shard i of N owns the points whose index
// satisfies index % N == i (round robin, so every shard gets a similar mix of the design space and
// similar run time). Shards never depend on the thread count or the machine.
#include <string>

namespace pneushield {

struct Shard {
  int index = 0;  // i in [0, count)
  int count = 1;  // N >= 1; 1 = the whole sweep
  bool Owns(long point_index) const { return point_index % count == index; }
  // Number of points of a sweep of `total` points this shard owns.
  long PointsOwned(long total) const;
  bool whole() const { return count == 1; }
  std::string ToString() const;  // "i/N"
};

// Parses "i/N" (0 <= i < N, 1 <= N <= 100000). InputError "--shard = \"...\": <rule>" otherwise.
Shard ParseShard(const std::string& text);

}  // namespace pneushield
