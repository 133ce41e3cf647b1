#pragma once
/// \file place_index.hpp
/// Place recognition for loop closure and relocalisation: an inverted index from binary "words"
/// to the keyframes whose descriptors contain them. No bag-of-binary-words library is packaged
/// in Debian, and a trained vocabulary would tie the index to the images it was trained on, so
/// the words are substrings of the descriptors themselves (multi-index hashing): a 256-bit ORB
/// descriptor is cut into `tables` disjoint chunks of `bits_per_word` bits, and two descriptors
/// within a small Hamming distance share at least one chunk exactly (pigeonhole). A query votes
/// for the keyframes sharing its words, each word weighted by its inverse document frequency
/// (as tf-idf weighs a vocabulary's words), so common texture (a tiled floor) counts less than
/// a distinctive corner.

#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "strux/slam/features.hpp"

namespace strux::slam {

/// Settings of the place index.
struct PlaceIndexConfig {
  int tables = 16;         ///< Chunks per descriptor (each a hash table), 1..16.
  int bits_per_word = 16;  ///< Bits per chunk; tables x bits_per_word <= 256.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("tables", self.tables);
    v("bits_per_word", self.bits_per_word);
  }
};

/// The inverted index (see the file comment). Single-threaded.
class PlaceIndex {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit PlaceIndex(PlaceIndexConfig config = {});

  /// Adds keyframe `keyframe_id` with its descriptors (call once per keyframe).
  void Add(int keyframe_id, const std::vector<Descriptor>& descriptors);

  /// Keyframes most similar to `descriptors`, as (keyframe id, score) with the score in [0, 1]
  /// (the idf-weighted fraction of the query's words found in the keyframe), best first, at most
  /// `max_results`, skipping ids for which `exclude(id)` is true.
  std::vector<std::pair<int, double>> Query(const std::vector<Descriptor>& descriptors,
                                            size_t max_results,
                                            const std::function<bool(int)>& exclude) const;

  size_t keyframes() const { return keyframe_count_; }  ///< Keyframes added.

 private:
  using Word = uint64_t;  ///< Table index in the top 8 bits, chunk value below.
  Word WordOf(const Descriptor& d, int table) const;
  double Idf(size_t postings) const;

  PlaceIndexConfig config_;
  std::unordered_map<Word, std::vector<int>> postings_;  ///< Word -> keyframes (each once).
  size_t keyframe_count_ = 0;
};

}  // namespace strux::slam
