// Tests of strux/slam/place_index.hpp: a keyframe seen again (with descriptor noise) ranks
// first among unrelated keyframes; exclusion and idf weighting behave.
#include "strux/slam/place_index.hpp"

#include <gtest/gtest.h>

#include "strux/geometry/random.hpp"

namespace strux::slam {
namespace {

std::vector<Descriptor> RandomSet(Rng& rng, int n) {
  std::vector<Descriptor> out;
  for (int i = 0; i < n; ++i) out.push_back({rng.Next(), rng.Next(), rng.Next(), rng.Next()});
  return out;
}

/// `set` with `bits` random bits flipped in each descriptor and half of it replaced.
std::vector<Descriptor> SeenAgain(std::vector<Descriptor> set, Rng& rng, int bits) {
  for (size_t i = 0; i < set.size(); ++i) {
    if (i % 2) {
      set[i] = {rng.Next(), rng.Next(), rng.Next(), rng.Next()};
      continue;
    }
    for (int b = 0; b < bits; ++b) {
      const uint32_t bit = rng.Below(256);
      set[i][bit / 64] ^= 1ull << (bit % 64);
    }
  }
  return set;
}

TEST(PlaceIndex, TheRevisitedKeyframeRanksFirst) {
  Rng rng(21);
  PlaceIndex index;
  std::vector<std::vector<Descriptor>> keyframes;
  for (int k = 0; k < 40; ++k) {
    keyframes.push_back(RandomSet(rng, 500));
    index.Add(k, keyframes.back());
  }
  EXPECT_EQ(index.keyframes(), 40u);
  for (int k : {3, 17, 39}) {
    const auto ranked = index.Query(SeenAgain(keyframes[static_cast<size_t>(k)], rng, 12), 5, {});
    ASSERT_FALSE(ranked.empty());
    EXPECT_EQ(ranked.front().first, k);
    EXPECT_GT(ranked.front().second, 5 * (ranked.size() > 1 ? ranked[1].second : 0.0));
  }
  const auto excluded = index.Query(keyframes[17], 5, [](int id) { return id == 17; });
  for (const auto& [id, score] : excluded) EXPECT_NE(id, 17);
}

TEST(PlaceIndex, WordsInEveryKeyframeCarryNoWeight) {
  Rng rng(22);
  PlaceIndex index;
  const std::vector<Descriptor> common = RandomSet(rng, 50);
  for (int k = 0; k < 10; ++k) {
    std::vector<Descriptor> set = RandomSet(rng, 200);
    set.insert(set.end(), common.begin(), common.end());
    index.Add(k, set);
  }
  // A query made of the common texture only is no evidence for any keyframe.
  for (const auto& [id, score] : index.Query(common, 10, {})) EXPECT_LT(score, 0.05) << id;
}

TEST(PlaceIndexConfig, RejectsImpossibleChunking) {
  PlaceIndexConfig c;
  c.tables = 16;
  c.bits_per_word = 17;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.bits_per_word = 16;
  EXPECT_NO_THROW(c.Validate());
  c.tables = 0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::slam
