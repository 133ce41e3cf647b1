# strux::synth: the simulator core (scene model, presets, ray caster, depth noise, trajectories,
# segmentation error model, ground-truth matching). Eigen + std only: no OpenCV, no files.
strux_add_library(NAME synth
  SOURCES scene.cpp presets.cpp presets_furnished.cpp presets_slam.cpp renderer.cpp trajectory.cpp
          pose_drift.cpp seg_noise.cpp ground_truth.cpp
  PUBLIC_DEPS strux::geometry)

# strux::synth_io: scene descriptions in YAML/JSON, scene.json, label/instance images and the
# TUM-layout sequence writer (yaml-cpp, nlohmann_json; images through strux::io, whose libpng
# writer and readers keep OpenCV's imgcodecs out).
strux_add_library(NAME synth_io
  SOURCES scene_io.cpp ground_truth_io.cpp sequence.cpp
  PUBLIC_DEPS strux::synth
  PRIVATE_DEPS strux::io yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
target_include_directories(strux_synth_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
