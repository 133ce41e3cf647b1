#include "strux/slam/place_index.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

namespace strux::slam {

void PlaceIndexConfig::Validate() const {
  if (tables < 1 || tables > 16)
    throw std::invalid_argument("place_index.tables: must be in [1, 16]");
  if (bits_per_word < 8 || bits_per_word > 32 || tables * bits_per_word > 256)
    throw std::invalid_argument(
        "place_index.bits_per_word: must be in [8, 32] with tables x bits_per_word <= 256");
}

PlaceIndex::PlaceIndex(PlaceIndexConfig config) : config_(config) { config_.Validate(); }

PlaceIndex::Word PlaceIndex::WordOf(const Descriptor& d, int table) const {
  const int first = table * config_.bits_per_word;
  uint64_t chunk = 0;
  for (int b = 0; b < config_.bits_per_word; ++b) {
    const int bit = first + b;
    chunk |= ((d[static_cast<size_t>(bit / 64)] >> (bit % 64)) & 1ull) << b;
  }
  return (static_cast<uint64_t>(table) << 56) | chunk;
}

void PlaceIndex::Add(int keyframe_id, const std::vector<Descriptor>& descriptors) {
  std::unordered_set<Word> words;
  for (const Descriptor& d : descriptors)
    for (int t = 0; t < config_.tables; ++t) words.insert(WordOf(d, t));
  for (Word w : words) postings_[w].push_back(keyframe_id);
  ++keyframe_count_;
}

double PlaceIndex::Idf(size_t postings) const {
  return std::log((static_cast<double>(keyframe_count_) + 1.0) /
                  (static_cast<double>(postings) + 1.0));
}

std::vector<std::pair<int, double>> PlaceIndex::Query(
    const std::vector<Descriptor>& descriptors, size_t max_results,
    const std::function<bool(int)>& exclude) const {
  std::unordered_map<int, double> votes;
  double total = 0.0;
  std::unordered_set<Word> seen;
  for (const Descriptor& d : descriptors)
    for (int t = 0; t < config_.tables; ++t) {
      const Word w = WordOf(d, t);
      if (!seen.insert(w).second) continue;
      const auto it = postings_.find(w);
      const double idf = Idf(it == postings_.end() ? 0 : it->second.size());
      total += idf;
      if (it == postings_.end()) continue;
      for (int kf : it->second) votes[kf] += idf;
    }
  std::vector<std::pair<int, double>> ranked;
  for (const auto& [kf, v] : votes)
    if (!exclude || !exclude(kf)) ranked.emplace_back(kf, total > 0 ? v / total : 0.0);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  if (ranked.size() > max_results) ranked.resize(max_results);
  return ranked;
}

}  // namespace strux::slam
