#strux::detection : stage 1, the geometric estimator(organized region growing + RANSAC).
strux_add_library(
    NAME detection SOURCES plane_detector.cpp organized.cpp cell_statistics.cpp region_growing.cpp
    pixel_assignment.cpp ransac.cpp PUBLIC_DEPS strux::geometry)
