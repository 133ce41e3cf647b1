#pragma once
/// \file synth_eval.hpp
/// `strux eval frames`: reads a strux synth sequence (scene.json, instance/, groundtruth.txt)
/// and the output of `strux detect --segmenter ...` (components.jsonl, masks/) and scores every
/// predicted frame with EvaluateFrame.

#include <map>
#include <string>
#include <vector>

#include "eval/frame_eval.hpp"

namespace strux::eval {

/// Counts of one evaluated frame.
struct FrameCounts {
  size_t frame = 0;  ///< Frame index (components.jsonl "frame").
  Counts counts;     ///< Its counts, both classes.
};

/// Metrics of one sequence.
struct SequenceResult {
  std::string dataset = "synth";  ///< Dataset column of Table III.
  std::string sequence;           ///< Sequence name (the preset, else the folder name).
  int gt_components = 0;          ///< Wall and floor components in the scene.
  size_t frames = 0;              ///< Frames evaluated.
  Counts counts;                  ///< Summed over the frames.
  /// Summed over the frames per class ("wall", "floor"): each frame evaluated with only that
  /// class's components and detections (matches need equal labels, so these add up to `counts`
  /// but for detections on curved facets of another class).
  std::map<std::string, Counts> per_class;
  std::vector<FrameCounts> per_frame;  ///< Each evaluated frame, in components.jsonl order.
};

/// One line of components.jsonl as `strux eval frames` reads it.
struct ComponentsRecord {
  size_t frame = 0;                       ///< Frame index ("frame").
  std::vector<DetectionView> detections;  ///< Its components ("components": label, normal, d, id).
};

/// Parses one components.jsonl line; `where` ("FILE:LINE") names it in errors. Throws
/// io::InputError naming `where` for malformed JSON, missing keys, wrong types, a zero or
/// non-finite normal or an id outside 0..65534.
ComponentsRecord ParseComponentsLine(const std::string& line, const std::string& where);

/// Evaluates `pred_dir` (components.jsonl + masks/) against the synth sequence `gt_dir`.
/// Throws io::InputError naming the file for missing or malformed input.
SequenceResult EvaluateSynthSequence(const std::string& gt_dir, const std::string& pred_dir,
                                     const FrameEvalConfig& config);

/// Table III layout: Dataset | Sequence | #Components | Precision | Recall | F1 (+ Total row,
/// from the summed counts).
std::string FormatTable(const std::vector<SequenceResult>& results);
/// CSV with a header line: dataset,sequence,components,frames,tp,fp,fn,precision,recall,f1.
std::string FormatCsv(const std::vector<SequenceResult>& results);
/// JSON: {"sequences": [{...}], "total": {...}}.
std::string FormatJson(const std::vector<SequenceResult>& results);

}  // namespace strux::eval
