#pragma once
/// \file synth_eval.hpp
/// `strux eval frames`: reads a strux synth sequence (scene.json, instance/, groundtruth.txt)
/// and the output of `strux detect --segmenter ...` (components.jsonl, masks/) and scores every
/// predicted frame with EvaluateFrame.

#include <string>
#include <vector>

#include "eval/frame_eval.hpp"

namespace strux::eval {

/// Metrics of one sequence.
struct SequenceResult {
  std::string dataset = "synth";  ///< Dataset column of Table III.
  std::string sequence;           ///< Sequence name (the preset, else the folder name).
  int gt_components = 0;          ///< Wall and floor components in the scene.
  size_t frames = 0;              ///< Frames evaluated.
  Counts counts;                  ///< Summed over the frames.
};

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
